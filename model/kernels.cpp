// gv reference model: the reference kernel table (kernels.hpp).
#include "kernels.hpp"

#include "idwt.hpp"

namespace gv {

void reconstruct(const Sample* pred, const Coef* res, Sample* out, size_t samples, int bit_depth) {
  const int32_t lo = sample_min(bit_depth), hi = sample_max(bit_depth);
  if (pred) {
    for (size_t i = 0; i < samples; ++i) out[i] = static_cast<Sample>(clamp32(pred[i] + res[i], lo, hi));
  } else {
    for (size_t i = 0; i < samples; ++i) out[i] = static_cast<Sample>(clamp32(res[i], lo, hi));
  }
}

namespace {

void affine_ref(const Sample* const ref[kChannels], Sample* const out[kChannels], size_t samples, int bit_depth,
                int frac, const AffineRow* rows, int, const WeightEntry* weights) {
  affine_rows(ref, out, samples, bit_depth, frac, rows, weights);
}
void blend_ref(const Sample* const p0[kChannels], const Sample* const p1[kChannels], Sample* const out[kChannels],
               size_t samples, int bit_depth, int frac, const BlendRow* rows, int, const WeightEntry* weights) {
  blend_rows(p0, p1, out, samples, bit_depth, frac, rows, weights);
}

}  // namespace

const Kernels& reference_kernels() {
  static constexpr Kernels k{"reference", idwt, affine_ref, blend_ref, reconstruct, nullptr, 1};
  return k;
}

}  // namespace gv
