// gv fuzz targets: the limits every target decodes under (so executions stay fast) and helpers.
// Each fuzz_<target>.cpp defines LLVMFuzzerTestOneInput; with clang it links libFuzzer
// (GV_FUZZ=ON), with g++ replay_main.cpp runs it over the seed corpus and the regression inputs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "host/decode.hpp"

namespace gv::fuzz {

// Grids, frames and samples a fuzz input may ask for.
inline DecodeLimits limits() {
  DecodeLimits l;
  l.max_grid = 33;
  l.max_frames = 6;
  l.max_samples = 6ull * 33 * 33 * 3;
  l.max_packet = 1u << 20;
  l.max_setup = 1u << 18;  // patch-weight work of a header: 65x65 with a few patches and overlaps
  return l;
}

// Sums every sample of a decoded frame, so a bad plane pointer or size is touched.
inline uint64_t touch(const DecodedFrame& f) {
  uint64_t s = 0;
  for (int c = 0; c < kChannels; ++c)
    for (int i = 0; i < f.n * f.n; ++i) s += static_cast<uint16_t>(f.plane[c][i]);
  return s;
}

// Writes the input to a file with extension `ext` (the mesh readers take paths); returns its path.
std::string to_file(const uint8_t* data, size_t size, const char* ext);

}  // namespace gv::fuzz
