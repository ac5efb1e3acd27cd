// gv firmware: the decoder core's driver (see core_driver.hpp; register map and buffer formats
// in docs/registers.md).
#include "firmware/core_driver.hpp"

#include <string.h>

#include "model/affine.hpp"
#include "model/blend.hpp"
#include "model/entropy.hpp"
#include "model/idwt.hpp"

namespace gv::fw {

namespace {

constexpr uint32_t align8(size_t v) { return static_cast<uint32_t>((v + 7) & ~size_t{7}); }

// The shared-memory layout: what the core reads and writes, then the firmware's own scratch.
// The frame plan (one START a frame) holds every plane of a frame's work; the channel plan
// (OPS.ONE_CHAN, a frame channel by channel) one coefficient plane and one prediction plane:
//   frame plan:   5 frames (stores 0..2, the prediction, the second prediction), 3 coefficient
//                 planes, tables of every channel's rows
//   channel plan: 3 frames (stores 0..2) and one plane (the second prediction), 1 coefficient
//                 plane, tables of one channel's rows; the prediction is made in the
//                 reconstruction's own plane, which the last idwt pass then overwrites
struct Layout {
  uint32_t plane, cplane;
  uint32_t frames;      // the frames, then (channel plan) the second prediction's plane
  uint32_t coef;        // coefficient planes (full-resolution room for the entropy decoder)
  uint32_t weights;     // m^2 packed weight words
  uint32_t aff[2];      // affine coefficient tables
  uint32_t blend;       // blend coefficient table
  uint32_t list;        // stitch member list
  uint32_t ework;       // entropy decoder scratch
  uint32_t wfull;       // the model's weight table (start only)
  uint32_t wscratch;
  uint32_t plan[4];     // stitch plans at lod 0 and at lod (start only)
  size_t total;
};

// narrow: a 16-bit port's core, whose weight table is WEIGHT48 words in three planes.
Layout carve(const SequenceHeader& h, int lod, bool per_channel, bool narrow) {
  Layout l{};
  const int n = h.n, m = lod_size(n, lod);
  const size_t marea = static_cast<size_t>(m) * m, area = static_cast<size_t>(n) * n;
  const size_t patches = static_cast<size_t>(patch_count(h));
  const size_t ch = per_channel ? 1 : kChannels;  // channels a START does
  l.plane = align8(2 * marea);
  l.cplane = align8(4 * area);
  Carver c{nullptr, 8};
  auto take = [&](size_t bytes) { return static_cast<uint32_t>(c.offset(bytes)); };
  l.frames = take(per_channel ? size_t{3} * 3 * l.plane + l.plane : size_t{5} * 3 * l.plane);
  l.coef = take(ch * l.cplane);
  l.weights = take(narrow ? size_t{3} * l.plane : 8 * marea);
  l.aff[0] = take(8 * patches * kAffineCoefs / kChannels * ch);
  l.aff[1] = take(8 * patches * kAffineCoefs / kChannels * ch);
  l.blend = take(8 * patches * kBlendCoefs / kChannels * ch);
  l.list = take(4 * (stitch_plan_words(n) + 1));
  l.ework = take(entropy_workspace_bytes(n, h.levels));
  l.wfull = take(sizeof(WeightEntry) * weight_entries(n));
  l.wscratch = take(weights_scratch_bytes(n));
  for (uint32_t& p : l.plan) p = take(4 * stitch_plan_words(n));
  l.total = c.offset(0);  // the end, aligned
  return l;
}

inline void put64(uint8_t* p, int64_t v) { memcpy(p, &v, 8); }

}  // namespace

const char* core_error_text(uint32_t bit) {
  for (const ErrorBit& e : kErrorBits)
    if (e.mask == bit) return e.text;
  return "unknown error bit";
}

CoreMemory CoreDriver::memory_plan(const SequenceHeader& h, int lod, CorePlan plan, bool narrow) {
  const Layout l = carve(h, lod, plan == CorePlan::kChannel, narrow);
  return CoreMemory{l.coef - l.frames, l.weights - l.coef, l.aff[0] - l.weights, l.list - l.aff[0], l.ework - l.list, l.ework};
}

size_t CoreDriver::memory_bytes(const SequenceHeader& h, int lod) {
  const size_t a = carve(h, lod, false, false).total, b = carve(h, lod, true, false).total;
  return a > b ? a : b;
}

const Sample* CoreDriver::plane_ptr(uint32_t addr, int c) const {
  return reinterpret_cast<const Sample*>(bus_.mem + addr + static_cast<uint32_t>(c) * plane_);
}

Status CoreDriver::start(const SequenceHeader& h, int lod, const CoreBus& bus, CorePlan core_plan) {
  started_ = false;
  if (lod < 0 || lod > h.levels) return Status::kBadGrid;
  if (bus.read(bus.ctx, kId) != kCoreId) return Status::kHardwareFault;
  // What the core was built for (CAPS) bounds what it decodes: its largest grid, its patches per
  // table and its memory, which must hold every buffer the core reaches (those before ework).
  const uint32_t caps = bus.read(bus.ctx, kCaps);
  if (static_cast<uint32_t>(lod_size(h.n, lod)) > field::kCapsMaxGrid.get(caps) ||
      static_cast<uint32_t>(patch_count(h)) > (1u << field::kCapsPatchBits.get(caps)))
    return Status::kLimitExceeded;
  // A core with CAPS.CHAN_ONLY takes one channel a START.
  const bool chan_only = field::kCapsChanOnly.get(caps) != 0;
  if (chan_only && core_plan == CorePlan::kFrame) return Status::kLimitExceeded;
  const bool per_channel = core_plan == CorePlan::kChannel || chan_only;
  const bool narrow = field::kCapsBeat.get(caps) == 0;
  const Layout l = carve(h, lod, per_channel, narrow);
  if (bus.mem_len < l.total) return Status::kWorkspaceTooSmall;
  const uint32_t addr_bits = field::kCapsAddrBits.get(caps);
  if (addr_bits < 32 && l.ework > (uint64_t{1} << addr_bits)) return Status::kWorkspaceTooSmall;
  bus_ = bus;
  per_channel_ = per_channel;
  h_ = h;
  lod_ = lod;
  m_ = lod_size(h.n, lod);
  plane_ = l.plane;
  cplane_ = l.cplane;
  frames_ = l.frames;
  coef_ = l.coef;
  weights_ = l.weights;
  aff_[0] = l.aff[0];
  aff_[1] = l.aff[1];
  blend_ = l.blend;
  list_ = l.list;
  ework_ = bus.mem + l.ework;
  ework_len_ = entropy_workspace_bytes(h.n, h.levels);
  uint8_t* mem = bus.mem;
  auto words = [&](uint32_t at) { return reinterpret_cast<uint32_t*>(mem + at); };

  const StitchPlan plan0 = build_stitch_plan(h, 0, words(l.plan[0]), words(l.plan[1]));
  const StitchPlan plan = build_stitch_plan(h, lod, words(l.plan[2]), words(l.plan[3]));
  WeightEntry* w = reinterpret_cast<WeightEntry*>(mem + l.wfull);
  const Status st = derive_weights(h, plan0, w, mem + l.wscratch, weights_scratch_bytes(h.n));
  if (st != Status::kOk) return st;
  weights_lod(w, h.n, lod);

  // Weights: one WEIGHT word per sample (docs/registers.md), or on a 16-bit port one WEIGHT48
  // word in three planes; weight 0 is implied, 256 minus the others (§8.3: the four sum to 256).
  const size_t marea = static_cast<size_t>(m_) * m_;
  for (size_t i = 0; i < marea; ++i) {
    const WeightEntry* e = w + i * kWeightsPerSample;
    uint64_t v = 0;
    uint32_t sum = 0;
    static constexpr Field kPatch[2][4] = {
        {field::kWeightPatch0, field::kWeightPatch1, field::kWeightPatch2, field::kWeightPatch3},
        {field::kWeight48Patch0, field::kWeight48Patch1, field::kWeight48Patch2, field::kWeight48Patch3}};
    static constexpr Field kWeight[2][3] = {{field::kWeightW1, field::kWeightW2, field::kWeightW3},
                                            {field::kWeight48W1, field::kWeight48W2, field::kWeight48W3}};
    static_assert(sizeof kPatch[0] / sizeof kPatch[0][0] == kWeightsPerSample);
    const int f = narrow ? 1 : 0;
    for (int k = 0; k < kWeightsPerSample; ++k) {
      if (e[k].patch > kPatch[f][k].max() || (k > 0 && e[k].weight > kWeight[f][k - 1].max()))
        return Status::kBadWeightTable;
      v |= kPatch[f][k].put(e[k].patch);
      sum += e[k].weight;
      if (k > 0) v |= kWeight[f][k - 1].put(e[k].weight);
    }
    if (sum != kWeightOne) return Status::kBadWeightTable;
    if (narrow) {
      for (uint32_t k = 0; k < 3; ++k) {
        uint8_t* p = mem + weights_ + k * plane_ + 2 * i;
        p[0] = static_cast<uint8_t>(v >> (16 * k));
        p[1] = static_cast<uint8_t>(v >> (16 * k + 8));
      }
    } else {
      put64(mem + weights_ + 8 * i, static_cast<int64_t>(v));
    }
  }

  // Stitch member list: a MEMBER entry per member, the sample index; the last member of a group
  // carries LAST and the group's SIZE.
  uint32_t* list = words(list_);
  uint32_t count = 0;
  for (uint32_t g = 0; g < plan.groups; ++g) {
    const uint32_t b = plan.start[g], e = plan.start[g + 1];
    for (uint32_t k = b; k < e; ++k) {
      uint64_t entry = field::kMemberIndex.put(plan.member[k]);
      if (k + 1 == e) entry |= field::kMemberLast.put(1) | field::kMemberSize.put(e - b);
      list[count++] = static_cast<uint32_t>(entry);
    }
  }
  list[count] = 0;  // the odd half of the last word
  list_count_ = count;
  send(weights_, l.aff[0] - l.weights);  // the weights and (below) the list, once a sequence
  send(list_, 4 * (count + 1));
  reset_references();
  started_ = true;
  return Status::kOk;
}

void CoreDriver::send(uint32_t at, size_t len) {
  if (bus_.put && len) bus_.put(bus_.ctx, at, len);
}

// A plane of the frame into the firmware's copy (a reference's samples give the next frames'
// affine centres), in channel order.
void CoreDriver::fetch(uint32_t at) {
  if (bus_.get) bus_.get(bus_.ctx, at, 2 * static_cast<size_t>(m_) * static_cast<size_t>(m_));
}

void CoreDriver::write_affine_table(uint32_t at, const AffineParams& ap, int chan) {
  uint8_t* p = bus_.mem + at;
  for (int q = 0; q < ap.count; ++q)
    for (int c = 0; c < kChannels; ++c) {
      if (chan >= 0 && c != chan) continue;
      const int32_t* a = ap.coefs + q * kAffineCoefs + 4 * c;
      for (int j = 0; j < 3; ++j, p += 8) put64(p, a[j]);
      put64(p, affine_bias(ap, q, c));
      p += 8;
    }
  send(at, static_cast<size_t>(p - (bus_.mem + at)));
}

void CoreDriver::write_blend_table(const BlendParams& bp, int chan) {
  uint8_t* p = bus_.mem + blend_;
  // Per patch and channel alpha, beta and the folded constant (gv::blend_bias), as for affine.
  for (int i = 0; i < bp.count * kBlendCoefs; ++i) {
    const int c = (i % kBlendCoefs) / 3;
    if (chan >= 0 && c != chan) continue;
    put64(p, i % 3 == 2 ? blend_bias(bp, i / kBlendCoefs, c) : int64_t{bp.coefs[i]});
    p += 8;
  }
  send(blend_, static_cast<size_t>(p - (bus_.mem + blend_)));
}

uint32_t CoreDriver::ops_for(int chan, bool pred_only) const {
  uint64_t ops = ops_;
  if (chan >= 0) ops |= field::kOpsOneChan.put(1) | field::kOpsChan.put(static_cast<uint32_t>(chan));
  if (pred_only) ops = (ops & ~field::kOpsReconPred.put(1)) | field::kOpsPredOnly.put(1);
  return static_cast<uint32_t>(ops);
}

void CoreDriver::go(uint32_t ops) {
  bus_.write(bus_.ctx, kOps, ops);
  bus_.write(bus_.ctx, kCtrl, 1);
}

Status CoreDriver::finish() {
  const bool finished = bus_.wait(bus_.ctx);
  const uint32_t status = bus_.read(bus_.ctx, kStatus);
  error_ = bus_.read(bus_.ctx, kError);
  if (!finished || field::kStatusBusy.get(status) || field::kStatusError.get(status)) return Status::kHardwareFault;
  cycles_.total += bus_.read(bus_.ctx, kCycles);
  cycles_.prediction += bus_.read(bus_.ctx, kCycPred);
  cycles_.idwt += bus_.read(bus_.ctx, kCycIdwt);
  cycles_.stitch += bus_.read(bus_.ctx, kCycStitch);
  return Status::kOk;
}

Status CoreDriver::decode_frame(const uint8_t* payload, size_t len, DecodedFrame* out) {
  if (!started_) return Status::kNoSequenceHeader;
  FrameHeader fh;
  Status st = parse_frame_header(payload, len, &fh);
  if (st != Status::kOk) return st;
  const int nrefs = fh.type == FrameType::kB ? 2 : (fh.type == FrameType::kP ? 1 : 0);
  int ref[2] = {-1, -1};
  for (int r = 0; r < nrefs; ++r) {
    ref[r] = refs_.find(fh.ref[r]);
    if (ref[r] < 0) return Status::kBadReference;
  }
  st = parse_side(h_, fh, affine_[0], affine_[1], blendc_);
  if (st != Status::kOk) return st;
  cycles_ = CoreCycles{};

  // Entropy decoding of channel c into coefficient plane `at`, at the level of detail.
  auto entropy = [&](int c, uint32_t at) {
    Coef* coef = reinterpret_cast<Coef*>(bus_.mem + at);
    const ChannelParams cp{h_.n, h_.levels, h_.bit_depth, h_.shifts, fh.top_plane[c]};
    const Status s = decode_channel(fh.payload[c], fh.payload_len[c], cp, coef, ework_, ework_len_, &out->stats[c]);
    if (s == Status::kOk) {
      lod_select(coef, h_.n, lod_);
      send(at, 4 * static_cast<size_t>(m_) * static_cast<size_t>(m_));  // the m x m plane the core reads
    }
    return s;
  };
  if (!per_channel_)
    for (int c = 0; c < kChannels; ++c) {
      st = entropy(c, coef_ + static_cast<uint32_t>(c) * cplane_);
      if (st != Status::kOk) return st;
    }

  // Buffers: the reconstruction goes to the store that is not a reference (§13). The frame plan
  // predicts into frames 3 and 4; the channel plan into the reconstruction's plane and, for a
  // second affine source, the plane after the three stores.
  const int dst = refs_.free_store();
  const uint32_t rec = frame_addr(dst);
  const uint32_t pred = per_channel_ ? rec : frame_addr(3), p1 = per_channel_ ? frame_addr(3) : frame_addr(4);
  uint64_t ops = 0, counts = 0;
  bool aff[2] = {false, false};
  AffineParams ap[2] = {};
  for (int r = 0; r < nrefs; ++r) {
    if (fh.tmode[r] == TransformMode::kIdentity) continue;
    aff[r] = true;
    const int count = transform_count(h_, fh.tmode[r]);
    const uint32_t ref_addr = frame_addr(ref[r]);
    const Sample* planes[kChannels] = {plane_ptr(ref_addr, 0), plane_ptr(ref_addr, 1), plane_ptr(ref_addr, 2)};
    affine_centers(planes, h_.n, lod_, h_.patch_grid, count, centers_[r]);
    ap[r] = AffineParams{affine_[r], centers_[r], count, fh.affine_frac, fh.translation_frac};
    ops |= r == 0 ? field::kOpsAff0.put(1) | field::kOpsAff0Local.put(count > 1)
                  : field::kOpsAff1.put(1) | field::kOpsAff1Local.put(count > 1);
    counts |= (r == 0 ? field::kCountsAff0 : field::kCountsAff1).put(static_cast<uint32_t>(count));
  }
  const BlendParams bp{blendc_, nrefs == 2 ? blend_count(h_, fh.bmode) : 0, fh.blend_frac, fh.gamma_frac};
  if (nrefs == 2) {
    ops |= field::kOpsBlend.put(1) | field::kOpsBlendLocal.put(bp.count > 1);
    bus_.write(bus_.ctx, kBcount, static_cast<uint32_t>(field::kBcountCount.put(static_cast<uint32_t>(bp.count))));
  }
  if (nrefs > 0) ops |= field::kOpsReconPred.put(1);
  ops_ = ops;

  const uint32_t levels = static_cast<uint32_t>(h_.levels - lod_);
  bus_.write(bus_.ctx, kGrid,
             static_cast<uint32_t>(field::kGridM.put(static_cast<uint32_t>(m_)) | field::kGridLevels.put(levels) |
                                   field::kGridFilter.put(static_cast<uint32_t>(h_.filter)) |
                                   field::kGridBitDepth.put(static_cast<uint32_t>(h_.bit_depth))));
  bus_.write(bus_.ctx, kFrac,
             static_cast<uint32_t>(field::kFracAffine.put(static_cast<uint32_t>(fh.affine_frac)) |
                                   field::kFracBlend.put(static_cast<uint32_t>(fh.blend_frac))));
  bus_.write(bus_.ctx, kCounts, static_cast<uint32_t>(counts));
  bus_.write(bus_.ctx, kPlane, plane_);
  bus_.write(bus_.ctx, kCplane, cplane_);
  bus_.write(bus_.ctx, kWeights, weights_);
  bus_.write(bus_.ctx, kStitchList, list_);
  bus_.write(bus_.ctx, kStitchCount, list_count_);
  for (int r = 0; r < 2; ++r)
    if (aff[r]) bus_.write(bus_.ctx, r == 0 ? kAff0Tab : kAff1Tab, aff_[r]);
  if (nrefs == 2) bus_.write(bus_.ctx, kBlendTab, blend_);

  // The buffers of channel `chan` (-1: all three, each register naming a frame).
  const uint32_t at = per_channel_ ? plane_ : 0;
  auto buffers = [&](int chan) {
    const uint32_t k = chan < 0 ? 0 : static_cast<uint32_t>(chan) * at;
    uint32_t src[2] = {0, 0};
    for (int r = 0; r < nrefs; ++r) {
      src[r] = frame_addr(ref[r]) + k;
      if (!aff[r]) continue;
      bus_.write(bus_.ctx, r == 0 ? kAff0Src : kAff1Src, frame_addr(ref[r]));
      bus_.write(bus_.ctx, r == 0 ? kAff0Dst : kAff1Dst, r == 0 ? pred + k : p1);
      src[r] = r == 0 ? pred + k : p1;
    }
    uint32_t from = src[0];
    if (nrefs == 2) {
      bus_.write(bus_.ctx, kBlendSrc0, src[0]);
      bus_.write(bus_.ctx, kBlendSrc1, src[1]);
      bus_.write(bus_.ctx, kBlendDst, pred + k);
      from = pred + k;
    }
    bus_.write(bus_.ctx, kPred, from);
    bus_.write(bus_.ctx, kRec, rec + k);
    bus_.write(bus_.ctx, kCoef, coef_);
    return from;
  };

  if (!per_channel_) {
    for (int r = 0; r < 2; ++r)
      if (aff[r]) write_affine_table(aff_[r], ap[r], -1);
    if (nrefs == 2) write_blend_table(bp, -1);
    buffers(-1);
    go(ops_for(-1, false));
    st = finish();
    for (uint32_t c = 0; c < kChannels && st == Status::kOk; ++c) fetch(rec + c * plane_);
  } else {
    // Channel by channel: its prediction (a PRED_ONLY START) while its coefficients are decoded
    // into the one plane (and, over a link, sent, and the channel before fetched: the core
    // touches neither), then its reconstruction and stitch while the next channel's tables are
    // written (a reconstruction reads no table).
    const bool predict = aff[0] || aff[1] || nrefs == 2;
    auto tables = [&](int c) {
      for (int r = 0; r < 2; ++r)
        if (aff[r]) write_affine_table(aff_[r], ap[r], c);
      if (nrefs == 2) write_blend_table(bp, c);
    };
    tables(0);
    for (int c = 0; c < kChannels && st == Status::kOk; ++c) {
      buffers(c);
      if (predict) go(ops_for(c, true));
      const Status es = entropy(c, coef_);
      if (c > 0) fetch(rec + static_cast<uint32_t>(c - 1) * plane_);
      if (predict) st = finish();
      if (st != Status::kOk) return st;
      if (es != Status::kOk) return es;
      // The reconstruction alone: no prediction pass, PRED the prediction the START before made.
      uint64_t rops = ops_for(c, false);
      rops &= ~(field::kOpsAff0.put(1) | field::kOpsAff1.put(1) | field::kOpsBlend.put(1));
      go(static_cast<uint32_t>(rops));
      if (c + 1 < kChannels) tables(c + 1);
      st = finish();
    }
    if (st == Status::kOk) fetch(rec + 2 * plane_);
  }
  if (st != Status::kOk) return st;

  if (fh.type != FrameType::kB) refs_.push(dst, fh.display);
  out->display = fh.display;
  out->type = fh.type;
  out->n = m_;
  for (int c = 0; c < kChannels; ++c) out->plane[c] = plane_ptr(rec, c);
  return Status::kOk;
}

}  // namespace gv::fw
