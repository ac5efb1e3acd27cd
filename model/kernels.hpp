// gv reference model: the decoder's kernels as one table of functions, the way dav1d keeps its
// DSP functions. Decoder calls through it. The model's own functions are the reference; a faster
// implementation of the same arithmetic (fast/) supplies another table, and tests/checkasm checks
// every function of it against this one bit for bit. Nothing here decides a result: a table only
// changes how fast, and on how many threads, the same words are computed.
#pragma once

#include "affine.hpp"
#include "blend.hpp"
#include "common.hpp"
#include "weights.hpp"

namespace gv {

struct Kernels {
  const char* name;
  // idwt (idwt.hpp): the inverse transform in place over data[n*n]; tmp holds n*n words.
  void (*idwt)(Coef* data, int n, int levels, Filter f, int bit_depth, Coef* tmp);
  // affine (affine.hpp): affine_rows over `samples` consecutive samples; rows holds `patches`
  // patches' rows (1 when weights == nullptr).
  void (*affine)(const Sample* const ref[kChannels], Sample* const out[kChannels], size_t samples, int bit_depth,
                 int frac, const AffineRow* rows, int patches, const WeightEntry* weights);
  // blend (blend.hpp): blend_rows over `samples` consecutive samples, rows as for affine. out may
  // be p0.
  void (*blend)(const Sample* const p0[kChannels], const Sample* const p1[kChannels], Sample* const out[kChannels],
                size_t samples, int bit_depth, int frac, const BlendRow* rows, int patches, const WeightEntry* weights);
  // The reconstruction of §12.2: out[i] = clamp(pred[i] + res[i]) to the sample range; pred ==
  // nullptr (an I-frame) predicts 0.
  void (*reconstruct)(const Sample* pred, const Coef* res, Sample* out, size_t samples, int bit_depth);
  // Runs task(arg, 0) .. task(arg, count - 1), in any order and possibly at once, and returns when
  // all have. nullptr: one after another on the caller's thread.
  void (*parallel)(int count, void (*task)(void* arg, int i), void* arg);
  // Channels the decoder works on at once (1 or kChannels); each has its own coefficient, idwt
  // and entropy buffers in the workspace (Decoder::workspace_bytes).
  int lanes;
};

// The model's functions, one channel at a time, on the caller's thread.
const Kernels& reference_kernels();

void reconstruct(const Sample* pred, const Coef* res, Sample* out, size_t samples, int bit_depth);

}  // namespace gv
