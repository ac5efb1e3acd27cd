// gv host: stream decoding with bounded memory and limits (see decode.hpp).
#include "host/decode.hpp"

#include "fast/kernels.hpp"

#include "model/bits.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace gv {

uint32_t SequenceInfo::expected() const {
  uint32_t last = 0;
  for (size_t d = seen.size(); d > 0; --d)
    if (seen[d - 1]) { last = static_cast<uint32_t>(d); break; }
  return std::max(header.frame_count <= max_frames ? header.frame_count : 0, last);
}

std::vector<uint32_t> SequenceInfo::missing() const {
  std::vector<uint32_t> r;
  const uint32_t e = expected();
  for (uint32_t d = 0; d < e; ++d)
    if (d >= seen.size() || !seen[d]) r.push_back(d);
  return r;
}

std::vector<std::string> DecodeReport::messages() const {
  std::vector<std::string> r;
  for (const StreamError& e : errors) r.push_back(path + ": byte " + std::to_string(e.offset) + ": " + e.text);
  return r;
}

namespace {

constexpr size_t kChunk = 1u << 16;  // bytes read from a file at a time

// The model's sink, applying the limits and the bookkeeping.
struct Session {
  const DecodeLimits& limits;
  FrameConsumer& out;
  Progress* progress;
  DecodeReport& report;
  std::vector<uint8_t> ws;
  std::string refused;  // why the last sequence header was refused, for its error message
  uint64_t frames = 0, samples = 0;
  std::exception_ptr failure;  // thrown by the consumer or a limit; ends decoding
  int lod = 0;
  MeshLayer mesh;  // the original-connectivity layer of the current sequence (§17)
  size_t pending_at = 0;  // the packet of the frame awaiting its vertex packet

  // A frame of the layer's sequence that no vertex packet followed.
  void missing_vertices() {
    if (mesh.pending() < 0) return;
    report.errors.push_back({pending_at, Status::kBadVertices, false,
                             "frame " + std::to_string(mesh.pending()) + ": no vertex packet follows it (its original vertices are missing)"});
    mesh.clear_pending();
  }

  void layer(const Packet& p, size_t offset) {
    if (report.sequences.empty()) {
      report.errors.push_back({offset, Status::kNoSequenceHeader, false, status_text(Status::kNoSequenceHeader)});
      return;
    }
    SequenceInfo& s = report.sequences.back();
    if (p.type == PacketType::kMesh) {
      missing_vertices();
      const Status st = mesh.header(p.payload, p.payload_len);
      if (st != Status::kOk) {
        report.errors.push_back({offset, st, false, std::string("mesh header: ") + status_text(st)});
        return;
      }
      out.mesh(s, mesh.mesh());
      return;
    }
    if (!mesh.active()) {
      report.errors.push_back({offset, Status::kBadVertices, false, "vertex packet without a valid mesh header in its sequence"});
      return;
    }
    VertexFrame v;
    const long long want = mesh.pending();
    const Status st = mesh.vertices(p.payload, p.payload_len, &v);
    if (st != Status::kOk) {
      report.errors.push_back({offset, st, false,
                               "vertex packet" + (want >= 0 ? " of frame " + std::to_string(want) : std::string()) + ": " + status_text(st)});
      mesh.clear_pending();  // reported here: not again as a frame that no vertex packet followed
      return;
    }
    out.vertices(s, v);
  }

  Status sequence(const SequenceHeader& h, size_t offset, size_t bytes, uint8_t** w) {
    refused.clear();
    auto over = [&](const char* what, long long v, long long lim, const char* flag) {
      refused = std::string(what) + " " + std::to_string(v) + " exceeds the decoder's limit of " + std::to_string(lim) + " (" + flag + ")";
    };
    if (h.n > limits.max_grid) over("grid size", h.n, limits.max_grid, "--max-grid");
    else if (h.patch_grid > limits.max_patch_grid) over("patch grid", h.patch_grid, limits.max_patch_grid, "--max-patches");
    else if (h.overlap > limits.max_overlap) over("overlap", h.overlap, limits.max_overlap, "--max-overlap");
    else if (setup_work(h) > limits.max_setup)
      over("setup work (patch weights: P^2 min(N, N/P + 2 O)^2 samples)", static_cast<long long>(setup_work(h)),
           static_cast<long long>(limits.max_setup), "--max-setup");
    if (!refused.empty()) return Status::kLimitExceeded;
    if (ws.size() < bytes) {
      ws.clear();
      ws.shrink_to_fit();
      ws.resize(bytes);
    }
    *w = ws.data();
    SequenceInfo s;
    s.index = static_cast<uint32_t>(report.sequences.size());
    s.offset = offset;
    s.header = h;
    s.max_frames = limits.max_frames;
    s.header.stitch_groups = s.header.stitch_runs = nullptr;
    report.sequences.push_back(std::move(s));
    missing_vertices();
    mesh.start(h, lod);
    return Status::kOk;
  }

