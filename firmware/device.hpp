// The firmware as a USB device (docs/usb.md): the protocol's control requests, the stream taken
// from bulk OUT into a bounded buffer, decoded in the main loop by the player (player.hpp) over
// the core, and the replies queued for bulk IN. Its USB-facing side is this class's public
// functions: a device stack on an MCU calls them from its callbacks (control request, OUT packet
// received, IN endpoint free), and so does the emulated board on the host. No heap, no
// exceptions; every buffer is the caller's, sized at construction.
#pragma once

#include "firmware/player.hpp"

namespace gv::fw {

namespace usb {
inline constexpr uint16_t kVid = 0x1209, kPid = 0x0001;  // pid.codes' test PID (docs/usb.md)
inline constexpr uint8_t kInterfaceClass = 0xFF, kInterfaceSubclass = 0x67, kProtocol = 1;
inline constexpr uint8_t kEpOut = 0x01, kEpIn = 0x81;
inline constexpr uint16_t kFirmwareVersion = 1;
inline constexpr uint32_t kInfoMagic = 0x31447667;  // "gvD1"
inline constexpr size_t kInfoBytes = 32, kStatusBytes = 16;
// Control requests (bmRequestType 0x41 OUT / 0xC1 IN: vendor, interface).
enum Request : uint8_t { kGetInfo = 0x01, kReset = 0x02, kSetOptions = 0x03, kEndStream = 0x04, kGetStatus = 0x05 };
inline constexpr uint8_t kVendorOut = 0x41, kVendorIn = 0xC1;
// SET_OPTIONS bits: READBACK, NO_MD5, and the level of detail in bits 11:8.
inline constexpr uint16_t kReadback = 1u << 0, kNoMd5 = 1u << 1, kLodShift = 8, kLodMask = 0xF00;
inline constexpr uint16_t kOptions = kReadback | kNoMd5 | kLodMask;
// Reply kinds on bulk IN: a 4-byte header (kind, flags, u16 body length), then the body.
enum Reply : uint8_t { kSequence = 0x01, kFrame = 0x02, kError = 0x03, kSamples = 0x04, kEnd = 0x05 };
inline constexpr size_t kReplyHeader = 4;
inline constexpr size_t kSequenceBody = 12, kFrameBody = 48, kErrorBody = 12, kEndBody = 20;
inline constexpr size_t kSamplesPerReply = 496;  // 8 + 992 bytes of body
struct Setup {
  uint8_t request_type, request;
  uint16_t value, index, length;
};
}  // namespace usb

class Device {
 public:
  // rx: the stream buffer, its size the longest packet accepted plus one USB packet; tx: the
  // reply buffer; max_packet: the bulk endpoints' wMaxPacketSize (64 or 512).
  Device(const CoreBus& bus, uint8_t* rx, size_t rx_len, uint8_t* tx, size_t tx_len, uint16_t max_packet);

  // A control request. IN: writes the answer to data[0..len) and returns its length; OUT:
  // returns 0. -1: STALL (unknown or malformed request).
  int control(const usb::Setup& s, uint8_t* data, size_t len);
  // Bulk OUT: whether the endpoint takes a packet now (else it NAKs), and one packet received.
  // A stack that calls out() while !out_ready() loses nothing it was not told: the bytes beyond
  // the buffer's room are dropped and out() returns how many it took.
  bool out_ready() const;
  size_t out(const uint8_t* p, size_t n);
  // Bulk IN: the next packet to send into p[0..max_packet): its length (0: a zero-length packet
  // ending a batch that filled its last packet), or -1 when there is nothing to send.
  int in(uint8_t* p);
  // The main loop's work: decodes one buffered stream packet if the replies it can produce fit
  // the reply buffer. Returns whether it did anything.
  bool poll();

  const StreamSummary& summary() const { return player_.summary(); }
  size_t replies_queued() const { return tx_have_; }
  // Replies that did not fit the reply buffer. poll() decodes only with room for every reply a
  // packet can produce, so this stays 0; the check keeps a wrong bound from writing past tx.
  uint32_t replies_lost() const { return lost_; }

 private:
  static void on_frame(void* ctx, const DecodedFrame& f, size_t at);
  static void on_error(void* ctx, size_t at, Status s, bool skipped);
  static Status on_sequence(void* ctx, const SequenceHeader& h, size_t at, size_t bytes, uint8_t** ws);
  size_t room_needed() const;      // reply bytes one more stream packet may produce
  uint8_t* reply(uint8_t kind, size_t body);  // the body's room in the reply buffer, or nullptr
  void reset();

  CoreBus bus_;
  uint8_t* rx_;
  size_t rx_len_, rx_have_ = 0;
  uint8_t* tx_;
  size_t tx_len_, tx_head_ = 0, tx_have_ = 0;  // queued replies tx_[head, head + have)
  uint16_t max_packet_;
  bool zlp_owed_ = false;
  uint16_t options_ = 0;
  bool eof_ = false, end_sent_ = false;
  int m_ = 0;                     // the current sequence's decoded side (0: none)
  uint32_t frames_ = 0;           // frames decoded since RESET (the FRAME index)
  uint32_t accepted_ = 0;         // stream bytes since RESET
  uint32_t lost_ = 0;
  Player player_;
};

}  // namespace gv::fw
