// gv host: in-memory geometry images (float and quantized) and their quantizer.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "model/common.hpp"
#include "model/syntax_enc.hpp"

namespace gv {

// One frame of an N x N geometry image: three planes x, y, z, row-major, coordinates of type T.
template <class T>
struct Planes {
  using value_type = T;
  int n = 0;
  std::array<std::vector<T>, kChannels> c;
};
// The encoder's input: float, as a prepared folder stores it (.gim), half the memory of double (a
// 513x513 frame is 3.2 MB), and gv encode of a mesh quantizes the very values gv prepare writes.
using GeometryImage = Planes<float>;
// Decoded coordinates (§4.3 in double precision, docs/bitstream.md §14).
using FloatImage = Planes<double>;
struct Frame {
  int n = 0;
  std::array<std::vector<Sample>, kChannels> c;
  const Sample* plane(int k) const { return c[k].data(); }
};

// A sequence of geometry images sharing one stitch table.
struct GeometryVideo {
  std::string name;
  int n = 0;
  std::vector<GeometryImage> frames;
  StitchTable stitch;
};

// The dequantization box of docs/bitstream.md §4.3: coordinate = (origin + s*step) * 2^-exponent.
struct Quantizer {
  int bit_depth = 16;
  int32_t origin[kChannels] = {0, 0, 0};
  uint32_t step[kChannels] = {1, 1, 1};
  int exponent = 0;
  double to_coord(int c, int32_t s) const;
  int32_t to_sample(int c, double x) const;
  // Largest exponent for which the box over all frames of `v` fits: step and origin in 32 bits.
  static Quantizer fit(const GeometryVideo& v, int bit_depth);
};

Frame quantize(const GeometryImage& f, const Quantizer& q);

}  // namespace gv
