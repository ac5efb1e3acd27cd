// A USB host for firmware/device.hpp in the test process: it drives the device through its
// endpoints as a host's stack and the device's stack together would (OUT packets while the
// endpoint takes them, the main loop's poll, IN packets reassembled into replies, docs/usb.md),
// over whatever core the bus reaches (the software core, the verilated RTL).
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "firmware/device.hpp"
#include "firmware/soft_core.hpp"

namespace gv::fw {

inline std::string md5_text(const uint8_t d[16]) {
  char h[33];
  md5_hex(d, h);
  return h;
}

struct Replies {
  std::string md5;                                   // FRAME replies as "display md5" lines
  std::vector<std::string> errors;                   // ERROR replies: "offset [skipped ]status text"
  std::map<uint32_t, std::vector<int16_t>> samples;  // READBACK, by frame index
  std::vector<uint32_t> display;                     // FRAME display indices, by frame index
  std::vector<uint32_t> cycles;                      // FRAME cycles, by frame index
  uint32_t sequences = 0, zlps = 0;
  bool end = false;
  uint32_t end_frames = 0, end_failed = 0;
};

class DeviceHost {
 public:
  explicit DeviceHost(const CoreBus& bus, uint16_t max_packet = 64, size_t tx_len = 64 << 10, size_t rx_len = 256 << 10)
      : rx_(rx_len), tx_(tx_len), max_packet_(max_packet),
        dev_(bus, rx_.data(), rx_.size(), tx_.data(), tx_.size(), max_packet) {}
  Device& dev() { return dev_; }
  int control(uint8_t type, uint8_t req, uint16_t value, uint16_t length, uint8_t* data = nullptr) {
    uint8_t buf[64];
    return dev_.control(usb::Setup{type, req, value, 0, length}, data ? data : buf, data ? length : sizeof buf);
  }
  // Sends the whole stream, ends it, and runs until END (or the step budget runs out).
  Replies play(const std::vector<uint8_t>& s, uint16_t options = 0) {
    if (options) {
      EXPECT_EQ(control(usb::kVendorOut, usb::kSetOptions, options, 0), 0);
    }
    size_t at = 0;
    bool ended = false;
    for (long step = 0; step < 50'000'000 && !r_.end; ++step) {
      if (at < s.size() && dev_.out_ready()) {
        const size_t n = std::min<size_t>(max_packet_, s.size() - at);
        EXPECT_EQ(dev_.out(s.data() + at, n), n);
        at += n;
      } else if (at == s.size() && !ended) {
        EXPECT_EQ(control(usb::kVendorOut, usb::kEndStream, 0, 0), 0);
        ended = true;
      }
      dev_.poll();
      drain();
    }
    EXPECT_TRUE(r_.end) << "no END reply";
    EXPECT_EQ(dev_.replies_lost(), 0u);
    return r_;
  }
  // Reads every IN packet the device has, reassembling replies.
  void drain() {
    uint8_t p[512];
    for (int n; (n = dev_.in(p)) >= 0;) {
      EXPECT_LE(n, max_packet_);
      if (n == 0) ++r_.zlps;
      in_.insert(in_.end(), p, p + n);
    }
    parse();
  }

 private:
  static uint32_t u16(const uint8_t* p) { return p[0] | p[1] << 8; }
  static uint32_t u32(const uint8_t* p) { return u16(p) | u16(p + 2) << 16; }
  void parse() {
    size_t at = 0;
    while (in_.size() - at >= usb::kReplyHeader && in_.size() - at >= usb::kReplyHeader + u16(&in_[at + 2])) {
      const uint8_t* b = &in_[at + usb::kReplyHeader];
      const uint8_t kind = in_[at];
      const size_t len = u16(&in_[at + 2]);
      if (kind == usb::kFrame) {
        EXPECT_EQ(len, usb::kFrameBody);
        EXPECT_EQ(u32(b), r_.display.size()) << "FRAME index";
        r_.display.push_back(u32(b + 4));
        r_.cycles.push_back(u32(b + 16));
        r_.md5 += std::to_string(u32(b + 4)) + " " + md5_text(b + 32) + "\n";
      } else if (kind == usb::kError) {
        r_.errors.push_back(std::to_string(u32(b)) + (b[5] ? " skipped " : " ") + status_text(static_cast<Status>(b[4])));
      } else if (kind == usb::kSequence) {
        ++r_.sequences;
      } else if (kind == usb::kSamples) {
        auto& v = r_.samples[u32(b)];
        EXPECT_EQ(u32(b + 4), v.size()) << "SAMPLES in order";
        for (size_t k = 8; k + 1 < len; k += 2) v.push_back(static_cast<int16_t>(u16(b + k)));
      } else if (kind == usb::kEnd) {
        r_.end = true;
        r_.end_frames = u32(b);
        r_.end_failed = u32(b + 4);
      } else {
        ADD_FAILURE() << "unknown reply kind " << int(kind);
      }
      at += usb::kReplyHeader + len;
    }
    in_.erase(in_.begin(), in_.begin() + static_cast<long>(at));
  }

  std::vector<uint8_t> rx_, tx_;
  uint16_t max_packet_;
  Device dev_;
  std::vector<uint8_t> in_;
  Replies r_;
};

}  // namespace gv::fw
