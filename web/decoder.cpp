// gv web player: the C interface of web/decoder.hpp over the model's StreamDecoder.
#include "decoder.hpp"

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "model/decoder.hpp"
#include "model/output.hpp"

using namespace gv;

namespace {

// The patch-weight setup a sequence may ask for: host/decode.hpp's DecodeLimits::max_setup.
constexpr uint64_t kMaxSetup = 1ull << 24;

struct SeqEntry {
  uint32_t offset, length;  // the sequence header packet in the stream
};
struct IEntry {
  uint32_t display, offset, sequence;  // an I-frame packet, in the sequence it belongs to
};

}  // namespace

struct GvwDecoder {
  explicit GvwDecoder(int lod, uint32_t max_bytes, int max_grid)
      : stream(lod, sink(this), max_packet(max_bytes)), lod(lod), max_bytes(max_bytes), max_grid(max_grid) {}

  static StreamSink sink(GvwDecoder* self);
  static size_t max_packet(uint32_t max_bytes) {
    return max_bytes < kMaxPacketPayload + kPacketOverhead ? max_bytes : kMaxPacketPayload + kPacketOverhead;
  }
  // The stream offset of the decoder's position v: before `split` it reads the sequence header
  // kept at `head`, from there on the stream from `resume` (a restart at an I-frame).
  uint32_t absolute(size_t v) const {
    return static_cast<uint32_t>(v < split ? head + v : resume + (v - split));
  }

  StreamDecoder stream;
  int lod;
  uint32_t max_bytes;
  int max_grid;
  std::vector<uint8_t> bytes;  // the stream so far; size() - spare is committed
  uint32_t size = 0;
  bool finished = false;
  size_t split = 0;
  uint32_t head = 0, resume = 0;

  std::vector<uint8_t> ws;
  std::vector<SeqEntry> seqs;
  std::vector<IEntry> iframes;
  uint32_t cur_seq = 0;
  SequenceHeader h{};
  int seq_lod = 0;

  // The event of the last callback (one per gvw_next).
  int32_t event = kGvwNeedMore;
  size_t event_at = 0;
  DecodedFrame frame{};
  std::vector<int16_t> samples;
  std::vector<uint32_t> index;  // gvw_grid_index's last grid
  int index_m = 0;
  uint32_t frame_bytes = 0;
  Status err = Status::kOk;
  bool skipped = false;
  std::string err_text, last_error;
};

StreamSink GvwDecoder::sink(GvwDecoder* self) {
  StreamSink s;
  s.ctx = self;
  s.sequence = [](void* ctx, const SequenceHeader& h, size_t at, size_t bytes, uint8_t** ws) {
    GvwDecoder& d = *static_cast<GvwDecoder*>(ctx);
    d.last_error.clear();
    if (h.n > d.max_grid || setup_work(h) > kMaxSetup) {
      d.last_error = h.n > d.max_grid ? "grid " + std::to_string(h.n) + " beyond this player's " + std::to_string(d.max_grid)
                                      : "patch-weight setup of " + std::to_string(setup_work(h)) + " samples beyond " +
                                            std::to_string(kMaxSetup);
      return Status::kLimitExceeded;
    }
    if (d.ws.size() < bytes) d.ws.resize(bytes);
    *ws = d.ws.data();
    d.h = h;
    d.seq_lod = d.lod;
    d.event = kGvwSequence;
    d.event_at = at;
    return Status::kOk;
  };
  s.frame = [](void* ctx, const DecodedFrame& f, size_t at) {
    GvwDecoder& d = *static_cast<GvwDecoder*>(ctx);
    d.frame = f;
    const size_t plane = static_cast<size_t>(f.n) * f.n;
    d.samples.resize(plane * kChannels);
    for (int c = 0; c < kChannels; ++c) std::memcpy(d.samples.data() + c * plane, f.plane[c], plane * sizeof(int16_t));
    d.event = kGvwFrame;
    d.event_at = at;
  };
  s.error = [](void* ctx, size_t at, Status st, bool skipped) {
    GvwDecoder& d = *static_cast<GvwDecoder*>(ctx);
    d.event = kGvwError;
    d.event_at = at;
    d.err = st;
    d.skipped = skipped;
    d.err_text = status_text(st);
    if (st == Status::kLimitExceeded && !d.last_error.empty()) d.err_text += " (" + d.last_error + ")";
  };
  return s;
}

GVW_API GvwDecoder* gvw_create(int32_t lod, uint32_t max_bytes, int32_t max_grid) {
  if (lod < 0 || lod > kMaxLevels || max_grid < kMinGrid) return nullptr;
  return new GvwDecoder(lod, max_bytes, max_grid);
}

GVW_API void gvw_destroy(GvwDecoder* d) { delete d; }

GVW_API uint8_t* gvw_reserve(GvwDecoder* d, uint32_t len) {
  if (d->finished || len > d->max_bytes - d->size) {
    d->last_error = d->finished ? "the stream was finished" : "the stream passes this player's limit of " +
                                                                  std::to_string(d->max_bytes) + " bytes";
    return nullptr;
  }
  if (d->bytes.size() < d->size + len) d->bytes.resize(d->size + len);
  return d->bytes.data() + d->size;
}

GVW_API void gvw_commit(GvwDecoder* d, uint32_t len) {
  if (len <= d->bytes.size() - d->size) d->size += len;
}

