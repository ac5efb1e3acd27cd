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
struct Layout {
  uint32_t plane, cplane;
  uint32_t frames;      // 5 frames x 3 planes: stores 0..2, the prediction, the second prediction
  uint32_t coef;        // 3 coefficient planes (full-resolution room for the entropy decoder)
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

Layout carve(const SequenceHeader& h, int lod) {
  Layout l{};
  const int n = h.n, m = lod_size(n, lod);
  const size_t marea = static_cast<size_t>(m) * m, area = static_cast<size_t>(n) * n;
  const size_t patches = static_cast<size_t>(patch_count(h));
  l.plane = align8(2 * marea);
  l.cplane = align8(4 * area);
  Carver c{nullptr, 8};
  auto take = [&](size_t bytes) { return static_cast<uint32_t>(c.offset(bytes)); };
  l.frames = take(size_t{5} * 3 * l.plane);
  l.coef = take(size_t{3} * l.cplane);
  l.weights = take(8 * marea);
  l.aff[0] = take(8 * patches * kAffineCoefs);
  l.aff[1] = take(8 * patches * kAffineCoefs);
  l.blend = take(8 * patches * kBlendCoefs);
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

size_t CoreDriver::memory_bytes(const SequenceHeader& h, int lod) { return carve(h, lod).total; }

const Sample* CoreDriver::plane_ptr(uint32_t addr, int c) const {
  return reinterpret_cast<const Sample*>(bus_.mem + addr + static_cast<uint32_t>(c) * plane_);
}

Status CoreDriver::start(const SequenceHeader& h, int lod, const CoreBus& bus) {
  started_ = false;
  if (lod < 0 || lod > h.levels) return Status::kBadGrid;
  if (bus.read(bus.ctx, kId) != kCoreId) return Status::kHardwareFault;
  // What the core was built for (CAPS) bounds what it decodes: its largest grid, its patches per
  // table and its memory, which must hold every buffer the core reaches (those before ework).
  const uint32_t caps = bus.read(bus.ctx, kCaps);
  if (static_cast<uint32_t>(lod_size(h.n, lod)) > field::kCapsMaxGrid.get(caps) ||
      static_cast<uint32_t>(patch_count(h)) > (1u << field::kCapsPatchBits.get(caps)))
    return Status::kLimitExceeded;
  const Layout l = carve(h, lod);
  if (bus.mem_len < l.total) return Status::kWorkspaceTooSmall;
  const uint32_t addr_bits = field::kCapsAddrBits.get(caps);
  if (addr_bits < 32 && l.ework > (uint64_t{1} << addr_bits)) return Status::kWorkspaceTooSmall;
  bus_ = bus;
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

  // Weights: one WEIGHT word per sample (docs/registers.md); weight 0 is implied, 256 minus the
  // others (§8.3: the four sum to 256).
  const size_t marea = static_cast<size_t>(m_) * m_;
  for (size_t i = 0; i < marea; ++i) {
    const WeightEntry* e = w + i * kWeightsPerSample;
    uint64_t v = 0;
    uint32_t sum = 0;
    static constexpr Field kPatch[] = {field::kWeightPatch0, field::kWeightPatch1, field::kWeightPatch2,
                                       field::kWeightPatch3};
    static constexpr Field kWeight[] = {field::kWeightW1, field::kWeightW2, field::kWeightW3};
    static_assert(sizeof kPatch / sizeof kPatch[0] == kWeightsPerSample);
    for (int k = 0; k < kWeightsPerSample; ++k) {
      if (e[k].patch > kPatch[k].max() || (k > 0 && e[k].weight > kWeight[k - 1].max())) return Status::kBadWeightTable;
      v |= kPatch[k].put(e[k].patch);
      sum += e[k].weight;
      if (k > 0) v |= kWeight[k - 1].put(e[k].weight);
    }
    if (sum != kWeightOne) return Status::kBadWeightTable;
    put64(mem + weights_ + 8 * i, static_cast<int64_t>(v));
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
  reset_references();
  started_ = true;
  return Status::kOk;
}

void CoreDriver::write_affine_table(uint32_t at, const AffineParams& ap) {
  uint8_t* p = bus_.mem + at;
  for (int q = 0; q < ap.count; ++q)
    for (int c = 0; c < kChannels; ++c) {
      const int32_t* a = ap.coefs + q * kAffineCoefs + 4 * c;
      for (int j = 0; j < 3; ++j, p += 8) put64(p, a[j]);
      put64(p, affine_bias(ap, q, c));
      p += 8;
    }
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

  // Entropy decoding into the coefficient planes, at the level of detail.
  for (int c = 0; c < kChannels; ++c) {
    Coef* coef = reinterpret_cast<Coef*>(bus_.mem + coef_ + static_cast<uint32_t>(c) * cplane_);
    const ChannelParams cp{h_.n, h_.levels, h_.bit_depth, h_.shifts, fh.top_plane[c]};
    st = decode_channel(fh.payload[c], fh.payload_len[c], cp, coef, ework_, ework_len_, &out->stats[c]);
    if (st != Status::kOk) return st;
    lod_select(coef, h_.n, lod_);
  }

  // Buffers: the reconstruction goes to the store that is not a reference (§13).
  const int dst = refs_.free_store();
  const uint32_t pred = frame_addr(3), p1 = frame_addr(4);
  uint64_t ops = 0, counts = 0;
  uint32_t src[2] = {0, 0};
  for (int r = 0; r < nrefs; ++r) {
    const uint32_t ref_addr = frame_addr(ref[r]);
    src[r] = ref_addr;
    if (fh.tmode[r] == TransformMode::kIdentity) continue;
    const int count = transform_count(h_, fh.tmode[r]);
    const Sample* planes[kChannels] = {plane_ptr(ref_addr, 0), plane_ptr(ref_addr, 1), plane_ptr(ref_addr, 2)};
    affine_centers(planes, h_.n, lod_, h_.patch_grid, count, centers_[r]);
    const AffineParams ap{affine_[r], centers_[r], count, fh.affine_frac, fh.translation_frac};
    write_affine_table(aff_[r], ap);
    ops |= r == 0 ? field::kOpsAff0.put(1) | field::kOpsAff0Local.put(count > 1)
                  : field::kOpsAff1.put(1) | field::kOpsAff1Local.put(count > 1);
    counts |= (r == 0 ? field::kCountsAff0 : field::kCountsAff1).put(static_cast<uint32_t>(count));
    bus_.write(bus_.ctx, r == 0 ? kAff0Src : kAff1Src, ref_addr);
    bus_.write(bus_.ctx, r == 0 ? kAff0Dst : kAff1Dst, r == 0 ? pred : p1);
    bus_.write(bus_.ctx, r == 0 ? kAff0Tab : kAff1Tab, aff_[r]);
    src[r] = r == 0 ? pred : p1;
  }
  uint32_t recon_from = src[0];
  if (nrefs == 2) {
    const int count = blend_count(h_, fh.bmode);
    uint8_t* p = bus_.mem + blend_;
    // Per patch and channel alpha, beta and the folded constant (gv::blend_bias), as for affine.
    const BlendParams bp{blendc_, count, fh.blend_frac, fh.gamma_frac};
    for (int i = 0; i < count * kBlendCoefs; ++i, p += 8)
      put64(p, i % 3 == 2 ? blend_bias(bp, i / kBlendCoefs, (i % kBlendCoefs) / 3) : int64_t{blendc_[i]});
    ops |= field::kOpsBlend.put(1) | field::kOpsBlendLocal.put(count > 1);
    bus_.write(bus_.ctx, kBcount, static_cast<uint32_t>(field::kBcountCount.put(static_cast<uint32_t>(count))));
    bus_.write(bus_.ctx, kBlendSrc0, src[0]);
    bus_.write(bus_.ctx, kBlendSrc1, src[1]);
    bus_.write(bus_.ctx, kBlendDst, pred);
    bus_.write(bus_.ctx, kBlendTab, blend_);
    recon_from = pred;
  }
  if (nrefs > 0) ops |= field::kOpsReconPred.put(1);
  pred_from_ = recon_from;

  const uint32_t levels = static_cast<uint32_t>(h_.levels - lod_);
  bus_.write(bus_.ctx, kGrid,
             static_cast<uint32_t>(field::kGridM.put(static_cast<uint32_t>(m_)) | field::kGridLevels.put(levels) |
                                   field::kGridFilter.put(static_cast<uint32_t>(h_.filter)) |
                                   field::kGridBitDepth.put(static_cast<uint32_t>(h_.bit_depth))));
  bus_.write(bus_.ctx, kOps, static_cast<uint32_t>(ops));
  bus_.write(bus_.ctx, kFrac,
             static_cast<uint32_t>(field::kFracAffine.put(static_cast<uint32_t>(fh.affine_frac)) |
                                   field::kFracBlend.put(static_cast<uint32_t>(fh.blend_frac))));
  bus_.write(bus_.ctx, kCounts, static_cast<uint32_t>(counts));
  bus_.write(bus_.ctx, kPlane, plane_);
  bus_.write(bus_.ctx, kCplane, cplane_);
  bus_.write(bus_.ctx, kWeights, weights_);
  bus_.write(bus_.ctx, kCoef, coef_);
  bus_.write(bus_.ctx, kPred, recon_from);
  bus_.write(bus_.ctx, kRec, frame_addr(dst));
  bus_.write(bus_.ctx, kStitchList, list_);
  bus_.write(bus_.ctx, kStitchCount, list_count_);
  bus_.write(bus_.ctx, kCtrl, 1);
  const bool finished = bus_.wait(bus_.ctx);
  const uint32_t status = bus_.read(bus_.ctx, kStatus);
  error_ = bus_.read(bus_.ctx, kError);
  if (!finished || field::kStatusBusy.get(status) || field::kStatusError.get(status)) return Status::kHardwareFault;
  cycles_ = CoreCycles{bus_.read(bus_.ctx, kCycles), bus_.read(bus_.ctx, kCycPred), bus_.read(bus_.ctx, kCycIdwt),
                       bus_.read(bus_.ctx, kCycStitch)};

  if (fh.type != FrameType::kB) refs_.push(dst, fh.display);
  out->display = fh.display;
  out->type = fh.type;
  out->n = m_;
  for (int c = 0; c < kChannels; ++c) out->plane[c] = plane_ptr(frame_addr(dst), c);
  return Status::kOk;
}

}  // namespace gv::fw
