// gv reference model: frame and stream decoding (docs/bitstream.md §12-§13).
#include "decoder.hpp"

#include "bits.hpp"

#include "affine.hpp"
#include "blend.hpp"
#include "idwt.hpp"
#include "kernels.hpp"

namespace gv {

namespace {

constexpr size_t kAlign = 64;
inline size_t align_up(size_t v) { return (v + kAlign - 1) & ~(kAlign - 1); }

struct Layout {
  Coef* coef[kChannels];
  Coef* line[kChannels];
  uint8_t* ework[kChannels];
  size_t ework_len;
  Sample* frames;     // 5 frames x 3 channels x m*m: stores 0..2, pred, p1
  WeightEntry* weights;
  uint8_t* wscratch;
  size_t wscratch_len;
  uint32_t* plan0_start;
  uint32_t* plan0_member;
  uint32_t* plan_start;
  uint32_t* plan_member;
  int32_t* affine0;
  int32_t* affine1;
  int32_t* blend;
  size_t total;
};

Layout carve(const SequenceHeader& h, int lod, int lanes, uint8_t* base) {
  Carver c{base, kAlign};
  Layout l{};
  const int n = h.n, m = lod_size(n, lod);
  const size_t area = static_cast<size_t>(n) * n, marea = static_cast<size_t>(m) * m;
  const size_t patches = static_cast<size_t>(kMaxPatchGrid) * kMaxPatchGrid;
  l.ework_len = entropy_workspace_bytes(n, h.levels);
  for (int k = 0; k < lanes; ++k) {  // one set a channel decoded at once (Kernels::lanes)
    l.coef[k] = c.take<Coef>(area);
    l.line[k] = c.take<Coef>(area);  // idwt scratch: the transposed level grid
    l.ework[k] = c.take<uint8_t>(l.ework_len);
  }
  l.frames = c.take<Sample>(5 * kChannels * marea);
  l.weights = c.take<WeightEntry>(weight_entries(n));
  l.wscratch_len = weights_scratch_bytes(n);
  l.wscratch = c.take<uint8_t>(l.wscratch_len);
  l.plan0_start = c.take<uint32_t>(stitch_plan_words(n));
  l.plan0_member = c.take<uint32_t>(stitch_plan_words(n));
  l.plan_start = c.take<uint32_t>(stitch_plan_words(n));
  l.plan_member = c.take<uint32_t>(stitch_plan_words(n));
  l.affine0 = c.take<int32_t>(patches * kAffineCoefs);
  l.affine1 = c.take<int32_t>(patches * kAffineCoefs);
  l.blend = c.take<int32_t>(patches * kBlendCoefs);
  l.total = c.used + kAlign;  // room to align the caller's base pointer
  return l;
}

}  // namespace

uint64_t setup_work(const SequenceHeader& h) {
  const uint64_t p = h.patch_grid;
  const uint64_t ceil_block = (h.n + p - 1) / p;
  const uint64_t side = ceil_block + 2u * h.overlap < h.n ? ceil_block + 2u * h.overlap : h.n;
  return p * p * side * side;
}

size_t Decoder::workspace_bytes(const SequenceHeader& h, int lod, int lanes) {
  return carve(h, lod, lanes, nullptr).total;
}

Decoder::Decoder(const Kernels* k) : k_(k ? k : &reference_kernels()) {}

size_t Decoder::workspace_needed(const SequenceHeader& h, int lod) const {
  return workspace_bytes(h, lod, k_->lanes);
}

Status Decoder::start(const SequenceHeader& h, int lod, uint8_t* ws, size_t ws_len) {
  started_ = false;
  if (lod < 0 || lod > h.levels) return Status::kBadGrid;
  const size_t need = workspace_needed(h, lod);
  if (ws_len < need) return Status::kWorkspaceTooSmall;
  uint8_t* base = reinterpret_cast<uint8_t*>(align_up(reinterpret_cast<uintptr_t>(ws)));
  const Layout l = carve(h, lod, k_->lanes, base);
  h_ = h;
  lod_ = lod;
  m_ = lod_size(h.n, lod);
  for (int k = 0; k < k_->lanes; ++k) {
    coef_[k] = l.coef[k];
    line_[k] = l.line[k];
    ework_[k] = l.ework[k];
  }
  ework_len_ = l.ework_len;
  const size_t marea = static_cast<size_t>(m_) * m_;
  Sample* f = l.frames;
  for (int s = 0; s < 3; ++s)
    for (int c = 0; c < kChannels; ++c) store_[s][c] = f + (s * kChannels + c) * marea;
  for (int c = 0; c < kChannels; ++c) {
    pred_[c] = f + (3 * kChannels + c) * marea;
    p1_[c] = f + (4 * kChannels + c) * marea;
  }
  weights_ = l.weights;
  affine_[0] = l.affine0;
  affine_[1] = l.affine1;
  blend_ = l.blend;
  const StitchPlan plan0 = build_stitch_plan(h, 0, l.plan0_start, l.plan0_member);
  plan_ = build_stitch_plan(h, lod, l.plan_start, l.plan_member);
  const Status st = derive_weights(h, plan0, weights_, l.wscratch, l.wscratch_len);
  if (st != Status::kOk) return st;
  weights_lod(weights_, h.n, lod);
  h_.stitch_groups = h_.stitch_runs = nullptr;  // the view is not kept
  reset_references();
  started_ = true;
  return Status::kOk;
}

Status Decoder::predict(const FrameHeader& fh, const Sample* const** pred) {
  last_pred_ = nullptr;
  if (!started_) return Status::kNoSequenceHeader;
  int ref[2] = {-1, -1};
  const int nrefs = fh.type == FrameType::kB ? 2 : (fh.type == FrameType::kP ? 1 : 0);
  for (int r = 0; r < nrefs; ++r) {
    ref[r] = refs_.find(fh.ref[r]);
    if (ref[r] < 0) return Status::kBadReference;
  }
  const Status st = parse_side(h_, fh, affine_[0], affine_[1], blend_);
  if (st != Status::kOk) return st;
  const int bd = h_.bit_depth;
  *pred = nullptr;  // I-frame: the prediction is 0 (§12.2)
  for (int r = 0; r < nrefs; ++r) {
    const Sample* const* src = store_[ref[r]];
    if (fh.tmode[r] == TransformMode::kIdentity) {
      for (int c = 0; c < kChannels; ++c) predp_[r][c] = src[c];
      continue;
    }
    Sample* const* dst = r == 0 ? pred_ : p1_;
    const int count = transform_count(h_, fh.tmode[r]);
    affine_centers(src, h_.n, lod_, h_.patch_grid, count, centers_[r]);
    const AffineParams ap{affine_[r], centers_[r], count, fh.affine_frac, fh.translation_frac};
    AffineRow rows[kMaxPatchGrid * kMaxPatchGrid * kChannels];
    affine_fold(ap, rows);
    k_->affine(src, dst, static_cast<size_t>(m_) * m_, bd, ap.frac, rows, count, count == 1 ? nullptr : weights_);
    for (int c = 0; c < kChannels; ++c) predp_[r][c] = dst[c];
    if (observer_.seen) observer_.seen(observer_.ctx, r == 0 ? Stage::kAffine0 : Stage::kAffine1, dst, m_);
  }
  if (nrefs == 1) *pred = predp_[0];
  if (nrefs == 2) {
    const BlendParams bp{blend_, blend_count(h_, fh.bmode), fh.blend_frac, fh.gamma_frac};
    // The output may alias P0 (pred_): blend reads sample i of each input before writing it.
    BlendRow rows[kMaxPatchGrid * kMaxPatchGrid * kChannels];
    blend_fold(bp, bp.count, rows);
    k_->blend(predp_[0], predp_[1], pred_, static_cast<size_t>(m_) * m_, bd, bp.frac, rows, bp.count,
              bp.count == 1 ? nullptr : weights_);
    for (int c = 0; c < kChannels; ++c) predp_[0][c] = pred_[c];
    *pred = predp_[0];
  }
  last_pred_ = *pred;
  return Status::kOk;
}

Status Decoder::decode_frame(const uint8_t* payload, size_t len, DecodedFrame* out) {
  if (!started_) return Status::kNoSequenceHeader;
  FrameHeader fh;
  Status st = parse_frame_header(payload, len, &fh);
  if (st != Status::kOk) return st;
  const Sample* const* pred = nullptr;
  const int dst = refs_.free_store();
  Sample* const* rec = store_[dst];
  const size_t marea = static_cast<size_t>(m_) * m_;
  if (k_->lanes == kChannels && k_->parallel) {
    // The prediction and the three channels' residuals are independent until reconstruction:
    // with a buffer set per channel (lanes) the kernel table may compute all four at once. The
    // first failure in the sequential order below is the one returned.
    struct Job {
      Decoder* d;
      const FrameHeader* fh;
      const Sample* const** pred;
      DecodedFrame* out;
      Status st[1 + kChannels];
    } job{this, &fh, &pred, out, {}};
    k_->parallel(1 + kChannels, [](void* arg, int t) {
      Job& j = *static_cast<Job*>(arg);
      j.st[t] = t == 0 ? j.d->predict(*j.fh, j.pred) : j.d->residual(*j.fh, t - 1, t - 1, &j.out->stats[t - 1]);
    }, &job);
    for (const Status s : job.st)
      if (s != Status::kOk) return s;
    for (int c = 0; c < kChannels; ++c) k_->reconstruct(pred ? pred[c] : nullptr, coef_[c], rec[c], marea, h_.bit_depth);
  } else {
    st = predict(fh, &pred);
    if (st != Status::kOk) return st;
    for (int c = 0; c < kChannels; ++c) {
      const int lane = k_->lanes == 1 ? 0 : c;
      st = residual(fh, c, lane, &out->stats[c]);
      if (st != Status::kOk) return st;
      k_->reconstruct(pred ? pred[c] : nullptr, coef_[lane], rec[c], marea, h_.bit_depth);
    }
  }
  if (observer_.seen) observer_.seen(observer_.ctx, Stage::kReconstruction, rec, m_);
  stitch(rec, plan_);

  if (fh.type != FrameType::kB) refs_.push(dst, fh.display);
  out->display = fh.display;
  out->type = fh.type;
  out->n = m_;
  for (int c = 0; c < kChannels; ++c) out->plane[c] = rec[c];
  return Status::kOk;
}

Status Decoder::residual(const FrameHeader& fh, int c, int lane, ChannelStats* stats) {
  const int bd = h_.bit_depth;
  const ChannelParams cp{h_.n, h_.levels, bd, h_.shifts, fh.top_plane[c]};
  const Status st = decode_channel(fh.payload[c], fh.payload_len[c], cp, coef_[lane], ework_[lane], ework_len_, stats);
  if (st != Status::kOk) return st;
  lod_select(coef_[lane], h_.n, lod_);
  k_->idwt(coef_[lane], m_, h_.levels - lod_, h_.filter, bd, line_[lane]);
  return Status::kOk;
}

Status peek_sequence_header(const uint8_t* data, size_t len, SequenceHeader* h) {
  Packet p;
  const Status st = parse_packet(data, len, &p);
  if (st != Status::kOk) return st;
  if (p.type != PacketType::kSequence) return Status::kNoSequenceHeader;
  return parse_sequence_header(p.payload, p.payload_len, h);
}

namespace {

bool is_footer(const uint8_t* p, size_t left) {
  if (left != kFooterBytes) return false;
  for (int i = 0; i < 4; ++i)
    if (p[8 + i] != kFooterMagic[i]) return false;
  return true;
}

// The first position in data[from, len) holding the sync bytes, or len.
size_t next_sync(const uint8_t* data, size_t len, size_t from) {
  for (size_t i = from; i + 4 <= len; ++i)
    if (data[i] == kSync[0] && data[i + 1] == kSync[1] && data[i + 2] == kSync[2] &&
        data[i + 3] == kSync[3])
      return i;
  return len;
}

}  // namespace

PacketEvent PacketReader::next(const uint8_t* data, size_t len, bool eof) {
  size_t used = 0;
  PacketEvent e{PacketEvent::kNeedMore, 0, {}, Status::kOk};
  while (!ended_) {
    const uint8_t* p = data + used;
    const size_t left = len - used, at = offset_ + used;
    if (scanning_) {  // after a corrupt packet: the next sync bytes (§13)
      const size_t i = next_sync(p, left, 0);
      if (i < left) {
        used += i;
        scanning_ = false;
        continue;
      }
      if (eof) { used = len; ended_ = true; break; }
      used += left > 3 ? left - 3 : 0;  // keep a sync word's first bytes
      need_ = len - used + 1;
      break;
    }
    if (left == 0 && eof) { ended_ = true; break; }
    // Only the end of the stream tells a footer from a corrupt packet; no packet is that short.
    if (!eof && left <= kFooterBytes) { need_ = kFooterBytes + 1; break; }
    if (eof && is_footer(p, left)) { footer_ = true; used = len; ended_ = true; break; }
    size_t total = 0;  // the packet's length, once its header is here and its sync matches
    if (left >= kPacketHeaderBytes && p[0] == kSync[0] && p[1] == kSync[1] && p[2] == kSync[2] && p[3] == kSync[3]) {
      ByteReader r(p + 6, 4);
      const uint32_t plen = r.u32();
      total = plen <= kMaxPacketPayload ? kPacketOverhead + plen : 0;
    }
    e.at = at;
    if (total > max_packet_) {
      e.status = Status::kLimitExceeded;
    } else if (total > left && !eof) {
      need_ = total;
      break;
    } else {
      e.status = parse_packet(p, left, &e.packet);
      if (e.status == Status::kOk) {
        e.kind = PacketEvent::kPacket;
        offset_ += used + e.packet.total_len;
        return e;
      }
    }
    e.kind = PacketEvent::kCorrupt;
    scanning_ = true;
    offset_ += used + 1;
    return e;
  }
  offset_ += used;
  e.kind = ended_ ? PacketEvent::kEnd : PacketEvent::kNeedMore;
  return e;
}

Status decode_stream(const uint8_t* data, size_t len, int lod, const StreamSink& sink, StreamSummary* summary) {
  StreamDecoder d(lod, sink);
  d.feed(data, len, true);
  if (summary) *summary = d.summary();
  return d.summary().sequences || d.summary().frames ? Status::kOk : Status::kNoSequenceHeader;
}

}  // namespace gv
