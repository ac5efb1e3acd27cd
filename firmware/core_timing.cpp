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

// Weight entries used over the m x m samples of the weight table at `at` (0 if out of memory).
uint64_t entries_used(const uint8_t* mem, size_t len, uint32_t at, uint32_t m) {
  const uint64_t area = static_cast<uint64_t>(m) * m;
  if (!inside(at, area * 8, len)) return 0;
  uint64_t used = 0;
  for (uint64_t i = 0; i < area; ++i) {
    const uint64_t w = le64(mem + at + 8 * i);
    const uint32_t w1 = static_cast<uint32_t>(kWeightW1.get(w)), w2 = static_cast<uint32_t>(kWeightW2.get(w)),
                   w3 = static_cast<uint32_t>(kWeightW3.get(w));
    used += (w1 + w2 + w3 < 256) + (w1 != 0) + (w2 != 0) + (w3 != 0);
  }
  return used;
}

}  // namespace

CoreWork core_work(const uint32_t* reg, const uint8_t* mem, size_t mem_len) {
  CoreWork w;
  const uint32_t grid = reg[kGrid / 4], ops = reg[kOps / 4];
  w.m = static_cast<uint32_t>(kGridM.get(grid));
  w.levels = static_cast<uint32_t>(kGridLevels.get(grid));
  const uint64_t area = static_cast<uint64_t>(w.m) * w.m;
  w.samples = 3 * area;
  uint64_t used = 0;  // weight entries used per channel, when a pass is local
  bool have_used = false;
  auto local_entries = [&] {
    if (!have_used) used = entries_used(mem, mem_len, reg[kWeights / 4], w.m);
    have_used = true;
    return used;
  };
  const bool aff[2] = {kOpsAff0.get(ops) != 0, kOpsAff1.get(ops) != 0};
  const bool aff_local[2] = {kOpsAff0Local.get(ops) != 0, kOpsAff1Local.get(ops) != 0};
  const uint32_t counts = reg[kCounts / 4];
  const uint32_t count[2] = {static_cast<uint32_t>(kCountsAff0.get(counts)), static_cast<uint32_t>(kCountsAff1.get(counts))};
  for (int r = 0; r < 2; ++r) {
    if (!aff[r]) continue;
    w.table_words += uint64_t{kAffineWordsPerPatch} * count[r];
    w.affine += 3 * area;
    w.affine_terms += 3 * 4 * (aff_local[r] ? local_entries() : area);
  }
  if (kOpsBlend.get(ops)) {
    w.table_words += uint64_t{kBlendWordsPerPatch} * kBcountCount.get(reg[kBcount / 4]);
    w.blend += 3 * area;
    w.blend_terms += 3 * 3 * (kOpsBlendLocal.get(ops) ? local_entries() : area);
  }
  if (w.levels == 0 || w.m < 3) {
    w.line_samples = 3 * area;
  } else {
    for (uint32_t l = w.levels; l >= 1; --l) {
      const uint64_t g = ((w.m - 1) >> (l - 1)) + 1;
      w.line_samples += 3 * 2 * g * g;
      w.lines += 3 * 2 * g;
      w.passes += 3 * 2;
    }
  }
  const uint32_t entries = reg[kStitchCount / 4], list = reg[kStitchList / 4];
  w.members = 3 * uint64_t{entries};
  if (inside(list, uint64_t{entries} * 4, mem_len))
    for (uint32_t k = 0; k < entries; ++k) {
      const uint8_t* p = mem + list + 4 * k;
      const uint32_t e = p[0] | p[1] << 8 | p[2] << 16 | static_cast<uint32_t>(p[3]) << 24;
      if (kMemberLast.get(e) && kMemberSize.get(e) > 2) w.larger += 3;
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
  e.idwt = clocks(c.idwt + c.line_sample * n(w.line_samples) + c.line * n(w.lines) +
                  c.pass * n(w.passes));
  e.stitch = w.members ? clocks(c.stitch + c.member * n(w.members) + c.larger * n(w.larger)) : 0;
  e.total = e.pred + e.idwt + e.stitch + clocks(c.other);
  return e;
}

// Calibrated by `core_timing_fit` and `core_timing_fit_lowarea` (bench/core_timing_fit.cpp, the
// fit over synthetic sequences at every grid each core takes; docs/hardware.md has the check).
//   fast: prediction 1.125/table word + 1.086/affine beat + 1.338/blend beat; idwt 173.8 +
//         1.000/line sample + 26.0/pass; stitch 1.5/member + 45/larger group
//   low-area: prediction 8.33/table word + 0.017/affine beat + 0.999/affine term + 1.350/blend
//         beat + 0.888/blend term; idwt 4.017/line sample + 1.20/line + 65.5/pass; stitch
//         4/member + 37/larger group
const CoreCosts kFastCoreCosts = {"fast core, 64-bit port, read latency 4", 0, 73735, 71170, 0, 87712, 0, 11388432, 65536, 0, 1704504, 0, 98304, 2949120, 0};
const CoreCosts kLowAreaCoreCosts = {"low-area core, 16-bit port, read latency 2", 0, 546035, 1089, 65470, 88491, 58191, 0, 263223, 78605, 4291202, 0, 262144, 2424832, 0};

}  // namespace gv::fw
