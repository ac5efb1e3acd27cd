// gv host: the USB transport to a gv board (docs/usb.md) over libusb-1.0. A Link opens the
// board, identifies it (GET_INFO) and plays a stream: bulk OUT transfers, several in flight, carry
// the stream while bulk IN transfers collect the replies, until the board's END. Every failure
// (no board, a busy interface, unplug, a stall, a transfer timeout, a malformed reply) is a
// UsbError whose message says what happened and where.
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

struct libusb_context;
struct libusb_device_handle;

namespace gv::usb {

struct UsbError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct BoardInfo {
  int bus = 0, address = 0;
  uint16_t protocol = 0, firmware = 0;
  uint32_t core_id = 0, core_caps = 0, stream_buffer = 0, reply_buffer = 0, core_memory = 0, options = 0;
};

// One reply of the board, decoded (docs/usb.md, "Bulk IN").
struct Reply {
  uint8_t kind = 0;
  // SEQUENCE, FRAME, ERROR: the stream offset of the packet.
  uint32_t offset = 0;
  // FRAME: decode index, display index, type, side, the core's cycles, MD5 (32 hex digits).
  uint32_t index = 0, display = 0, cycles[4] = {};
  uint8_t type = 0;
  int m = 0;
  std::string md5;
  // ERROR: the status (gv::Status), skipped, the core's ERROR register.
  uint8_t status = 0;
  bool skipped = false;
  uint32_t core_error = 0;
  // SAMPLES: the frame index, the first sample, the samples.
  uint32_t first = 0;
  std::vector<int16_t> samples;
  // END: frames, packets failed, frames skipped, sequences, footer seen.
  uint32_t frames = 0, failed = 0, skipped_frames = 0, sequences = 0;
  bool footer = false;
};

struct PlayStats {
  uint64_t bytes_out = 0, bytes_in = 0;
  double seconds = 0;
  int stalls = 0;  // halted endpoints cleared, their transfers sent again
};

class Link {
 public:
  struct Options {
    uint16_t vid = 0x1209, pid = 0x0001;
    unsigned timeout_ms = 10000;  // a transfer that does not complete in this is a timeout
    size_t transfer_bytes = 16384;  // per transfer, a multiple of 512
    int out_in_flight = 4, in_in_flight = 2;
  };
  // Opens the first board with the VID:PID and claims its interface.
  explicit Link(const Options& opt);
  Link() : Link(Options{}) {}
  ~Link();
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;

  const BoardInfo& info() const { return info_; }
  void reset();                          // RESET
  void set_options(uint16_t options);    // SET_OPTIONS
  // Streams data[0..len) (then END_STREAM) and calls on_reply for every reply until END.
  PlayStats play(const uint8_t* data, size_t len, const std::function<void(const Reply&)>& on_reply);

  // The boards attached with this VID:PID.
  static std::vector<BoardInfo> list(const Options& opt);

 private:
  void control_out(uint8_t request, uint16_t value, const char* what);
  libusb_context* ctx_ = nullptr;
  libusb_device_handle* dev_ = nullptr;
  Options opt_;
  BoardInfo info_;
};

// Plays a stream to the first board with the options' ID and rides out losing it: when the
// board goes away (unplugged) or stops knowing the stream (reset), it waits up to `wait_ms` for
// a board to come back, then resumes as the model would after a break: the last sequence header
// again, then the stream from the first I-frame after the last frame the board reported. The
// frames in between are reported to on_event as skipped. Replies carry offsets into `data` and
// decode indices counted over the whole play. Throws UsbError when no board comes back in time or
// a fault recurs more than `max_resumes` times.
PlayStats play_resuming(const Link::Options& opt, const uint8_t* data, size_t len, uint16_t options, unsigned wait_ms,
                        int max_resumes, const std::function<void(const Reply&)>& on_reply,
                        const std::function<void(const std::string&)>& on_event);

// Decodes the replies whole in buf[0..len) into out; returns the bytes used (a partial reply
// stays). A reply that is malformed for its kind throws UsbError.
size_t parse_replies(const uint8_t* buf, size_t len, std::vector<Reply>* out);

}  // namespace gv::usb
