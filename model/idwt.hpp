// gv reference model, kernel `idwt`: the inverse 2-D wavelet transform by integer lifting, and
// its exact inverse `fdwt` for the encoder (docs/bitstream.md §5).
//
// Grids are N = c*2^L + 1 samples a side and the transform is in place: after `levels` forward
// levels the coefficient of each subband sits at its grid position (§5.4), so decoding at a
// reduced level of detail is "keep every 2^k-th coefficient, then run L-k inverse levels".
#pragma once

#include "common.hpp"

namespace gv {

// True if an n x n grid supports `levels` levels: (n-1) divisible by 2^levels, (n-1)>>levels >= 1.
bool grid_ok(int n, int levels);

// Inverse transform, all `levels` levels, in place over data[n*n]. `tmp` holds n*n words.
// Every lifting result is clamped to [-2^(B+7), 2^(B+7)-1], so any input is safe.
void idwt(Coef* data, int n, int levels, Filter f, int bit_depth, Coef* tmp);

// Forward transform, the exact inverse of idwt on every input for which no lifting result leaves
// the datapath range; returns kRangeOverflow (data then unspecified) if one would.
Status fdwt(Coef* data, int n, int levels, Filter f, int bit_depth, Coef* tmp);

// Keeps the coefficients at grid positions that are multiples of 2^lod, compacted in place to a
// lod_size(n, lod)^2 row-major grid: the input of idwt at reduced level of detail (§5.5).
void lod_select(Coef* data, int n, int lod);

}  // namespace gv
