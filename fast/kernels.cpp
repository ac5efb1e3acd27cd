// gv fast kernels: the tables over the instruction-set builds, and their threading (TBB).
#include "fast/kernels.hpp"

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include <memory>
#include <mutex>

#include "fast/isa.hpp"

namespace gv::fast {

namespace {

struct Isa {
  const char* (*name)();
  bool (*usable)();
  decltype(&generic::idwt) idwt;
  decltype(&generic::affine) affine;
  decltype(&generic::blend) blend;
  decltype(&generic::reconstruct) reconstruct;
};
constexpr Isa kIsas[] = {
    {generic::name, generic::usable, generic::idwt, generic::affine, generic::blend, generic::reconstruct},
#if GV_FAST_HAVE_AVX512
    {avx512::name, avx512::usable, avx512::idwt, avx512::affine, avx512::blend, avx512::reconstruct},
#endif
};
constexpr int kVariants = static_cast<int>(sizeof(kIsas) / sizeof(kIsas[0]));

void pool(int count, void (*task)(void*, int), void* arg) {
  tbb::parallel_for(0, count, [&](int i) { task(arg, i); });
}

// Samples a task takes in the sample-wise kernels: a multiple of the 8-lane vectors, large enough
// that a 257^2 frame makes 9 tasks and a 65^2 one a single task.
constexpr size_t kChunk = 8192;
// Calls f(at, len) for each task's samples [at, at + len), possibly at once.
template <class F>
void over_tasks(size_t samples, F&& f) {
  tbb::parallel_for(size_t{0}, (samples + kChunk - 1) / kChunk, [&](size_t k) {
    const size_t at = k * kChunk;
    f(at, samples - at < kChunk ? samples - at : kChunk);
  });
}

template <int V>
void affine_mt(const Sample* const ref[kChannels], Sample* const out[kChannels], size_t samples, int bit_depth,
               int frac, const AffineRow* rows, int patches, const WeightEntry* weights) {
  over_tasks(samples, [&](size_t at, size_t len) {
    const Sample* r[kChannels] = {ref[0] + at, ref[1] + at, ref[2] + at};
    Sample* o[kChannels] = {out[0] + at, out[1] + at, out[2] + at};
    kIsas[V].affine(r, o, len, bit_depth, frac, rows, patches, weights ? weights + at * kWeightsPerSample : nullptr);
  });
}
template <int V>
void blend_mt(const Sample* const p0[kChannels], const Sample* const p1[kChannels], Sample* const out[kChannels],
              size_t samples, int bit_depth, int frac, const BlendRow* rows, int patches, const WeightEntry* weights) {
  over_tasks(samples, [&](size_t at, size_t len) {
    const Sample* a[kChannels] = {p0[0] + at, p0[1] + at, p0[2] + at};
    const Sample* z[kChannels] = {p1[0] + at, p1[1] + at, p1[2] + at};
    Sample* o[kChannels] = {out[0] + at, out[1] + at, out[2] + at};
    kIsas[V].blend(a, z, o, len, bit_depth, frac, rows, patches, weights ? weights + at * kWeightsPerSample : nullptr);
  });
}
template <int V>
void reconstruct_mt(const Sample* pred, const Coef* res, Sample* out, size_t samples, int bit_depth) {
  over_tasks(samples, [&](size_t at, size_t len) {
    kIsas[V].reconstruct(pred ? pred + at : nullptr, res + at, out + at, len, bit_depth);
  });
}

template <int V>
Kernels single() {
  return Kernels{kIsas[V].name(), kIsas[V].idwt, kIsas[V].affine, kIsas[V].blend, kIsas[V].reconstruct, nullptr, 1};
}
template <int V>
Kernels threaded() {
  return Kernels{kIsas[V].name(), kIsas[V].idwt, affine_mt<V>, blend_mt<V>, reconstruct_mt<V>, pool, kChannels};
}

const Kernels kSingle[] = {
    single<0>(),
#if GV_FAST_HAVE_AVX512
    single<1>(),
#endif
};
const Kernels kThreaded[] = {
    threaded<0>(),
#if GV_FAST_HAVE_AVX512
    threaded<1>(),
#endif
};

std::mutex control_mutex;
std::unique_ptr<tbb::global_control> control;
int thread_limit = 0;

}  // namespace

int variant_count() { return kVariants; }
const char* variant_name(int v) { return kIsas[v].name(); }
bool variant_usable(int v) { return kIsas[v].usable(); }

const Kernels& kernels(int v, bool threaded) { return threaded ? kThreaded[v] : kSingle[v]; }

const Kernels& best() {
  int v = kVariants - 1;
  while (v > 0 && !kIsas[v].usable()) --v;
  return kThreaded[v];
}

void set_threads(int n) {
  std::lock_guard<std::mutex> lock(control_mutex);
  control.reset();
  thread_limit = n > 0 ? n : 0;
  if (thread_limit > 0)
    control = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    static_cast<size_t>(thread_limit));
}

int threads() {
  std::lock_guard<std::mutex> lock(control_mutex);
  return thread_limit > 0 ? thread_limit : tbb::info::default_concurrency();
}

}  // namespace gv::fast
