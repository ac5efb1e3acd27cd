// gv host: the USB transport to a gv board (usb.hpp, docs/usb.md).
#include "host/usb.hpp"

#include <libusb.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>

#include <thread>

#include "firmware/device.hpp"
#include "model/decoder.hpp"

namespace gv::usb {

namespace {

namespace proto = fw::usb;

uint32_t u16(const uint8_t* p) { return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8; }
uint32_t u32(const uint8_t* p) { return u16(p) | u16(p + 2) << 16; }

std::string usb_error(const char* what, int r) {
  if (r == LIBUSB_ERROR_NO_DEVICE) return std::string(what) + ": the board was unplugged";
  return std::string(what) + ": " + libusb_strerror(static_cast<libusb_error>(r));
}

BoardInfo get_info(libusb_device_handle* h, libusb_device* d, unsigned timeout_ms) {
  uint8_t b[proto::kInfoBytes];
  const int r = libusb_control_transfer(h, proto::kVendorIn, proto::kGetInfo, 0, 0, b, sizeof b, timeout_ms);
  if (r < 0) throw UsbError(usb_error("GET_INFO", r));
  if (r < static_cast<int>(sizeof b) || u32(b) != proto::kInfoMagic)
    throw UsbError("GET_INFO: not a gv board (answer of " + std::to_string(r) + " bytes without the \"gvD1\" magic)");
  BoardInfo i;
  i.bus = libusb_get_bus_number(d);
  i.address = libusb_get_device_address(d);
  i.protocol = static_cast<uint16_t>(u16(b + 4));
  i.firmware = static_cast<uint16_t>(u16(b + 6));
  i.core_id = u32(b + 8);
  i.core_caps = u32(b + 12);
  i.stream_buffer = u32(b + 16);
  i.reply_buffer = u32(b + 20);
  i.core_memory = u32(b + 24);
  i.options = u32(b + 28);
  return i;
}

const char* transfer_status(libusb_transfer_status s) {
  switch (s) {
    case LIBUSB_TRANSFER_COMPLETED: return "completed";
    case LIBUSB_TRANSFER_ERROR: return "failed";
    case LIBUSB_TRANSFER_TIMED_OUT: return "timed out";
    case LIBUSB_TRANSFER_CANCELLED: return "cancelled";
    case LIBUSB_TRANSFER_STALL: return "stalled (the endpoint halted)";
    case LIBUSB_TRANSFER_NO_DEVICE: return "failed: the board was unplugged";
    case LIBUSB_TRANSFER_OVERFLOW: return "overflowed";
  }
  return "failed";
}

}  // namespace

size_t parse_replies(const uint8_t* buf, size_t len, std::vector<Reply>* out) {
  size_t at = 0;
  while (len - at >= proto::kReplyHeader && len - at >= proto::kReplyHeader + u16(buf + at + 2)) {
    const uint8_t kind = buf[at];
    const size_t n = u16(buf + at + 2);
    const uint8_t* b = buf + at + proto::kReplyHeader;
    auto need = [&](size_t body, const char* name) {
      if (n < body)
        throw UsbError(std::string("bulk IN: a ") + name + " reply of " + std::to_string(n) + " bytes (at least " +
                       std::to_string(body) + " expected)");
    };
    Reply r;
    r.kind = kind;
    switch (kind) {
      case proto::kSequence:
        need(proto::kSequenceBody, "SEQUENCE");
        r.offset = u32(b);
        r.m = static_cast<int>(u16(b + 6));
        break;
      case proto::kFrame: {
        need(proto::kFrameBody, "FRAME");
        r.index = u32(b);
        r.display = u32(b + 4);
        r.offset = u32(b + 8);
        r.type = b[12];
        r.m = static_cast<int>(u16(b + 14));
        for (int k = 0; k < 4; ++k) r.cycles[k] = u32(b + 16 + 4 * k);
        char hex[33];
        fw::md5_hex(b + 32, hex);
        r.md5 = hex;
        break;
      }
      case proto::kError:
        need(proto::kErrorBody, "ERROR");
        r.offset = u32(b);
        r.status = b[4];
        r.skipped = b[5] != 0;
        r.core_error = u32(b + 8);
        break;
      case proto::kSamples:
        need(8, "SAMPLES");
        if (n % 2) throw UsbError("bulk IN: a SAMPLES reply with an odd length");
        r.index = u32(b);
        r.first = u32(b + 4);
        for (size_t k = 8; k < n; k += 2) r.samples.push_back(static_cast<int16_t>(u16(b + k)));
        break;
      case proto::kEnd:
        need(proto::kEndBody, "END");
        r.frames = u32(b);
        r.failed = u32(b + 4);
        r.skipped_frames = u32(b + 8);
        r.sequences = u32(b + 12);
        r.footer = b[16] != 0;
        break;
      default: throw UsbError("bulk IN: a reply of unknown kind " + std::to_string(kind));
    }
    out->push_back(std::move(r));
    at += proto::kReplyHeader + n;
  }
  return at;
}

std::vector<BoardInfo> Link::list(const Options& opt) {
  libusb_context* ctx = nullptr;
  int r = libusb_init(&ctx);
  if (r < 0) throw UsbError(usb_error("libusb_init", r));
  std::unique_ptr<libusb_context, void (*)(libusb_context*)> guard(ctx, libusb_exit);
  libusb_device** devs = nullptr;
  const ssize_t n = libusb_get_device_list(ctx, &devs);
  if (n < 0) throw UsbError(usb_error("listing USB devices", static_cast<int>(n)));
  std::vector<BoardInfo> out;
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor d;
    if (libusb_get_device_descriptor(devs[i], &d) < 0 || d.idVendor != opt.vid || d.idProduct != opt.pid) continue;
    libusb_device_handle* h = nullptr;
    if (libusb_open(devs[i], &h) < 0) continue;  // no access: the udev rule of docs/usb.md
    try {
      out.push_back(get_info(h, devs[i], opt.timeout_ms));
    } catch (const UsbError&) {
    }
    libusb_close(h);
  }
  libusb_free_device_list(devs, 1);
  return out;
}