  void frame(const DecodedFrame& f, size_t offset) {
    SequenceInfo& s = report.sequences.back();
    s.m = f.n;
    const uint64_t area = static_cast<uint64_t>(f.n) * f.n * kChannels;
    if (++frames > limits.max_frames || (samples += area) > limits.max_samples) {
      const std::string what = frames > limits.max_frames
                                   ? "the stream has more than " + std::to_string(limits.max_frames) + " frames (--max-frames)"
                                   : "the stream decodes to more than " + std::to_string(limits.max_samples) + " samples (--max-samples)";
      throw std::runtime_error(report.path + ": " + what);
    }
    if (f.display >= limits.max_frames) {
      report.errors.push_back({offset, Status::kLimitExceeded, false,
                               "sequence " + std::to_string(s.index) + ": display index " + std::to_string(f.display) +
                                   " exceeds the decoder's limit of " + std::to_string(limits.max_frames) + " frames (--max-frames)"});
      return;
    }
    if (s.seen.size() <= f.display) s.seen.resize(std::max<size_t>(f.display + 1, s.seen.size() * 2), 0);
    if (s.seen[f.display]) {
      report.errors.push_back({offset, Status::kBadIndex, false,
                               "sequence " + std::to_string(s.index) + ": display index " + std::to_string(f.display) +
                                   " decoded twice (the second is dropped)"});
      return;
    }
    s.seen[f.display] = 1;
    ++s.decoded;
    out.frame(s, f);
    if (mesh.active()) {
      missing_vertices();
      mesh.frame(f);
      pending_at = offset;
    }
    if (progress) progress->tick(frames);
  }

  void error(size_t offset, Status st, bool skipped) {
    std::string text = skipped ? "frame skipped until the next I-frame" : status_text(st);
    if (st == Status::kLimitExceeded && !refused.empty()) text = "sequence header: " + refused;
    else if (st == Status::kLimitExceeded) text = "packet longer than the decoder's limit of " + std::to_string(limits.max_packet) + " bytes (--max-packet)";
    refused.clear();  // the reason belongs to the header just refused, not to a later packet
    report.errors.push_back({offset, st, skipped, text});
    mesh.drop_references();  // the stream decoder emptied its reference buffer too
  }
};

StreamSink make_sink(Session& s) {
  StreamSink k;
  k.ctx = &s;
  k.sequence = [](void* c, const SequenceHeader& h, size_t off, size_t bytes, uint8_t** w) {
    Session& x = *static_cast<Session*>(c);
    if (x.failure) return Status::kLimitExceeded;
    try {
      const Status st = x.sequence(h, off, bytes, w);
      if (st == Status::kOk) x.out.sequence(x.report.sequences.back());
      return st;
    } catch (...) {
      x.failure = std::current_exception();
      return Status::kLimitExceeded;
    }
  };
  k.frame = [](void* c, const DecodedFrame& f, size_t off) {
    Session& x = *static_cast<Session*>(c);
    if (x.failure) return;
    try {
      x.frame(f, off);
    } catch (...) {
      x.failure = std::current_exception();
    }
  };
  k.error = [](void* c, size_t off, Status st, bool skipped) {
    Session& x = *static_cast<Session*>(c);
    if (!x.failure) x.error(off, st, skipped);
  };
  k.layer = [](void* c, const Packet& p, size_t off) {
    Session& x = *static_cast<Session*>(c);
    if (x.failure) return;
    try {
      x.layer(p, off);
    } catch (...) {
      x.failure = std::current_exception();
    }
  };
  return k;
}

void check_first(const std::string& name, const uint8_t* data, size_t len, int lod, Progress* progress) {
  SequenceHeader h;
  const Status hs = peek_sequence_header(data, len, &h);
  if (hs != Status::kOk) throw std::runtime_error(name + ": first packet: " + status_text(hs));
  if (lod < 0 || lod > h.levels)
    throw std::runtime_error("--lod " + std::to_string(lod) + ": the stream has " + std::to_string(h.levels) + " levels");
  if (progress) progress->reset(h.frame_count);
}

}  // namespace

