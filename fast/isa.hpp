// gv fast kernels: the functions of one instruction set's build of fast/isa.cpp. Each namespace
// below is one build of the same source; fast/kernels.hpp is the interface the decoder uses.
#pragma once

#include "model/affine.hpp"
#include "model/blend.hpp"
#include "model/common.hpp"
#include "model/weights.hpp"

namespace gv::fast {

#define GV_FAST_ISA_FUNCTIONS                                                                                        \
  const char* name();                                                                                                \
  bool usable(); /* this CPU runs it */                                                                             \
  void idwt(Coef* data, int n, int levels, Filter f, int bit_depth, Coef* tmp);                                      \
  void affine(const Sample* const ref[kChannels], Sample* const out[kChannels], size_t samples, int bit_depth,        \
              int frac, const AffineRow* rows, int patches, const WeightEntry* weights);                             \
  void blend(const Sample* const p0[kChannels], const Sample* const p1[kChannels], Sample* const out[kChannels],     \
             size_t samples, int bit_depth, int frac, const BlendRow* rows, int patches, const WeightEntry* weights); \
  void reconstruct(const Sample* pred, const Coef* res, Sample* out, size_t samples, int bit_depth);

namespace generic { GV_FAST_ISA_FUNCTIONS }
#if GV_FAST_HAVE_AVX512
namespace avx512 { GV_FAST_ISA_FUNCTIONS }
#endif
#undef GV_FAST_ISA_FUNCTIONS

}  // namespace gv::fast
