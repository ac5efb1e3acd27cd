// gv reference model, kernel `affine`: the P-frame predictor. Each patch's 3x4 fixed-point affine
// transform maps a reference sample (x, y, z); overlapping patches are blended with the weights of
// weights.hpp (thesis eq. 5.5; docs/bitstream.md §10).
#pragma once

#include "common.hpp"
#include "weights.hpp"

namespace gv {

struct AffineParams {
  const int32_t* coefs;    // count x 12: a00 a01 a02 d0 a10 a11 a12 d1 a20 a21 a22 d2
  const int32_t* centers;  // count x 3: each patch's centre sample of the reference (§10.1)
  int count;               // 1: global (weights unused); P*P: local
  int frac;                // F: a = coef * 2^-F
  int tfrac;               // Ft: d = coef * 2^-Ft samples
};

// For patch p (centre k) and channel c, the transform acts about the centre:
//   y_c = clamp((sum_j a_cj * (x_j - k_j) + (k_c << F) + (d_c << (F - Ft)) + 2^(F-1)) >> F)
// and out_c = (sum_k W_k * y_c[patch_k] + 128) >> 8 over the sample's K weight entries.
void affine(const Sample* const ref[kChannels], Sample* const out[kChannels], int n, int bit_depth,
            const AffineParams& t, const WeightEntry* weights);

// One patch's map of one output channel with its constant folded (affine_bias), as the core's
// affine table holds it: y_c = clamp((a0 x_0 + a1 x_1 + a2 x_2 + b) >> F).
struct AffineRow {
  int64_t a0, a1, a2, b;
};
// The same map over `samples` consecutive samples from folded rows (rows[3 p + c]: patch p,
// channel c). weights == nullptr: global, row 0 for every sample; else the samples' K entries.
void affine_rows(const Sample* const ref[kChannels], Sample* const out[kChannels], size_t samples, int bit_depth,
                 int frac, const AffineRow* rows, const WeightEntry* weights);

// The per-patch constant of §10.2, folded once per frame: what the RTL kernel takes as b_c.
//   -sum_j a_cj k_j + (k_c << F) + (d_c << (F - Ft)) + 2^(F-1)
int64_t affine_bias(const AffineParams& t, int patch, int channel);

// Every patch's folded rows: rows[3 p + c] for p < t.count (affine's first step).
void affine_fold(const AffineParams& t, AffineRow* rows);

// The centre sample of each patch (§10.1): reference sample at the block's middle grid position
// (for the global transform, the grid's middle), at level of detail `lod`. out: count x 3.
void affine_centers(const Sample* const ref[kChannels], int n_full, int lod, int patch_grid, int count,
                    int32_t* out);

}  // namespace gv