struct StreamPump::State {
  State(std::string name, int lod, const DecodeLimits& l, FrameConsumer& out, Progress* progress)
      : limits(l),
        session{limits, out, progress, report, {}, {}, 0, 0, nullptr, lod, {}, 0},
        dec(lod, make_sink(session), l.kernels ? l.kernels : &fast::best(), limits.max_packet) {
    report.path = std::move(name);
  }
  // The next bytes of the stream into dst[0..n): from the file, or from memory.
  size_t read(uint8_t* dst, size_t n) {
    if (!file) {
      const size_t k = std::min(n, len - pos);
      if (k) std::memcpy(dst, data + pos, k);
      pos += k;
      return k;
    }
    const size_t k = std::fread(dst, 1, n, file);
    if (k == 0 && std::ferror(file)) throw std::runtime_error(report.path + ": read error: " + std::strerror(errno));
    return k;
  }
  // Holds at least `want` bytes from the decoder's offset on, or all that is left.
  void fill(size_t want) {
    while (!eof && buf.size() < want) {
      const size_t old = buf.size();
      buf.resize(std::max(want, old + kChunk));
      const size_t got = read(buf.data() + old, buf.size() - old);
      buf.resize(old + got);
      report.bytes += got;
      eof = got == 0;
    }
  }
  DecodeLimits limits;  // a copy: the pump may outlive the caller's
  DecodeReport report;
  Session session;
  StreamDecoder dec;
  std::FILE* file = nullptr;
  bool close = false;
  const uint8_t* data = nullptr;
  size_t len = 0, pos = 0;
  std::vector<uint8_t> buf;  // the stream's bytes from dec.offset() on: at most a packet and a chunk
  bool eof = false, done = false;
};

StreamPump::StreamPump(const std::string& path, int lod, const DecodeLimits& limits, FrameConsumer& out, Progress* progress)
    : s_(std::make_unique<State>(path, lod, limits, out, progress)) {
  s_->file = is_stdio(path) ? stdin : std::fopen(path.c_str(), "rb");
  if (!s_->file) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  s_->close = s_->file != stdin;
  start(lod, progress);
}

StreamPump::StreamPump(const std::string& name, const uint8_t* data, size_t len, int lod, const DecodeLimits& limits,
                       FrameConsumer& out, Progress* progress)
    : s_(std::make_unique<State>(name, lod, limits, out, progress)) {
  s_->data = data;
  s_->len = len;
  start(lod, progress);
}

StreamPump::~StreamPump() {
  if (s_ && s_->close) std::fclose(s_->file);
}

void StreamPump::start(int lod, Progress* progress) {
  State& s = *s_;
  s.fill(kChunk);
  if (s.buf.size() >= kPacketHeaderBytes) {  // a sequence header longer than a chunk: all of it
    ByteReader r(s.buf.data() + 6, 4);
    const uint64_t total = uint64_t{r.u32()} + kPacketOverhead;
    if (total <= s.session.limits.max_packet) s.fill(static_cast<size_t>(total));
  }
  check_first(s.report.path, s.buf.data(), s.buf.size(), lod, progress);
}

bool StreamPump::step() {
  State& s = *s_;
  if (s.done) return false;
  if (!s.dec.ended() && !s.session.failure) {
    s.fill(s.dec.need());  // need() always exceeds what the last feed left unconsumed
    const size_t used = s.dec.feed(s.buf.data(), s.buf.size(), s.eof, 1);
    s.buf.erase(s.buf.begin(), s.buf.begin() + static_cast<std::ptrdiff_t>(used));
  }
  if (s.session.failure) {
    s.done = true;
    std::rethrow_exception(s.session.failure);
  }
  if (!s.dec.ended()) return true;
  s.done = true;
  s.session.missing_vertices();
  s.report.summary = s.dec.summary();
  if (s.session.progress) s.session.progress->finish();
  return false;
}

const DecodeReport& StreamPump::report() const { return s_->report; }

DecodeReport decode_file(const std::string& path, int lod, const DecodeLimits& limits, FrameConsumer& out,
                         Progress* progress) {
  StreamPump p(path, lod, limits, out, progress);
  while (p.step()) {
  }
  return p.report();
}

DecodeReport decode_bytes(const std::string& name, const uint8_t* data, size_t len, int lod, const DecodeLimits& limits,
                          FrameConsumer& out, Progress* progress) {
  StreamPump p(name, data, len, lod, limits, out, progress);
  while (p.step()) {
  }
  return p.report();
}

}  // namespace gv