Link::Link(const Options& opt) : opt_(opt) {
  char id[16];
  std::snprintf(id, sizeof id, "%04x:%04x", opt.vid, opt.pid);
  int r = libusb_init(&ctx_);
  if (r < 0) throw UsbError(usb_error("libusb_init", r));
  libusb_device** devs = nullptr;
  const ssize_t n = libusb_get_device_list(ctx_, &devs);
  libusb_device* found = nullptr;
  for (ssize_t i = 0; i < n && !found; ++i) {
    libusb_device_descriptor d;
    if (libusb_get_device_descriptor(devs[i], &d) == 0 && d.idVendor == opt.vid && d.idProduct == opt.pid) found = devs[i];
  }
  r = found ? libusb_open(found, &dev_) : LIBUSB_ERROR_NOT_FOUND;
  if (r == 0) {
    try {
      info_ = get_info(dev_, found, opt.timeout_ms);
    } catch (...) {
      libusb_free_device_list(devs, 1);
      libusb_close(dev_);
      libusb_exit(ctx_);
      throw;
    }
  }
  libusb_free_device_list(devs, 1);
  std::string why;
  if (r == LIBUSB_ERROR_NOT_FOUND) why = std::string("no board ") + id + " attached";
  else if (r == LIBUSB_ERROR_ACCESS) why = std::string("no permission to open board ") + id + " (the udev rule of docs/usb.md)";
  else if (r < 0) why = usb_error((std::string("opening board ") + id).c_str(), r);
  if (r == 0 && info_.protocol != proto::kProtocol)
    why = "board " + std::string(id) + " speaks protocol version " + std::to_string(info_.protocol) + ", this host " +
          std::to_string(proto::kProtocol);
  if (r == 0 && why.empty()) {
    r = libusb_claim_interface(dev_, 0);
    if (r == LIBUSB_ERROR_BUSY) why = std::string("board ") + id + ": another program has claimed its interface";
    else if (r < 0) why = usb_error("claiming the board's interface", r);
  }
  if (!why.empty()) {
    if (dev_) libusb_close(dev_);
    libusb_exit(ctx_);
    throw UsbError(why);
  }
}

