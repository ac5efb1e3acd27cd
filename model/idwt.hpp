// gv reference model, kernel `idwt`: the inverse 2-D wavelet transform by integer lifting, and
// its exact inverse `fdwt` for the encoder (docs/bitstream.md §5).
//
// Grids are N = c*2^L + 1 samples a side and the transform is in place: after `levels` forward
// levels the coefficient of each subband sits at its grid position (§5.4), so decoding at a
// reduced level of detail is "keep every 2^k-th coefficient, then run L-k inverse levels".
#pragma once

#include "common.hpp"

namespace gv {

// The lifting steps of §5.3 as compile-time taps, shared with the fast kernels (fast/):
//   target[i] +/-= (sum_k coef[k] * src[i + off[k]] + round) >> shift.
// LeGall 5/3 (JPEG 2000 reversible); Deslauriers-Dubuc 9/7 and 13/7 as in Dirac (BBC Dirac
// specification 2.2, section 15.4.4). All have unit DC gain and integer taps (x9 = (x << 3) + x).
struct LiftStep {
  int taps;
  int off[4];
  int coef[4];
  int round;
  int shift;
};
struct LiftFilter {
  LiftStep predict;  // reads s, updates d (subtracted in analysis)
  LiftStep update;   // reads d, updates s (added in analysis)
};
inline constexpr LiftFilter kLiftFilters[kFilterCount] = {
    // 5/3: d -= (s[i] + s[i+1]) >> 1;  s += (d[i-1] + d[i] + 2) >> 2
    {{2, {0, 1, 0, 0}, {1, 1, 0, 0}, 0, 1}, {2, {-1, 0, 0, 0}, {1, 1, 0, 0}, 2, 2}},
    // DD 9/7: d -= (-s[i-1] + 9 s[i] + 9 s[i+1] - s[i+2] + 8) >> 4;  s += (d[i-1] + d[i] + 2) >> 2
    {{4, {-1, 0, 1, 2}, {-1, 9, 9, -1}, 8, 4}, {2, {-1, 0, 0, 0}, {1, 1, 0, 0}, 2, 2}},
    // DD 13/7: predict as 9/7;  s += (-d[i-2] + 9 d[i-1] + 9 d[i] - d[i+1] + 16) >> 5
    {{4, {-1, 0, 1, 2}, {-1, 9, 9, -1}, 8, 4}, {4, {-2, -1, 0, 1}, {-1, 9, 9, -1}, 16, 5}},
};

// Whole-sample symmetric index into s[0..m] (m >= 1): period 2m, reflect about 0 and m.
inline int mirror_s(int i, int m) {
  const int p = 2 * m;
  i %= p;
  if (i < 0) i += p;
  return i > m ? p - i : i;
}
// Half-sample symmetric index into d[0..m-1]: d[-1] = d[0], d[m] = d[m-1]; period 2m.
inline int mirror_d(int i, int m) {
  const int p = 2 * m;
  i %= p;
  if (i < 0) i += p;
  return i >= m ? p - 1 - i : i;
}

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
