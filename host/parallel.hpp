// gv host: work split into fixed chunks on the thread pool (TBB; its size is fast::set_threads'),
// with results that do not depend on the number of threads: the chunks are the same for any
// pool, and a caller combines their results in chunk order.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstddef>

namespace gv {

// Calls body(chunk, begin, end) for each of the ceil(count / chunk) chunks [begin, end) of
// [0, count), possibly at once; returns when all have returned. An exception thrown by a body
// is rethrown here.
template <class Body>
void for_chunks(size_t count, size_t chunk, Body&& body) {
  const size_t chunks = chunk == 0 ? 0 : (count + chunk - 1) / chunk;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, chunks, 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t k = r.begin(); k != r.end(); ++k) {
      const size_t b = k * chunk, e = b + chunk < count ? b + chunk : count;
      body(k, b, e);
    }
  });
}

inline size_t chunk_count(size_t count, size_t chunk) { return chunk == 0 ? 0 : (count + chunk - 1) / chunk; }

}  // namespace gv