Link::~Link() {
  libusb_release_interface(dev_, 0);
  libusb_close(dev_);
  libusb_exit(ctx_);
}

void Link::control_out(uint8_t request, uint16_t value, const char* what) {
  const int r = libusb_control_transfer(dev_, proto::kVendorOut, request, value, 0, nullptr, 0, opt_.timeout_ms);
  if (r < 0) throw UsbError(usb_error(what, r));
}

void Link::reset() { control_out(proto::kReset, 0, "RESET"); }
void Link::set_options(uint16_t options) { control_out(proto::kSetOptions, options, "SET_OPTIONS"); }

PlayStats Link::play(const uint8_t* data, size_t len, const std::function<void(const Reply&)>& on_reply) {
  struct State {
    const std::function<void(const Reply&)>* on_reply;
    std::vector<uint8_t> in_bytes;  // IN data not yet a whole reply
    int active = 0;                 // transfers in flight
    bool ended = false;
    std::string error;
    PlayStats stats;
  } st{&on_reply, {}, 0, false, {}, {}};
  // One slot per transfer; its callback marks it free and handles what it carried.
  struct Slot {
    State* st = nullptr;
    libusb_transfer* t = nullptr;
    bool in = false, busy = false;
    bool stalled = false;  // the endpoint halted: cleared and the rest sent again
  };
  libusb_transfer_cb_fn done = [](libusb_transfer* t) {
    Slot* slot = static_cast<Slot*>(t->user_data);
    State* s = slot->st;
    slot->busy = false;
    --s->active;
    if (t->status == LIBUSB_TRANSFER_STALL) {
      slot->stalled = true;
      return;
    }
    if (t->status != LIBUSB_TRANSFER_COMPLETED) {
      if (t->status != LIBUSB_TRANSFER_CANCELLED && s->error.empty())
        s->error = std::string("bulk ") + (slot->in ? "IN" : "OUT") + " transfer " + transfer_status(t->status) +
                   (t->status == LIBUSB_TRANSFER_TIMED_OUT ? " after " + std::to_string(t->timeout) + " ms" : "");
      return;
    }
    if (!slot->in) {
      s->stats.bytes_out += static_cast<uint64_t>(t->actual_length);
      return;
    }
    s->stats.bytes_in += static_cast<uint64_t>(t->actual_length);
    s->in_bytes.insert(s->in_bytes.end(), t->buffer, t->buffer + t->actual_length);
    try {
      std::vector<Reply> replies;
      const size_t used = parse_replies(s->in_bytes.data(), s->in_bytes.size(), &replies);
      s->in_bytes.erase(s->in_bytes.begin(), s->in_bytes.begin() + static_cast<long>(used));
      for (const Reply& r : replies) {
        (*s->on_reply)(r);
        if (r.kind == proto::kEnd) s->ended = true;
      }
    } catch (const std::exception& e) {
      if (s->error.empty()) s->error = e.what();
    }
  };

  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Slot> outs(static_cast<size_t>(opt_.out_in_flight)), ins(static_cast<size_t>(opt_.in_in_flight));
  std::vector<std::vector<uint8_t>> in_bufs(ins.size(), std::vector<uint8_t>(opt_.transfer_bytes));
  for (Slot& s : outs) s = Slot{&st, libusb_alloc_transfer(0), false, false};
  for (Slot& s : ins) s = Slot{&st, libusb_alloc_transfer(0), true, false};
  auto submit = [&](Slot& s, uint8_t* buf, size_t n) {
    libusb_fill_bulk_transfer(s.t, dev_, s.in ? proto::kEpIn : proto::kEpOut, buf, static_cast<int>(n), done, &s,
                              opt_.timeout_ms);
    const int r = libusb_submit_transfer(s.t);
    if (r < 0) {
      if (st.error.empty()) st.error = usb_error(s.in ? "submitting a bulk IN transfer" : "submitting a bulk OUT transfer", r);
      return false;
    }
    s.busy = true;
    ++st.active;
    return true;
  };
  size_t sent = 0;
  bool end_sent = false;
  // A halted endpoint: clear the halt and send again what the transfer did not deliver (an IN
  // transfer is simply submitted again), a few times at most.
  auto recover = [&](Slot& s) {
    s.stalled = false;
    if (++st.stats.stalls > 3) {
      if (st.error.empty()) st.error = std::string("bulk ") + (s.in ? "IN" : "OUT") + " endpoint stalled 4 times";
      return;
    }
    const int r = libusb_clear_halt(dev_, s.in ? proto::kEpIn : proto::kEpOut);
    if (r < 0) {
      if (st.error.empty()) st.error = usb_error("clearing a halted endpoint", r);
      return;
    }
    const int got = s.t->actual_length > 0 ? s.t->actual_length : 0;
    if (!s.in) st.stats.bytes_out += static_cast<uint64_t>(got);
    if (s.in || got < s.t->length) submit(s, s.t->buffer + (s.in ? 0 : got), static_cast<size_t>(s.t->length - (s.in ? 0 : got)));
  };
  while (st.error.empty() && !st.ended) {
    for (auto* v : {&outs, &ins})
      for (Slot& s : *v)
        if (s.stalled && st.error.empty()) recover(s);
    for (Slot& s : outs)
      if (!s.busy && !s.stalled && sent < len && st.error.empty()) {
        const size_t n = std::min(opt_.transfer_bytes, len - sent);
        if (submit(s, const_cast<uint8_t*>(data + sent), n)) sent += n;  // libusb only reads an OUT buffer
      }
    for (size_t k = 0; k < ins.size(); ++k)
      if (!ins[k].busy && !ins[k].stalled && st.error.empty()) submit(ins[k], in_bufs[k].data(), in_bufs[k].size());
    bool outs_idle = true;
    for (const Slot& s : outs) outs_idle = outs_idle && !s.busy && !s.stalled;
    if (sent == len && outs_idle && !end_sent && st.error.empty()) {
      const int r = libusb_control_transfer(dev_, proto::kVendorOut, proto::kEndStream, 0, 0, nullptr, 0, opt_.timeout_ms);
      if (r < 0) st.error = usb_error("END_STREAM", r);
      end_sent = true;
    }
    timeval tv{0, 100000};
    const int r = libusb_handle_events_timeout_completed(ctx_, &tv, nullptr);
    if (r < 0 && r != LIBUSB_ERROR_INTERRUPTED && st.error.empty()) st.error = usb_error("handling USB events", r);
  }
  // Cancel what is still in flight and wait for it, for a bounded time.
  for (auto* v : {&outs, &ins})
    for (Slot& s : *v)
      if (s.busy) libusb_cancel_transfer(s.t);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(opt_.timeout_ms + 1000);
  while (st.active > 0 && std::chrono::steady_clock::now() < deadline) {
    timeval tv{0, 100000};
    libusb_handle_events_timeout_completed(ctx_, &tv, nullptr);
  }
  if (st.active == 0)  // else libusb still owns them: leaked rather than freed under it
    for (auto* v : {&outs, &ins})
      for (Slot& s : *v) libusb_free_transfer(s.t);
  st.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!st.error.empty()) throw UsbError(st.error);
  if (!st.ended) throw UsbError("the board did not finish the stream (no END reply)");
  return st.stats;
}

