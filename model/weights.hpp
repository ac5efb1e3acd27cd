// gv reference model: the overlapping-patch weights shared by kernels `affine` and `blend`
// (thesis eq. 5.5, 6.4; docs/bitstream.md §8). Derived once per sequence from the header by an
// integer procedure: 8-connected grid distance from each patch's block, where the members of a
// stitch group count as one point, so distance runs across the cut as on the surface.
#pragma once

#include "common.hpp"
#include "stitch.hpp"
#include "syntax.hpp"

namespace gv {

// K = 4 entries per sample, weights Q0.8 summing to exactly 256; unused entries have weight 0.
struct WeightEntry {
  uint16_t weight;
  uint8_t patch;
  uint8_t reserved;
};

inline size_t weight_entries(int n) {
  return static_cast<size_t>(n) * static_cast<size_t>(n) * kWeightsPerSample;
}
// Scratch bytes for derive_weights on an n x n grid.
size_t weights_scratch_bytes(int n);

// Block of patch row/column i: samples [ceil(i*N/P), ceil((i+1)*N/P)).
inline int block_begin(int n, int p, int i) { return (i * n + p - 1) / p; }

// Derives the full-resolution table from `h` and the lod-0 stitch plan.
Status derive_weights(const SequenceHeader& h, const StitchPlan& plan0, WeightEntry* out,
                      uint8_t* scratch, size_t scratch_len);

// Keeps the entries of samples at multiples of 2^lod, compacted in place (§8.4).
void weights_lod(WeightEntry* w, int n, int lod);

}  // namespace gv
