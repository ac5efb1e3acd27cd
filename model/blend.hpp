// gv reference model, kernel `blend`: the B-frame predictor alpha*P0 + beta*P1 + gamma per
// channel, global or per patch with the weights of weights.hpp (thesis eq. 6.3-6.5;
// docs/bitstream.md §11). P0 and P1 are the `affine` outputs of the two references.
#pragma once

#include "common.hpp"
#include "weights.hpp"

namespace gv {

struct BlendParams {
  const int32_t* coefs;  // count x 9: alpha_x beta_x gamma_x alpha_y ... gamma_z
  int count;             // 1: global; P*P: local
  int frac;              // Fb: alpha = coef * 2^-Fb
  int gfrac;             // Fg: gamma = coef * 2^-Fg samples
};

// y_c = clamp((alpha_c*P0_c + beta_c*P1_c + (gamma_c << (Fb - Fg)) + 2^(Fb-1)) >> Fb);
// out_c = (sum_k W_k * y_c[patch_k] + 128) >> 8.
void blend(const Sample* const p0[kChannels], const Sample* const p1[kChannels],
           Sample* const out[kChannels], int n, int bit_depth, const BlendParams& b,
           const WeightEntry* weights);
// The same over `samples` consecutive samples (the planes' pointers already at the first);
// weights == nullptr: global, patch 0's coefficients for every sample.
void blend_samples(const Sample* const p0[kChannels], const Sample* const p1[kChannels], Sample* const out[kChannels],
                   size_t samples, int bit_depth, const BlendParams& b, const WeightEntry* weights);

// One patch's blend of one channel with its constant folded (blend_bias), as the core's blend
// table holds it: y_c = clamp((alpha p0 + beta p1 + b) >> Fb).
struct BlendRow {
  int64_t alpha, beta, b;
};
// The same blend over `samples` consecutive samples from folded rows (rows[3 p + c]: patch p,
// channel c). weights == nullptr: global, row 0 for every sample; else the samples' K entries.
void blend_rows(const Sample* const p0[kChannels], const Sample* const p1[kChannels], Sample* const out[kChannels],
                size_t samples, int bit_depth, int frac, const BlendRow* rows, const WeightEntry* weights);

// The per-patch constant of §11, folded once per frame: what the RTL kernel takes as b_c.
//   (gamma_c << (Fb - Fg)) + 2^(Fb-1)
int64_t blend_bias(const BlendParams& b, int patch, int channel);

// The folded rows of the first `count` patches: rows[3 p + c] (blend_samples' first step).
void blend_fold(const BlendParams& b, int count, BlendRow* rows);

}  // namespace gv
