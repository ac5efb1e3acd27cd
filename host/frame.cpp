// gv host: quantization of float geometry images to the sample format (docs/bitstream.md §4.3).
#include "host/frame.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace gv {

double Quantizer::to_coord(int c, int32_t s) const {
  return std::ldexp(static_cast<double>(origin[c]) + static_cast<double>(s) * step[c], -exponent);
}

int32_t Quantizer::to_sample(int c, double x) const {
  const double s = (std::ldexp(x, exponent) - origin[c]) / step[c];
  return static_cast<int32_t>(std::clamp<double>(std::lround(s), sample_min(bit_depth), sample_max(bit_depth)));
}

Quantizer Quantizer::fit(const GeometryVideo& v, int bit_depth) {
  double lo[kChannels], hi[kChannels];
  for (int c = 0; c < kChannels; ++c) {
    lo[c] = std::numeric_limits<double>::infinity();
    hi[c] = -lo[c];
  }
  for (const GeometryImage& f : v.frames)
    for (int c = 0; c < kChannels; ++c)
      for (const double x : f.c[c]) {
        if (!std::isfinite(x)) throw std::runtime_error(v.name + ": non-finite coordinate");
        lo[c] = std::min(lo[c], x);
        hi[c] = std::max(hi[c], x);
      }
  // One step for all three channels keeps the box isotropic, so affine fits in sample space
  // are affine fits in space. Samples use 2^B - 2 levels centred on the box middle.
  double extent = 0;
  for (int c = 0; c < kChannels; ++c) extent = std::max(extent, hi[c] - lo[c]);
  if (extent <= 0) extent = 1;
  const double step = extent / ((1 << bit_depth) - 2);
  Quantizer q;
  q.bit_depth = bit_depth;
  for (int e = 62; e >= 0; --e) {
    const double s = std::ldexp(step, e);
    bool fits = s < 4294967295.0 && s >= 1;
    for (int c = 0; c < kChannels && fits; ++c) {
      const double o = std::ldexp(0.5 * (lo[c] + hi[c]), e);
      fits = std::fabs(o) < 2147483647.0;
    }
    if (!fits) continue;
    q.exponent = e;
    for (int c = 0; c < kChannels; ++c) {
      q.step[c] = static_cast<uint32_t>(std::lround(s));
      q.origin[c] = static_cast<int32_t>(std::lround(std::ldexp(0.5 * (lo[c] + hi[c]), e)));
    }
    return q;
  }
  throw std::runtime_error(v.name + ": coordinates too large to quantize");
}

Frame quantize(const GeometryImage& f, const Quantizer& q) {
  Frame out;
  out.n = f.n;
  for (int c = 0; c < kChannels; ++c) {
    out.c[c].resize(f.c[c].size());
    for (size_t i = 0; i < f.c[c].size(); ++i)
      out.c[c][i] = static_cast<Sample>(q.to_sample(c, f.c[c][i]));
  }
  return out;
}

}  // namespace gv
