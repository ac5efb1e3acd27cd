// The firmware as a USB device (device.hpp, docs/usb.md).
#include "firmware/device.hpp"

#include <string.h>

namespace gv::fw {

namespace {

void put16(uint8_t* p, uint32_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
void put32(uint8_t* p, uint32_t v) {
  put16(p, v);
  put16(p + 2, v >> 16);
}

}  // namespace

Device::Device(const CoreBus& bus, uint8_t* rx, size_t rx_len, uint8_t* tx, size_t tx_len, uint16_t max_packet)
    : bus_(bus),
      rx_(rx),
      rx_len_(rx_len),
      tx_(tx),
      tx_len_(tx_len),
      max_packet_(max_packet),
      player_(0, StreamSink{this, on_sequence, on_frame, on_error}, rx_len > max_packet ? rx_len - max_packet : 0) {
  player_.decoder().attach(bus_);
}

void Device::reset() {
  player_.reset();
  player_.set_lod(0);
  rx_have_ = tx_head_ = tx_have_ = 0;
  zlp_owed_ = eof_ = end_sent_ = false;
  options_ = 0;
  m_ = 0;
  frames_ = accepted_ = 0;
}

int Device::control(const usb::Setup& s, uint8_t* data, size_t len) {
  if (s.index != 0) return -1;
  if (s.request_type == usb::kVendorIn) {
    if (s.value != 0) return -1;
    if (s.request == usb::kGetInfo && s.length >= usb::kInfoBytes && len >= usb::kInfoBytes) {
      memset(data, 0, usb::kInfoBytes);
      put32(data, usb::kInfoMagic);
      put16(data + 4, usb::kProtocol);
      put16(data + 6, usb::kFirmwareVersion);
      put32(data + 8, bus_.read(bus_.ctx, kId));
      put32(data + 12, bus_.read(bus_.ctx, kCaps));
      put32(data + 16, static_cast<uint32_t>(rx_len_ - max_packet_));
      put32(data + 20, static_cast<uint32_t>(tx_len_));
      put32(data + 24, static_cast<uint32_t>(bus_.mem_len));
      put32(data + 28, usb::kOptions);
      return static_cast<int>(usb::kInfoBytes);
    }
    if (s.request == usb::kGetStatus && s.length >= usb::kStatusBytes && len >= usb::kStatusBytes) {
      const StreamSummary& sum = player_.summary();
      put32(data, accepted_);
      put32(data + 4, sum.frames);
      put32(data + 8, sum.errors + sum.skipped);
      put32(data + 12, static_cast<uint32_t>(tx_have_));
      return static_cast<int>(usb::kStatusBytes);
    }
    return -1;
  }
  if (s.request_type != usb::kVendorOut || s.length != 0) return -1;
  switch (s.request) {
    case usb::kReset:
      if (s.value != 0) return -1;
      reset();
      return 0;
    case usb::kSetOptions:
      if (s.value & ~usb::kOptions) return -1;
      options_ = s.value;
      player_.set_lod((s.value & usb::kLodMask) >> usb::kLodShift);
      return 0;
    case usb::kEndStream:
      if (s.value != 0) return -1;
      eof_ = true;
      return 0;
    default: return -1;
  }
}

bool Device::out_ready() const { return !eof_ && rx_len_ - rx_have_ >= max_packet_; }

size_t Device::out(const uint8_t* p, size_t n) {
  if (eof_) return 0;  // after END_STREAM, only RESET starts another stream
  const size_t take = n < rx_len_ - rx_have_ ? n : rx_len_ - rx_have_;
  memcpy(rx_ + rx_have_, p, take);
  rx_have_ += take;
  accepted_ += static_cast<uint32_t>(take);
  return take;
}

int Device::in(uint8_t* p) {
  if (tx_have_ == 0) {
    if (!zlp_owed_) return -1;
    zlp_owed_ = false;
    return 0;
  }
  const size_t n = tx_have_ < max_packet_ ? tx_have_ : max_packet_;
  memcpy(p, tx_ + tx_head_, n);
  tx_head_ += n;
  tx_have_ -= n;
  if (tx_have_ == 0) tx_head_ = 0;
  zlp_owed_ = tx_have_ == 0 && n == max_packet_;  // a batch that ends on a full packet
  return static_cast<int>(n);
}

// One stream packet yields at most a SEQUENCE and an ERROR (a header the core refuses), or a
// FRAME and, with READBACK, the frame's samples.
size_t Device::room_needed() const {
  size_t n = 2 * (usb::kReplyHeader + usb::kErrorBody) + usb::kReplyHeader + usb::kFrameBody;
  if ((options_ & usb::kReadback) && m_ > 0) {
    const size_t samples = static_cast<size_t>(kChannels) * static_cast<size_t>(m_) * static_cast<size_t>(m_);
    n += 2 * samples + (samples + usb::kSamplesPerReply - 1) / usb::kSamplesPerReply * (usb::kReplyHeader + 8);
  }
  return n;
}

uint8_t* Device::reply(uint8_t kind, size_t body) {
  if (tx_have_ + usb::kReplyHeader + body > tx_len_) {  // poll checks the room: never taken
    ++lost_;
    return nullptr;
  }
  if (tx_head_ + tx_have_ + usb::kReplyHeader + body > tx_len_) {
    memmove(tx_, tx_ + tx_head_, tx_have_);
    tx_head_ = 0;
  }
  uint8_t* p = tx_ + tx_head_ + tx_have_;
  p[0] = kind;
  p[1] = 0;
  put16(p + 2, static_cast<uint32_t>(body));
  memset(p + usb::kReplyHeader, 0, body);
  tx_have_ += usb::kReplyHeader + body;
  return p + usb::kReplyHeader;
}

bool Device::poll() {
  const size_t free = tx_len_ - tx_have_;
  if (player_.ended()) {
    if (!eof_ || end_sent_ || free < usb::kReplyHeader + usb::kEndBody) return false;
    const StreamSummary& s = player_.summary();
    uint8_t* b = reply(usb::kEnd, usb::kEndBody);
    if (!b) return false;
    put32(b, s.frames);
    put32(b + 4, s.errors + s.skipped);
    put32(b + 8, s.skipped);
    put32(b + 12, s.sequences);
    b[16] = s.footer ? 1 : 0;
    end_sent_ = true;
    return true;
  }
  if (free < room_needed() || (rx_have_ == 0 && !eof_)) return false;
  const size_t before = player_.offset();
  const size_t used = player_.feed(rx_, rx_have_, eof_, 1);
  memmove(rx_, rx_ + used, rx_have_ - used);
  rx_have_ -= used;
  return used > 0 || player_.offset() != before || player_.ended();
}

Status Device::on_sequence(void* ctx, const SequenceHeader& h, size_t at, size_t bytes, uint8_t** ws) {
  Device* d = static_cast<Device*>(ctx);
  d->m_ = 0;
  const int lod = (d->options_ & usb::kLodMask) >> usb::kLodShift;  // the player checked lod <= levels
  const int m = lod_size(h.n, lod);
  if (uint8_t* b = d->reply(usb::kSequence, usb::kSequenceBody)) {
    put32(b, static_cast<uint32_t>(at));
    put16(b + 4, static_cast<uint32_t>(h.n));
    put16(b + 6, static_cast<uint32_t>(m));
    b[8] = static_cast<uint8_t>(h.levels);
    b[9] = static_cast<uint8_t>(lod);
  }
  if (bytes > d->bus_.mem_len) return Status::kWorkspaceTooSmall;
  d->m_ = m;
  if (d->room_needed() > d->tx_len_) {  // READBACK of a frame this large does not fit the replies
    d->m_ = 0;
    return Status::kLimitExceeded;
  }
  *ws = d->bus_.mem;
  return Status::kOk;
}

void Device::on_frame(void* ctx, const DecodedFrame& f, size_t at) {
  Device* d = static_cast<Device*>(ctx);
  const CoreDriver& drv = d->player_.decoder().driver();
  uint8_t* b = d->reply(usb::kFrame, usb::kFrameBody);
  if (!b) return;
  put32(b, d->frames_);
  put32(b + 4, f.display);
  put32(b + 8, static_cast<uint32_t>(at));
  b[12] = static_cast<uint8_t>(f.type);
  put16(b + 14, static_cast<uint32_t>(f.n));
  const CoreCycles& c = drv.cycles();
  put32(b + 16, c.total);
  put32(b + 20, c.prediction);
  put32(b + 24, c.idwt);
  put32(b + 28, c.stitch);
  if (!(d->options_ & usb::kNoMd5)) frame_md5(f, b + 32);
  if (d->options_ & usb::kReadback) {
    const size_t area = static_cast<size_t>(f.n) * static_cast<size_t>(f.n);
    for (size_t first = 0; first < kChannels * area; first += usb::kSamplesPerReply) {
      const size_t n = kChannels * area - first < usb::kSamplesPerReply ? kChannels * area - first : usb::kSamplesPerReply;
      uint8_t* s = d->reply(usb::kSamples, 8 + 2 * n);
      if (!s) break;
      put32(s, d->frames_);
      put32(s + 4, static_cast<uint32_t>(first));
      for (size_t k = 0; k < n; ++k) {
        const size_t i = first + k;
        put16(s + 8 + 2 * k, static_cast<uint16_t>(f.plane[i / area][i % area]));
      }
    }
  }
  ++d->frames_;
}

void Device::on_error(void* ctx, size_t at, Status s, bool skipped) {
  Device* d = static_cast<Device*>(ctx);
  uint8_t* b = d->reply(usb::kError, usb::kErrorBody);
  if (!b) return;
  put32(b, static_cast<uint32_t>(at));
  b[4] = static_cast<uint8_t>(s);
  b[5] = skipped ? 1 : 0;
  put32(b + 8, s == Status::kHardwareFault ? d->player_.decoder().driver().core_error() : 0);
}

}  // namespace gv::fw
