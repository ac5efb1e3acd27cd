// The decoder core's register contract in software (soft_core.hpp).
#include "firmware/soft_core.hpp"

#include <string.h>

#include "model/idwt.hpp"
#include "model/stitch.hpp"

namespace gv::fw {

namespace {

constexpr uint32_t kPatchBits = kPatchBitsDefault;  // up to 2^8 patches per table (CAPS.PATCH_BITS)
constexpr size_t kChunk = 64;                       // samples per call into affine_rows / blend_rows

int64_t word64(const uint8_t* p) {
  uint64_t v = 0;
  for (int b = 7; b >= 0; --b) v = (v << 8) | p[b];
  return static_cast<int64_t>(v);
}

bool is_cfg(uint32_t reg) { return reg >= kGrid && reg <= kStitchCount && reg % 4 == 0; }

}  // namespace

CoreBus SoftCore::bus() {
  CoreBus b;
  b.ctx = this;
  b.write = [](void* c, uint32_t reg, uint32_t v) { static_cast<SoftCore*>(c)->write(reg, v); };
  b.read = [](void* c, uint32_t reg) { return static_cast<const SoftCore*>(c)->read(reg); };
  b.wait = [](void*) { return true; };  // a START returns with the frame done
  b.mem = mem_;
  b.mem_len = mem_len_;
  return b;
}

void SoftCore::write(uint32_t reg, uint32_t value) {
  if (is_cfg(reg)) {
    reg_[reg / 4] = value;
  } else if (reg == kCtrl && field::kCtrlStart.get(value)) {
    done_ = false;
    error_ = check();
    est_ = CoreEstimate{};
    if (error_ == 0) {
      work_ = core_work(reg_, mem_, mem_len_, read(kCaps));  // before the frame: its tables and list as START finds them
      if (costs_) est_ = core_estimate(work_, *costs_);
      error_ = run();
    }
    done_ = true;
  }
}

uint32_t SoftCore::read(uint32_t reg) const {
  if (is_cfg(reg)) return reg_[reg / 4];
  switch (reg) {
    case kStatus:
      return static_cast<uint32_t>(field::kStatusDone.put(done_) | field::kStatusError.put(error_ != 0));
    case kError: return error_;
    case kId: return kCoreId;
    case kCaps: {
      // The largest grid the idwt scratch holds, at most the default configuration's.
      uint32_t g = 1;
      while (g < kMaxGrid && static_cast<uint64_t>(g + 1) * (g + 1) <= tmp_len_) ++g;
      // Its buffers are those of the fast core's 64-bit port (WEIGHT words: CAPS.BEAT 2).
      return static_cast<uint32_t>(field::kCapsAddrBits.put(32) | field::kCapsPatchBits.put(kPatchBits) |
                                   field::kCapsCfgReadable.put(1) | field::kCapsBeat.put(2) | field::kCapsMaxGrid.put(g));
    }
    case kCycles: return static_cast<uint32_t>(est_.total);  // the timed model's, not a clock's
    case kCycPred: return static_cast<uint32_t>(est_.pred);
    case kCycIdwt: return static_cast<uint32_t>(est_.idwt);
    case kCycStitch: return static_cast<uint32_t>(est_.stitch);
    default: return 0;  // CTRL, beyond the map
  }
}

// The ERROR rules of docs/registers.md, as rtl/gv_core_regs.sv applies them at START, with RANGE
// for a buffer that does not lie inside the shared memory.
uint32_t SoftCore::check() const {
  const uint32_t grid = cfg(kGrid), ops = cfg(kOps), frac = cfg(kFrac), counts = cfg(kCounts);
  const uint32_t m = static_cast<uint32_t>(field::kGridM.get(grid));
  const uint32_t levels = static_cast<uint32_t>(field::kGridLevels.get(grid));
  const uint32_t bd = static_cast<uint32_t>(field::kGridBitDepth.get(grid));
  const bool aff0 = field::kOpsAff0.get(ops), aff1 = field::kOpsAff1.get(ops), bl = field::kOpsBlend.get(ops);
  const uint32_t fa = static_cast<uint32_t>(field::kFracAffine.get(frac));
  const uint32_t fb = static_cast<uint32_t>(field::kFracBlend.get(frac));
  const uint32_t c0 = static_cast<uint32_t>(field::kCountsAff0.get(counts));
  const uint32_t c1 = static_cast<uint32_t>(field::kCountsAff1.get(counts));
  const uint32_t cb = static_cast<uint32_t>(field::kBcountCount.get(cfg(kBcount)));
  const uint32_t max_grid = static_cast<uint32_t>(field::kCapsMaxGrid.get(read(kCaps)));
  const uint64_t area = static_cast<uint64_t>(m) * m;
  uint32_t e = 0;
  if (m < 2 || m > max_grid || (grid & 0xE000u) != 0 || levels > kMaxLevels ||
      (levels != 0 && (((m - 1) & ((1u << levels) - 1)) != 0 || ((m - 1) >> levels) == 0)))
    e |= kErrGrid;
  const bool one = field::kOpsOneChan.get(ops);
  if (field::kGridFilter.get(grid) == 3 || bd < 8 || bd > 16 || (one && field::kOpsChan.get(ops) == 3) ||
      (field::kOpsPredOnly.get(ops) && !aff0 && !aff1 && !bl))
    e |= kErrFormat;
  if (((aff0 || aff1) && (fa < 8 || fa > 24)) || (bl && (fb < 6 || fb > 16))) e |= kErrFrac;
  const uint32_t max_count = 1u << kPatchBits;
  if ((aff0 && (c0 == 0 || c0 > max_count)) || (aff1 && (c1 == 0 || c1 > max_count)) ||
      (bl && (cb == 0 || cb > max_count)) || cfg(kStitchCount) >= (1u << kStitchCountBits) ||
      cfg(kStitchCount) > area)
    e |= kErrCount;
  uint32_t addr_or = 0;
  for (uint32_t r = kPlane; r <= kStitchList; r += 4) addr_or |= cfg(r);
  if (addr_or & 7u) e |= kErrAlign;
  if (cfg(kPlane) < area * 2 || cfg(kCplane) < area * 4) e |= kErrStride;
  if (e != 0) return e;  // the extents below assume a valid grid and strides
  // Every buffer the frame uses lies inside the memory. With ONE_CHAN what it writes or blends is
  // one plane, and a table one channel's rows.
  const uint64_t frame = 2ull * cfg(kPlane) + area * 2;
  const uint64_t out = one ? area * 2 : frame, coefs = one ? area * 4 : 2ull * cfg(kCplane) + area * 4;
  const uint64_t per = one ? 3 : 1;
  const bool local = (aff0 && field::kOpsAff0Local.get(ops)) || (aff1 && field::kOpsAff1Local.get(ops)) ||
                     (bl && field::kOpsBlendLocal.get(ops));
  const bool recon = !field::kOpsPredOnly.get(ops);
  bool ok = (!recon || (extent(cfg(kCoef), coefs) && extent(cfg(kRec), out) &&
                        (!field::kOpsReconPred.get(ops) || extent(cfg(kPred), out)) &&
                        extent(cfg(kStitchList), (cfg(kStitchCount) + 1) / 2 * 8ull))) &&
            (!local || extent(cfg(kWeights), area * 8));
  if (aff0)
    ok = ok && extent(cfg(kAff0Src), frame) && extent(cfg(kAff0Dst), out) &&
         extent(cfg(kAff0Tab), 8ull * kAffineWordsPerPatch / per * c0);
  if (aff1)
    ok = ok && extent(cfg(kAff1Src), frame) && extent(cfg(kAff1Dst), out) &&
         extent(cfg(kAff1Tab), 8ull * kAffineWordsPerPatch / per * c1);
  if (bl)
    ok = ok && extent(cfg(kBlendSrc0), out) && extent(cfg(kBlendSrc1), out) && extent(cfg(kBlendDst), out) &&
         extent(cfg(kBlendTab), 8ull * kBlendWordsPerPatch / per * cb);
  return ok ? 0 : kErrRange;
}

// WEIGHT words [first, first + n) into the model's entries. Entry 0's weight is 256 minus the
// others, to the field's 9 bits as the core computes it.
void SoftCore::unpack_weights(uint32_t at, size_t first, size_t n, uint32_t count, WeightEntry* out, bool* bad) const {
  for (size_t i = 0; i < n; ++i) {
    const uint64_t w = static_cast<uint64_t>(word64(mem_ + at + 8 * (first + i)));
    const uint32_t w1 = static_cast<uint32_t>(field::kWeightW1.get(w)), w2 = static_cast<uint32_t>(field::kWeightW2.get(w)),
                   w3 = static_cast<uint32_t>(field::kWeightW3.get(w));
    const uint32_t patch[4] = {static_cast<uint32_t>(field::kWeightPatch0.get(w)), static_cast<uint32_t>(field::kWeightPatch1.get(w)),
                               static_cast<uint32_t>(field::kWeightPatch2.get(w)), static_cast<uint32_t>(field::kWeightPatch3.get(w))};
    const uint32_t weight[4] = {(256u - w1 - w2 - w3) & 0x1FFu, w1, w2, w3};
    for (int k = 0; k < kWeightsPerSample; ++k) {
      if (patch[k] >= count) *bad = true;
      out[i * kWeightsPerSample + k] = WeightEntry{static_cast<uint16_t>(weight[k]), static_cast<uint8_t>(patch[k]), 0};
    }
  }
}

// A sample-major pass over `area` samples in chunks: run(first, n, weights) with the chunk's
// weight entries unpacked (local) or nullptr (global). COUNT if a weight names a patch beyond
// the table's `count`.
template <class Run>
uint32_t SoftCore::chunks(size_t area, bool local, uint32_t count, Run run) const {
  bool bad = false;
  WeightEntry w[kChunk * kWeightsPerSample];
  for (size_t i = 0; i < area; i += kChunk) {
    const size_t n = area - i < kChunk ? area - i : kChunk;
    if (local) unpack_weights(cfg(kWeights), i, n, count, w, &bad);
    if (bad) return kErrCount;
    run(i, n, local ? w : nullptr);
  }
  return 0;
}

uint32_t SoftCore::map_affine(int r) {
  const uint32_t ops = cfg(kOps);
  const bool local = r == 0 ? field::kOpsAff0Local.get(ops) : field::kOpsAff1Local.get(ops);
  const uint32_t count = static_cast<uint32_t>(
      r == 0 ? field::kCountsAff0.get(cfg(kCounts)) : field::kCountsAff1.get(cfg(kCounts)));
  const uint8_t* tab = mem_ + cfg(r == 0 ? kAff0Tab : kAff1Tab);
  const int one = chan();  // -1: all three channels
  for (uint32_t p = 0; p < count; ++p)
    for (int c = 0; c < kChannels; ++c) {
      if (one >= 0 && c != one) continue;  // its rows are not in the table; its outputs are dropped
      const uint8_t* w = tab + 8 * (one >= 0 ? p * kAffineWordsPerPatch / 3 : p * kAffineWordsPerPatch + 4 * static_cast<uint32_t>(c));
      rows_[p * kChannels + c] = AffineRow{word64(w), word64(w + 8), word64(w + 16), word64(w + 24)};
    }
  const uint32_t m = static_cast<uint32_t>(field::kGridM.get(cfg(kGrid)));
  const int bd = static_cast<int>(field::kGridBitDepth.get(cfg(kGrid)));
  const int fa = static_cast<int>(field::kFracAffine.get(cfg(kFrac)));
  const uint32_t src = cfg(r == 0 ? kAff0Src : kAff1Src), dst = cfg(r == 0 ? kAff0Dst : kAff1Dst);
  Sample drop[kChunk];
  return chunks(static_cast<size_t>(m) * m, local, count, [&](size_t i, size_t n, const WeightEntry* w) {
    const Sample* in[kChannels] = {plane(src, 0) + i, plane(src, 1) + i, plane(src, 2) + i};
    Sample* out[kChannels];
    for (int c = 0; c < kChannels; ++c) out[c] = one < 0 ? plane(dst, c) + i : (c == one ? plane(dst, 0) + i : drop);
    affine_rows(in, out, n, bd, fa, rows_, w);
  });
}

uint32_t SoftCore::map_blend() {
  const uint32_t count = static_cast<uint32_t>(field::kBcountCount.get(cfg(kBcount)));
  const bool local = field::kOpsBlendLocal.get(cfg(kOps));
  const uint8_t* tab = mem_ + cfg(kBlendTab);
  const int one = chan();
  for (uint32_t p = 0; p < count; ++p)
    for (int c = 0; c < kChannels; ++c) {
      if (one >= 0 && c != one) continue;
      const uint8_t* w = tab + 8 * (one >= 0 ? p * kBlendWordsPerPatch / 3 : p * kBlendWordsPerPatch + 3 * static_cast<uint32_t>(c));
      blend_rows_[p * kChannels + c] = BlendRow{word64(w), word64(w + 8), word64(w + 16)};
    }
  const uint32_t m = static_cast<uint32_t>(field::kGridM.get(cfg(kGrid)));
  const int fb = static_cast<int>(field::kFracBlend.get(cfg(kFrac)));
  const int bd = static_cast<int>(field::kGridBitDepth.get(cfg(kGrid)));
  const uint32_t s0 = cfg(kBlendSrc0), s1 = cfg(kBlendSrc1), dst = cfg(kBlendDst);
  Sample drop[kChunk];
  return chunks(static_cast<size_t>(m) * m, local, count, [&](size_t i, size_t n, const WeightEntry* w) {
    // ONE_CHAN: the sources and the output are the channel's planes; the others blend it again, dropped.
    const int k[kChannels] = {0, one < 0 ? 1 : 0, one < 0 ? 2 : 0};
    const Sample* p0[kChannels] = {plane(s0, k[0]) + i, plane(s0, k[1]) + i, plane(s0, k[2]) + i};
    const Sample* p1[kChannels] = {plane(s1, k[0]) + i, plane(s1, k[1]) + i, plane(s1, k[2]) + i};
    Sample* out[kChannels];
    for (int c = 0; c < kChannels; ++c) out[c] = one < 0 ? plane(dst, c) + i : (c == one ? plane(dst, 0) + i : drop);
    blend_rows(p0, p1, out, n, bd, fb, blend_rows_, w);
  });
}

// The member list, checked whole (groups of 2..16 closed by LAST with their size, members
// inside the plane), then each group through the model's stitch.
uint32_t SoftCore::stitch() {
  const uint32_t count = cfg(kStitchCount);
  const uint32_t m = static_cast<uint32_t>(field::kGridM.get(cfg(kGrid)));
  const uint32_t area = m * m;
  const uint8_t* list = mem_ + cfg(kStitchList);
  auto entry = [&](uint32_t k) {
    const uint8_t* p = list + 4 * k;
    return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 | static_cast<uint32_t>(p[2]) << 16 |
           static_cast<uint32_t>(p[3]) << 24;
  };
  for (int pass = 0; pass < 2; ++pass) {  // 0: check, 1: apply
    uint32_t member[kMaxGroup];
    uint32_t n = 0;
    for (uint32_t k = 0; k < count; ++k) {
      const uint32_t e = entry(k);
      const uint32_t index = static_cast<uint32_t>(field::kMemberIndex.get(e));
      const bool last = field::kMemberLast.get(e);
      if (index >= area || (!last && (n == kMaxGroup - 1 || k == count - 1))) return kErrStitch;
      member[n++] = index;
      if (!last) continue;
      if (field::kMemberSize.get(e) != n || n < 2) return kErrStitch;
      if (pass == 1) {
        const uint32_t start[2] = {0, n};
        const int one = chan();
        Sample* planes[kChannels] = {plane(cfg(kRec), 0), plane(cfg(kRec), 1), plane(cfg(kRec), 2)};
        if (one >= 0)  // the channel's plane, stitched three times over
          for (Sample*& q : planes) q = plane(cfg(kRec), 0);
        gv::stitch(planes, StitchPlan{1, start, member});
      }
      n = 0;
    }
  }
  return 0;
}

uint32_t SoftCore::run() {
  const uint32_t grid = cfg(kGrid), ops = cfg(kOps);
  const int m = static_cast<int>(field::kGridM.get(grid));
  const int levels = static_cast<int>(field::kGridLevels.get(grid));
  const int bd = static_cast<int>(field::kGridBitDepth.get(grid));
  uint32_t e = 0;
  if (field::kOpsAff0.get(ops)) e |= map_affine(0);
  if (e == 0 && field::kOpsAff1.get(ops)) e |= map_affine(1);
  if (e == 0 && field::kOpsBlend.get(ops)) e |= map_blend();
  if (e != 0 || field::kOpsPredOnly.get(ops)) return e;
  const size_t area = static_cast<size_t>(m) * m;
  const int64_t lo = sample_min(bd), hi = sample_max(bd);
  const int one = chan();
  for (int c = 0; c < kChannels; ++c) {
    if (one >= 0 && c > 0) break;  // ONE_CHAN: COEF, PRED and REC are the channel's planes
    Coef* coef = reinterpret_cast<Coef*>(mem_ + cfg(kCoef) + static_cast<uint32_t>(c) * cfg(kCplane));
    if (levels > 0) idwt(coef, m, levels, static_cast<Filter>(field::kGridFilter.get(grid)), bd, tmp_);
    const Sample* pred = field::kOpsReconPred.get(ops) ? plane(cfg(kPred), c) : nullptr;
    Sample* rec = plane(cfg(kRec), c);
    for (size_t i = 0; i < area; ++i)
      rec[i] = static_cast<Sample>(clamp64(static_cast<int64_t>(coef[i]) + (pred ? pred[i] : 0), lo, hi));
  }
  return cfg(kStitchCount) > 0 ? stitch() : 0;
}

}  // namespace gv::fw