PlayStats play_resuming(const Link::Options& opt, const uint8_t* data, size_t len, uint16_t options, unsigned wait_ms,
                        int max_resumes, const std::function<void(const Reply&)>& on_reply,
                        const std::function<void(const std::string&)>& on_event) {
  // The stream's packets: where each starts, how long it is, sequence header or I-frame.
  struct Pk {
    size_t at, len;
    bool sequence, frame, iframe;
  };
  std::vector<Pk> packets;
  for (PacketReader rd;;) {
    const PacketEvent e = rd.next(data + rd.offset(), len - rd.offset(), true);
    if (e.kind == PacketEvent::kEnd) break;
    if (e.kind != PacketEvent::kPacket) continue;
    const bool seq = e.packet.type == PacketType::kSequence;
    const bool i = e.packet.type == PacketType::kFrame && e.packet.payload_len > 0 && e.packet.payload[0] == 0;
    packets.push_back({e.at, e.packet.total_len, seq, e.packet.type == PacketType::kFrame, i});
  }
  PlayStats total;
  size_t from = 0;          // the file offset the next attempt starts at
  size_t header_at = SIZE_MAX;  // the sequence header resent before it (SIZE_MAX: none)
  uint32_t frames = 0;      // frames reported so far (decode indices of later replies follow on)
  size_t last_frame_at = 0;
  bool any_frame = false;
  for (int attempt = 0;; ++attempt) {
    std::vector<uint8_t> sent;
    size_t hlen = 0;
    if (header_at != SIZE_MAX) {
      const Pk& h = *std::find_if(packets.begin(), packets.end(), [&](const Pk& p) { return p.at == header_at; });
      sent.assign(data + h.at, data + h.at + h.len);
      hlen = h.len;
    }
    sent.insert(sent.end(), data + from, data + len);
    const uint32_t base = frames;
    auto to_file = [&](uint32_t o) -> uint32_t {
      return o < hlen ? static_cast<uint32_t>(header_at + o) : static_cast<uint32_t>(from + (o - hlen));
    };
    try {
      Link link(opt);
      link.reset();
      link.set_options(options);
      const PlayStats st = link.play(sent.data(), sent.size(), [&](const Reply& r0) {
        Reply r = r0;
        if (r.kind == fw::usb::kFrame || r.kind == fw::usb::kError || r.kind == fw::usb::kSequence) r.offset = to_file(r.offset);
        if (r.kind == fw::usb::kFrame || r.kind == fw::usb::kSamples) r.index += base;
        if (r.kind == fw::usb::kFrame) {
          frames = r.index + 1;
          last_frame_at = r.offset;
          any_frame = true;
        }
        on_reply(r);
      });
      total.bytes_out += st.bytes_out;
      total.bytes_in += st.bytes_in;
      total.seconds += st.seconds;
      total.stalls += st.stalls;
      return total;
    } catch (const UsbError& e) {
      if (attempt >= max_resumes) throw;
      on_event(std::string("the board was lost (") + e.what() + "); waiting " + std::to_string(wait_ms) +
               " ms for it to come back");
    }
    // Wait for a board, then resume at the first I-frame after the last frame reported.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(wait_ms);
    while (Link::list(opt).empty()) {
      if (std::chrono::steady_clock::now() >= deadline)
        throw UsbError("the board did not come back within " + std::to_string(wait_ms) + " ms");
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    size_t next = len;
    uint32_t skipped = 0;
    header_at = SIZE_MAX;
    for (const Pk& p : packets) {
      if (p.sequence && (next == len)) header_at = p.at;  // the header in force at the resume point
      if (any_frame && p.at <= last_frame_at) continue;
      if (p.iframe && next == len) next = p.at;
      if (p.frame && !p.iframe && next == len) ++skipped;
    }
    on_event("resuming at byte " + std::to_string(next) + " (an I-frame); " + std::to_string(skipped) +
             " frames before it skipped");
    from = next;
    if (from >= len) return total;
  }
}

}  // namespace gv::usb
