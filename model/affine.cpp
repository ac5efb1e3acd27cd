// gv reference model, kernel `affine` (docs/bitstream.md §10).
#include "affine.hpp"

namespace gv {

namespace {

inline int32_t apply_row(const int32_t* a, int64_t t_scaled, int64_t round, int frac,
                         int64_t x0, int64_t x1, int64_t x2, int32_t lo, int32_t hi) {
  const int64_t acc = a[0] * x0 + a[1] * x1 + a[2] * x2 + t_scaled + round;
  return static_cast<int32_t>(clamp64(acc >> frac, lo, hi));
}

}  // namespace

void affine(const Sample* const ref[kChannels], Sample* const out[kChannels], int n, int bit_depth,
            const AffineParams& t, const WeightEntry* weights) {
  const size_t area = static_cast<size_t>(n) * n;
  const int32_t lo = sample_min(bit_depth), hi = sample_max(bit_depth);
  const int64_t round = int64_t{1} << (t.frac - 1);
  const int tshift = t.frac - t.tfrac;
  // Translations pre-scaled to Q(F): t_c << (F - Ft).
  int64_t tr[kMaxPatchGrid * kMaxPatchGrid][kChannels];
  for (int p = 0; p < t.count; ++p)
    for (int c = 0; c < kChannels; ++c)
      tr[p][c] = static_cast<int64_t>(t.coefs[p * kAffineCoefs + 4 * c + 3]) * (int64_t{1} << tshift);

  if (t.count == 1) {
    const int32_t* a = t.coefs;
    for (size_t i = 0; i < area; ++i) {
      const int64_t x0 = ref[0][i], x1 = ref[1][i], x2 = ref[2][i];
      for (int c = 0; c < kChannels; ++c)
        out[c][i] = static_cast<Sample>(
            apply_row(a + 4 * c, tr[0][c], round, t.frac, x0, x1, x2, lo, hi));
    }
    return;
  }
  for (size_t i = 0; i < area; ++i) {
    const int64_t x0 = ref[0][i], x1 = ref[1][i], x2 = ref[2][i];
    const WeightEntry* w = weights + i * kWeightsPerSample;
    int32_t acc[kChannels] = {kWeightOne / 2, kWeightOne / 2, kWeightOne / 2};
    for (int k = 0; k < kWeightsPerSample; ++k) {
      if (w[k].weight == 0) continue;  // contributes nothing; skipping is exact
      const int p = w[k].patch;
      const int32_t* a = t.coefs + p * kAffineCoefs;
      for (int c = 0; c < kChannels; ++c)
        acc[c] += w[k].weight * apply_row(a + 4 * c, tr[p][c], round, t.frac, x0, x1, x2, lo, hi);
    }
    for (int c = 0; c < kChannels; ++c) out[c][i] = static_cast<Sample>(acc[c] >> kWeightShift);
  }
}

}  // namespace gv
