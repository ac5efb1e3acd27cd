// gv fast kernels: a second implementation of the decoder's kernels (`idwt`, `affine`, `blend`
// and the reconstruction), vectorized and multi-threaded, as model/kernels.hpp tables. The model
// stays the readable reference; tests/checkasm checks every function of every build here against
// it, bit for bit. The host's decoding (gv decode, gv eval, libgv) uses the best table.
#pragma once

#include "model/kernels.hpp"

namespace gv::fast {

// The instruction-set builds in this binary, baseline first: "generic" (the compiler's
// vectorization for the target's baseline) and, on x86-64, "avx512".
int variant_count();
const char* variant_name(int v);
bool variant_usable(int v);  // this CPU runs it

// Variant v's table. threaded: a frame's prediction and channels decoded at once (lanes = 3), and
// affine, blend and the reconstruction split into chunks of samples on the thread pool (TBB; a
// channel's idwt stays one task); otherwise everything on the caller's thread.
const Kernels& kernels(int v, bool threaded);
// The fastest usable variant, threaded.
const Kernels& best();

// Threads the pool may use (0 = all cores): set before decoding, for the whole process. The
// output does not depend on it.
void set_threads(int n);
int threads();

}  // namespace gv::fast
