// gv reference model, kernel `affine` (docs/bitstream.md §10).
#include "affine.hpp"

namespace gv {

int64_t affine_bias(const AffineParams& t, int patch, int channel) {
  const int32_t* a = t.coefs + patch * kAffineCoefs + 4 * channel;
  const int32_t* k = t.centers + patch * kChannels;
  const int F = t.frac;
  return -(static_cast<int64_t>(a[0]) * k[0] + static_cast<int64_t>(a[1]) * k[1] + static_cast<int64_t>(a[2]) * k[2]) +
         static_cast<int64_t>(k[channel]) * (int64_t{1} << F) +
         static_cast<int64_t>(a[3]) * (int64_t{1} << (F - t.tfrac)) + (int64_t{1} << (F - 1));
}

void affine_fold(const AffineParams& t, AffineRow* rows) {
  // Per patch and channel: a_c0, a_c1, a_c2 and the constant term folded once:
  //   b = -sum_j a_cj k_j + (k_c << F) + (d_c << (F - Ft)) + 2^(F-1),
  // so y_c = clamp((a_c0 x_0 + a_c1 x_1 + a_c2 x_2 + b) >> F), exactly the formula of §10.
  for (int p = 0; p < t.count; ++p)
    for (int c = 0; c < kChannels; ++c) {
      const int32_t* a = t.coefs + p * kAffineCoefs + 4 * c;
      rows[p * kChannels + c] = AffineRow{a[0], a[1], a[2], affine_bias(t, p, c)};
    }
}

void affine(const Sample* const ref[kChannels], Sample* const out[kChannels], int n, int bit_depth,
            const AffineParams& t, const WeightEntry* weights) {
  AffineRow rows[kMaxPatchGrid * kMaxPatchGrid * kChannels];
  affine_fold(t, rows);
  affine_rows(ref, out, static_cast<size_t>(n) * n, bit_depth, t.frac, rows, t.count == 1 ? nullptr : weights);
}

void affine_rows(const Sample* const ref[kChannels], Sample* const out[kChannels], size_t samples, int bit_depth,
                 int frac, const AffineRow* rows, const WeightEntry* weights) {
  const int64_t lo = sample_min(bit_depth), hi = sample_max(bit_depth);
  auto eval = [&](const AffineRow& r, int64_t x0, int64_t x1, int64_t x2) {
    const int64_t v = (r.a0 * x0 + r.a1 * x1 + r.a2 * x2 + r.b) >> frac;
    return v < lo ? lo : (v > hi ? hi : v);
  };
  if (weights == nullptr) {
    for (size_t i = 0; i < samples; ++i) {
      const int64_t x0 = ref[0][i], x1 = ref[1][i], x2 = ref[2][i];
      for (int c = 0; c < kChannels; ++c) out[c][i] = static_cast<Sample>(eval(rows[c], x0, x1, x2));
    }
    return;
  }
  // Unused entries carry weight 0 and a valid patch index, so all four are evaluated.
  for (size_t i = 0; i < samples; ++i) {
    const int64_t x0 = ref[0][i], x1 = ref[1][i], x2 = ref[2][i];
    const WeightEntry* w = weights + i * kWeightsPerSample;
    for (int c = 0; c < kChannels; ++c) {
      int64_t acc = kWeightOne / 2;
      for (int k = 0; k < kWeightsPerSample; ++k)
        acc += w[k].weight * eval(rows[w[k].patch * kChannels + c], x0, x1, x2);
      out[c][i] = static_cast<Sample>(acc >> kWeightShift);
    }
  }
}

void affine_centers(const Sample* const ref[kChannels], int n_full, int lod, int patch_grid, int count,
                    int32_t* out) {
  const int m = lod_size(n_full, lod);
  for (int p = 0; p < count; ++p) {
    int r, c;
    if (count == 1) {
      r = c = (n_full - 1) / 2;
    } else {
      const int pr = p / patch_grid, pc = p % patch_grid;
      r = (block_begin(n_full, patch_grid, pr) + block_begin(n_full, patch_grid, pr + 1) - 1) / 2;
      c = (block_begin(n_full, patch_grid, pc) + block_begin(n_full, patch_grid, pc + 1) - 1) / 2;
    }
    const size_t i = static_cast<size_t>(r >> lod) * m + static_cast<size_t>(c >> lod);
    for (int ch = 0; ch < kChannels; ++ch) out[p * kChannels + ch] = ref[ch][i];
  }
}

}  // namespace gv