GVW_API void gvw_finish(GvwDecoder* d) { d->finished = true; }
GVW_API uint32_t gvw_bytes(const GvwDecoder* d) { return d->size; }

GVW_API int32_t gvw_next(GvwDecoder* d) {
  for (;;) {
    if (d->stream.ended()) return kGvwEnd;
    d->event = kGvwNeedMore;
    const size_t v = d->stream.offset();
    const bool in_head = v < d->split;
    const uint32_t a = d->absolute(v);
    const size_t avail = in_head ? d->split - v : d->size - a;
    const bool eof = !in_head && d->finished;
    const size_t used = d->stream.feed(d->bytes.data() + a, avail, eof, 1);
    const size_t end = d->stream.offset();
    if (d->event == kGvwSequence) {
      const uint32_t at = d->absolute(d->event_at);
      size_t k = 0;
      while (k < d->seqs.size() && d->seqs[k].offset != at) ++k;
      if (k == d->seqs.size()) d->seqs.push_back({at, static_cast<uint32_t>(end - d->event_at)});
      d->cur_seq = static_cast<uint32_t>(k);
      return kGvwSequence;
    }
    if (d->event == kGvwFrame) {
      const uint32_t at = d->absolute(d->event_at);
      d->frame_bytes = static_cast<uint32_t>(end - d->event_at);
      if (d->frame.type == FrameType::kI) {
        bool known = false;
        for (const IEntry& e : d->iframes) known |= e.offset == at;
        if (!known) d->iframes.push_back({d->frame.display, at, d->cur_seq});
      }
      return kGvwFrame;
    }
    if (d->event == kGvwError) return kGvwError;
    if (d->stream.ended()) return kGvwEnd;
    if (used == 0) {
      // The kept header always holds a whole packet; if it did not parse as one, start over.
      if (in_head) gvw_seek(d, d->lod, 0);
      return kGvwNeedMore;
    }
  }
}

GVW_API int32_t gvw_seek(GvwDecoder* d, int32_t lod, uint32_t display) {
  if (lod < 0 || lod > kMaxLevels) lod = d->lod;
  d->lod = lod;
  d->stream.reset();
  d->stream.set_lod(lod);
  const IEntry* best = nullptr;
  for (const IEntry& e : d->iframes)
    if (e.sequence == d->cur_seq && e.display <= display && (!best || e.display > best->display)) best = &e;
  if (!best) {
    d->split = 0;
    d->head = d->resume = 0;
    return -1;
  }
  const SeqEntry& s = d->seqs[best->sequence];
  d->split = s.length;
  d->head = s.offset;
  d->resume = best->offset;
  return static_cast<int32_t>(best->display);
}

GVW_API uint32_t gvw_frame_display(const GvwDecoder* d) { return d->frame.display; }
GVW_API int32_t gvw_frame_type(const GvwDecoder* d) { return static_cast<int32_t>(d->frame.type); }
GVW_API int32_t gvw_frame_size(const GvwDecoder* d) { return d->frame.n; }
GVW_API const int16_t* gvw_frame_samples(const GvwDecoder* d) { return d->samples.data(); }
GVW_API uint32_t gvw_frame_offset(const GvwDecoder* d) { return d->absolute(d->event_at); }
GVW_API uint32_t gvw_frame_bytes(const GvwDecoder* d) { return d->frame_bytes; }
GVW_API uint32_t gvw_frame_sequence(const GvwDecoder* d) { return d->cur_seq; }

GVW_API const uint32_t* gvw_grid_index(GvwDecoder* d, int32_t m) {
  if (m < 2 || m > d->max_grid) return nullptr;
  if (d->index_m != m) {
    d->index.resize(3 * grid_triangle_count(m));
    grid_triangles(m, d->index.data());
    d->index_m = m;
  }
  return d->index.data();
}

GVW_API int32_t gvw_seq_grid(const GvwDecoder* d) { return d->h.n; }
GVW_API int32_t gvw_seq_levels(const GvwDecoder* d) { return d->h.levels; }
GVW_API int32_t gvw_seq_lod(const GvwDecoder* d) { return d->seq_lod; }
GVW_API double gvw_seq_fps(const GvwDecoder* d) {
  return d->h.fps_den ? static_cast<double>(d->h.fps_num) / d->h.fps_den : 0.0;
}
GVW_API uint32_t gvw_seq_frames(const GvwDecoder* d) { return d->h.frame_count; }
GVW_API double gvw_seq_origin(const GvwDecoder* d, int32_t c) {
  return c >= 0 && c < kChannels ? std::ldexp(static_cast<double>(d->h.origin[c]), -d->h.exponent) : 0.0;
}
GVW_API double gvw_seq_step(const GvwDecoder* d, int32_t c) {
  return c >= 0 && c < kChannels ? std::ldexp(static_cast<double>(d->h.step[c]), -d->h.exponent) : 0.0;
}

GVW_API uint32_t gvw_error_offset(const GvwDecoder* d) { return d->absolute(d->event_at); }
GVW_API int32_t gvw_error_skipped(const GvwDecoder* d) { return d->skipped ? 1 : 0; }
GVW_API const char* gvw_error_text(const GvwDecoder* d) { return d->err_text.c_str(); }
GVW_API const char* gvw_last_error(const GvwDecoder* d) { return d->last_error.c_str(); }
