// gv reference model, kernel `blend` (docs/bitstream.md §11).
#include "blend.hpp"

namespace gv {

void blend(const Sample* const p0[kChannels], const Sample* const p1[kChannels],
           Sample* const out[kChannels], int n, int bit_depth, const BlendParams& b,
           const WeightEntry* weights) {
  blend_samples(p0, p1, out, static_cast<size_t>(n) * n, bit_depth, b, b.count == 1 ? nullptr : weights);
}

int64_t blend_bias(const BlendParams& b, int patch, int channel) {
  const int64_t gamma = b.coefs[patch * kBlendCoefs + 3 * channel + 2];
  return gamma * (int64_t{1} << (b.frac - b.gfrac)) + (int64_t{1} << (b.frac - 1));
}

void blend_fold(const BlendParams& b, int count, BlendRow* rows) {
  // Per patch and channel: alpha, beta and the constant term folded once.
  for (int p = 0; p < count; ++p)
    for (int c = 0; c < kChannels; ++c) {
      const int32_t* k = b.coefs + p * kBlendCoefs + 3 * c;
      rows[p * kChannels + c] = BlendRow{k[0], k[1], blend_bias(b, p, c)};
    }
}

void blend_samples(const Sample* const p0[kChannels], const Sample* const p1[kChannels], Sample* const out[kChannels],
                   size_t samples, int bit_depth, const BlendParams& b, const WeightEntry* weights) {
  BlendRow rows[kMaxPatchGrid * kMaxPatchGrid * kChannels];
  blend_fold(b, weights == nullptr ? 1 : b.count, rows);
  blend_rows(p0, p1, out, samples, bit_depth, b.frac, rows, weights);
}

void blend_rows(const Sample* const p0[kChannels], const Sample* const p1[kChannels], Sample* const out[kChannels],
                size_t samples, int bit_depth, int frac, const BlendRow* rows, const WeightEntry* weights) {
  const int64_t lo = sample_min(bit_depth), hi = sample_max(bit_depth);
  auto eval = [&](const BlendRow& r, int64_t v0, int64_t v1) {
    return static_cast<int32_t>(clamp64((r.alpha * v0 + r.beta * v1 + r.b) >> frac, lo, hi));
  };
  for (int c = 0; c < kChannels; ++c) {
    const Sample* a = p0[c];
    const Sample* z = p1[c];
    Sample* o = out[c];
    if (weights == nullptr) {
      for (size_t i = 0; i < samples; ++i) o[i] = static_cast<Sample>(eval(rows[c], a[i], z[i]));
      continue;
    }
    for (size_t i = 0; i < samples; ++i) {
      const WeightEntry* w = weights + i * kWeightsPerSample;
      int32_t acc = kWeightOne / 2;
      for (int k = 0; k < kWeightsPerSample; ++k) {
        if (w[k].weight == 0) continue;
        acc += w[k].weight * eval(rows[w[k].patch * kChannels + c], a[i], z[i]);
      }
      o[i] = static_cast<Sample>(acc >> kWeightShift);
    }
  }
}

}  // namespace gv
