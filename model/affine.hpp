// gv reference model, kernel `affine`: the P-frame predictor. Each patch's 3x4 fixed-point affine
// transform maps a reference sample (x, y, z); overlapping patches are blended with the weights of
// weights.hpp (thesis eq. 5.5; docs/bitstream.md §10).
#pragma once

#include "common.hpp"
#include "weights.hpp"

namespace gv {

struct AffineParams {
  const int32_t* coefs;  // count x 12: a00 a01 a02 t0 a10 a11 a12 t1 a20 a21 a22 t2
  int count;             // 1: global (weights unused); P*P: local
  int frac;              // F: a = coef * 2^-F
  int tfrac;             // Ft: t = coef * 2^-Ft samples
};

// For patch p and channel c:
//   y_c = clamp((sum_j a_cj * x_j + (t_c << (F - Ft)) + 2^(F-1)) >> F)
// and out_c = (sum_k W_k * y_c[patch_k] + 128) >> 8 over the sample's K weight entries.
void affine(const Sample* const ref[kChannels], Sample* const out[kChannels], int n, int bit_depth,
            const AffineParams& t, const WeightEntry* weights);

}  // namespace gv
