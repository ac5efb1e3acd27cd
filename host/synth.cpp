// gv host: synthetic geometry videos (see synth.hpp).
#include "host/synth.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace gv::synth {

namespace {

constexpr double kPi = std::numbers::pi;

FloatImage blank(int n) {
  FloatImage f;
  f.n = n;
  for (auto& p : f.c) p.assign(static_cast<size_t>(n) * n, 0.0);
  return f;
}

StitchTable octahedral_stitch(int n) {
  StitchTable s;
  const int e = n - 1;
  s.groups.push_back({0, static_cast<uint16_t>(e), static_cast<uint16_t>(2 * e), static_cast<uint16_t>(3 * e)});
  for (int k = 0; k < 4; ++k) {
    const int len = e / 2 - 1;
    if (len >= 1)
      s.runs.push_back({static_cast<uint16_t>(k * e + 1), static_cast<uint16_t>((k + 1) * e - 1),
                        static_cast<uint16_t>(len), 0});
  }
  return s;
}

StitchTable torus_stitch(int n) {
  StitchTable s;
  const int e = n - 1;
  s.groups.push_back({0, static_cast<uint16_t>(e), static_cast<uint16_t>(2 * e), static_cast<uint16_t>(3 * e)});
  if (e >= 2) {
    // top (0, c) with bottom (e, c) = position 3e - c; right (r, e) = e + r with left (r, 0) = 4e - r.
    s.runs.push_back({1, static_cast<uint16_t>(3 * e - 1), static_cast<uint16_t>(e - 1), 0});
    s.runs.push_back({static_cast<uint16_t>(e + 1), static_cast<uint16_t>(4 * e - 1), static_cast<uint16_t>(e - 1), 0});
  }
  return s;
}

StitchTable tube_stitch(int n) {
  StitchTable s;
  const int e = n - 1;
  // Rows wrap around the tube: (r, 0) == (r, e). Corners pair top-left/top-right and
  // bottom-left/bottom-right.
  s.groups.push_back({0, static_cast<uint16_t>(e)});
  s.groups.push_back({static_cast<uint16_t>(2 * e), static_cast<uint16_t>(3 * e)});
  if (e >= 2) s.runs.push_back({static_cast<uint16_t>(e + 1), static_cast<uint16_t>(4 * e - 1), static_cast<uint16_t>(e - 1), 0});
  return s;
}

}  // namespace

GeometryVideo ball(int n, int frames) {
  GeometryVideo v;
  v.name = "ball";
  v.n = n;
  v.stitch = octahedral_stitch(n);
  const int e = n - 1;
  for (int t = 0; t < frames; ++t) {
    FloatImage f = blank(n);
    const double ph = 2 * kPi * t / 24.0;
    const double squash = 1.0 + 0.25 * std::sin(ph);          // vertical scale
    const double bounce = 0.8 * std::fabs(std::sin(ph / 2));   // height
    const double spin = 0.15 * t;                              // rotation about y
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) {
        const double u = 2.0 * c / e - 1.0, w = 2.0 * r / e - 1.0;
        double x = u, y = w, z = 1.0 - std::fabs(u) - std::fabs(w);
        if (z < 0) {
          x = (u >= 0 ? 1 : -1) * (1 - std::fabs(w));
          y = (w >= 0 ? 1 : -1) * (1 - std::fabs(u));
        }
        const double len = std::sqrt(x * x + y * y + z * z);
        x /= len; y /= len; z /= len;
        // squash along z (up), stretch in x, y to keep the volume; spin; bounce.
        const double sx = x / std::sqrt(squash), sy = y / std::sqrt(squash), sz = z * squash;
        const double rx = std::cos(spin) * sx + std::sin(spin) * sy;
        const double ry = -std::sin(spin) * sx + std::cos(spin) * sy;
        const size_t i = static_cast<size_t>(r) * n + c;
        f.c[0][i] = rx;
        f.c[1][i] = ry;
        f.c[2][i] = sz + bounce;
      }
    v.frames.push_back(std::move(f));
  }
  return v;
}

GeometryVideo torus(int n, int frames) {
  GeometryVideo v;
  v.name = "torus";
  v.n = n;
  v.stitch = torus_stitch(n);
  const int e = n - 1;
  const double R = 1.0, a = 0.35;
  for (int t = 0; t < frames; ++t) {
    FloatImage f = blank(n);
    const double twist = 0.6 * std::sin(2 * kPi * t / 30.0);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) {
        const double th = 2 * kPi * c / e, ph = 2 * kPi * r / e;
        const double tw = ph + twist * std::sin(th);  // the tube section rotates around the ring
        const double x = (R + a * std::cos(tw)) * std::cos(th);
        const double y = (R + a * std::cos(tw)) * std::sin(th);
        const double z = a * std::sin(tw) + 0.1 * twist * std::cos(th);
        const size_t i = static_cast<size_t>(r) * n + c;
        f.c[0][i] = x;
        f.c[1][i] = y;
        f.c[2][i] = z;
      }
    v.frames.push_back(std::move(f));
  }
  return v;
}

GeometryVideo tube(int n, int frames) {
  GeometryVideo v;
  v.name = "tube";
  v.n = n;
  v.stitch = tube_stitch(n);
  const int e = n - 1;
  const double a = 0.12, L = 2.0;
  for (int t = 0; t < frames; ++t) {
    FloatImage f = blank(n);
    const double bend = 1.2 * std::sin(2 * kPi * t / 36.0) + 1e-3;  // curvature * length
    const double kappa = bend / L;
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) {
        const double s = L * r / e - L / 2;           // arc length along the tube
        const double th = 2 * kPi * c / e;            // around
        const double phi = kappa * s;                 // centreline angle
        const double cx = std::sin(phi) / kappa, cz = (1 - std::cos(phi)) / kappa;
        const double nx = -std::sin(phi), nz = std::cos(phi);  // normal in the bending plane
        const double rr = a * (1 + 0.2 * std::sin(3 * kPi * (s / L + 0.5)));
        const size_t i = static_cast<size_t>(r) * n + c;
        f.c[0][i] = cx + rr * std::cos(th) * nx;
        f.c[1][i] = rr * std::sin(th);
        f.c[2][i] = cz + rr * std::cos(th) * nz;
      }
    v.frames.push_back(std::move(f));
  }
  return v;
}

GeometryVideo by_name(const std::string& name, int n, int frames) {
  if (name == "ball") return ball(n, frames);
  if (name == "torus") return torus(n, frames);
  if (name == "tube") return tube(n, frames);
  throw std::runtime_error("unknown synthetic sequence '" + name + "' (ball, torus, tube)");
}

}  // namespace gv::synth
