// gv reference model, kernel `blend` (docs/bitstream.md §11).
#include "blend.hpp"

namespace gv {

void blend(const Sample* const p0[kChannels], const Sample* const p1[kChannels],
           Sample* const out[kChannels], int n, int bit_depth, const BlendParams& b,
           const WeightEntry* weights) {
  blend_samples(p0, p1, out, static_cast<size_t>(n) * n, bit_depth, b, b.count == 1 ? nullptr : weights);
}

void blend_samples(const Sample* const p0[kChannels], const Sample* const p1[kChannels], Sample* const out[kChannels],
                   size_t samples, int bit_depth, const BlendParams& b, const WeightEntry* weights) {
  const size_t area = samples;
  const int64_t lo = sample_min(bit_depth), hi = sample_max(bit_depth);
  const int64_t round = int64_t{1} << (b.frac - 1);
  const int gshift = b.frac - b.gfrac;
  auto eval = [&](const int32_t* k, int c, int64_t v0, int64_t v1) {
    const int64_t acc = k[3 * c] * v0 + k[3 * c + 1] * v1 +
                        static_cast<int64_t>(k[3 * c + 2]) * (int64_t{1} << gshift) + round;
    return static_cast<int32_t>(clamp64(acc >> b.frac, lo, hi));
  };
  for (int c = 0; c < kChannels; ++c) {
    const Sample* a = p0[c];
    const Sample* z = p1[c];
    Sample* o = out[c];
    if (weights == nullptr) {
      for (size_t i = 0; i < area; ++i) o[i] = static_cast<Sample>(eval(b.coefs, c, a[i], z[i]));
      continue;
    }
    for (size_t i = 0; i < area; ++i) {
      const WeightEntry* w = weights + i * kWeightsPerSample;
      int32_t acc = kWeightOne / 2;
      for (int k = 0; k < kWeightsPerSample; ++k) {
        if (w[k].weight == 0) continue;
        acc += w[k].weight * eval(b.coefs + w[k].patch * kBlendCoefs, c, a[i], z[i]);
      }
      o[i] = static_cast<Sample>(acc >> kWeightShift);
    }
  }
}

}  // namespace gv
