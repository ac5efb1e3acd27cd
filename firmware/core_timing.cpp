// gv firmware: the core's clocks per frame from its work (core_timing.hpp).
#include "firmware/core_timing.hpp"

#include "firmware/core_regs.hpp"

namespace gv::fw {

using namespace field;

namespace {

uint64_t le64(const uint8_t* p) {
  uint64_t v = 0;
  for (int k = 7; k >= 0; --k) v = v << 8 | p[k];
  return v;
}

bool inside(uint64_t at, uint64_t bytes, size_t len) { return at <= len && bytes <= len - at; }

// Weight entries used over the m x m samples of the weight table at `at` (0 if out of memory):
// WEIGHT words, or (narrow) WEIGHT48 words in three planes `plane` bytes apart.
uint64_t entries_used(const uint8_t* mem, size_t len, uint32_t at, uint32_t m, bool narrow, uint32_t plane) {
  const uint64_t area = static_cast<uint64_t>(m) * m;
  if (!inside(at, narrow ? 2ull * plane + area * 2 : area * 8, len)) return 0;
  uint64_t used = 0;
  for (uint64_t i = 0; i < area; ++i) {
    uint64_t w = 0;
    if (narrow)
      for (uint32_t k = 0; k < 3; ++k) {
        const uint8_t* p = mem + at + k * plane + 2 * i;
        w |= static_cast<uint64_t>(p[0] | p[1] << 8) << (16 * k);
      }
    else
      w = le64(mem + at + 8 * i);
    const Field f1 = narrow ? kWeight48W1 : kWeightW1, f2 = narrow ? kWeight48W2 : kWeightW2,
                f3 = narrow ? kWeight48W3 : kWeightW3;
    const uint32_t w1 = static_cast<uint32_t>(f1.get(w)), w2 = static_cast<uint32_t>(f2.get(w)),
                   w3 = static_cast<uint32_t>(f3.get(w));
    used += (w1 + w2 + w3 < 256) + (w1 != 0) + (w2 != 0) + (w3 != 0);
  }
  return used;
}

}  // namespace

CoreWork core_work(const uint32_t* reg, const uint8_t* mem, size_t mem_len, uint32_t caps) {
  CoreWork w;
  const uint32_t grid = reg[kGrid / 4], ops = reg[kOps / 4];
  w.m = static_cast<uint32_t>(kGridM.get(grid));
  w.levels = static_cast<uint32_t>(kGridLevels.get(grid));
  const uint64_t area = static_cast<uint64_t>(w.m) * w.m;
  // Channels of the START (OPS.ONE_CHAN: one) and the table words a patch has for them.
  const uint64_t ch = kOpsOneChan.get(ops) ? 1 : 3;
  const bool recon = !kOpsPredOnly.get(ops);
  w.samples = recon ? ch * area : 0;
  uint64_t used = 0;  // weight entries used per channel, when a pass is local
  bool have_used = false;
  auto local_entries = [&] {
    if (!have_used) used = entries_used(mem, mem_len, reg[kWeights / 4], w.m, kCapsBeat.get(caps) == 0, reg[kPlane / 4]);
    have_used = true;
    return used;
  };
  const bool aff[2] = {kOpsAff0.get(ops) != 0, kOpsAff1.get(ops) != 0};
  const bool aff_local[2] = {kOpsAff0Local.get(ops) != 0, kOpsAff1Local.get(ops) != 0};
  const uint32_t counts = reg[kCounts / 4];
  const uint32_t count[2] = {static_cast<uint32_t>(kCountsAff0.get(counts)), static_cast<uint32_t>(kCountsAff1.get(counts))};
  for (int r = 0; r < 2; ++r) {
    if (!aff[r]) continue;
    w.table_words += uint64_t{kAffineWordsPerPatch} / 3 * ch * count[r];
    w.affine += ch * area;
    w.affine_terms += ch * 4 * (aff_local[r] ? local_entries() : area);
  }
  if (kOpsBlend.get(ops)) {
    w.table_words += uint64_t{kBlendWordsPerPatch} / 3 * ch * kBcountCount.get(reg[kBcount / 4]);
    w.blend += ch * area;
    w.blend_terms += ch * 3 * (kOpsBlendLocal.get(ops) ? local_entries() : area);
  }
  if (!recon) return w;
  if (w.levels == 0 || w.m < 3) {
    w.line_samples = ch * area;
  } else {
    for (uint32_t l = w.levels; l >= 1; --l) {
      const uint64_t g = ((w.m - 1) >> (l - 1)) + 1;
      w.line_samples += ch * 2 * g * g;
      w.lines += ch * 2 * g;
      w.passes += ch * 2;
    }
  }
  const uint32_t entries = reg[kStitchCount / 4], list = reg[kStitchList / 4];
  w.members = ch * uint64_t{entries};
  if (inside(list, uint64_t{entries} * 4, mem_len))
    for (uint32_t k = 0; k < entries; ++k) {
      const uint8_t* p = mem + list + 4 * k;
      const uint32_t e = p[0] | p[1] << 8 | p[2] << 16 | static_cast<uint32_t>(p[3]) << 24;
      if (kMemberLast.get(e) && kMemberSize.get(e) > 2) w.larger += ch;
    }
  return w;
}

namespace {
uint64_t clocks(int64_t q16) { return q16 <= 0 ? 0 : static_cast<uint64_t>((q16 + 32768) >> 16); }
int64_t n(uint64_t v) { return static_cast<int64_t>(v); }
}  // namespace

CoreEstimate core_estimate(const CoreWork& w, const CoreCosts& c) {
  CoreEstimate e;
  e.pred = clocks(c.pred + c.table_word * n(w.table_words) + c.affine * n(w.affine) + c.affine_term * n(w.affine_terms) +
                  c.blend * n(w.blend) + c.blend_term * n(w.blend_terms));
  e.idwt = !w.samples ? 0 : clocks(c.idwt + c.line_sample * n(w.line_samples) + c.line * n(w.lines) +
                  c.pass * n(w.passes));
  e.stitch = w.members ? clocks(c.stitch + c.member * n(w.members) + c.larger * n(w.larger)) : 0;
  e.total = e.pred + e.idwt + e.stitch + clocks(c.other);
  return e;
}

// Calibrated by `core_timing_fit` and `core_timing_fit_lowarea` (bench/core_timing_fit.cpp, the
// fit over synthetic sequences at every grid each core takes; docs/hardware.md has the check).
//   fast: prediction 1.125/table word + 1.086/affine beat + 1.338/blend beat; idwt 173.8 +
//         1.000/line sample + 26.0/pass; stitch 1.5/member + 45/larger group
//   low-area (a START per channel): prediction 8.76/table word + 2.712/affine beat + 0.831/affine
//         term + 1.368/blend beat + 0.889/blend term; idwt 4.017/line sample + 1.20/line +
//         65.5/pass; stitch 37 + 4/member
const CoreCosts kFastCoreCosts = {"fast core, 64-bit port, read latency 4", 0, 73735, 71170, 0, 87712, 0, 11388432, 65536, 0, 1704504, 0, 98304, 2949120, 0};
const CoreCosts kLowAreaCoreCosts = {"low-area core, 16-bit port, read latency 2", 0, 573961, 177721, 54471, 89661, 58250, 0, 263223, 78605, 4291202, 2424832, 262144, 0, 0};

}  // namespace gv::fw
