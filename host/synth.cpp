// gv host: synthetic geometry videos (see synth.hpp).
#include "host/synth.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>

namespace gv::synth {

namespace {

constexpr double kPi = std::numbers::pi;

GeometryImage blank(int n) {
  GeometryImage f;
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
    GeometryImage f = blank(n);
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
    GeometryImage f = blank(n);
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
    GeometryImage f = blank(n);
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

namespace {

// The ball's motion: squash along z with volume kept, spin about z, bounce (see ball()).
Vec3 ball_motion(const Vec3& p, int t) {
  const double ph = 2 * kPi * t / 24.0;
  const double squash = 1.0 + 0.25 * std::sin(ph);
  const double bounce = 0.8 * std::fabs(std::sin(ph / 2));
  const double spin = 0.15 * t;
  const double sx = p[0] / std::sqrt(squash), sy = p[1] / std::sqrt(squash), sz = p[2] * squash;
  return {std::cos(spin) * sx + std::sin(spin) * sy, -std::sin(spin) * sx + std::cos(spin) * sy, sz + bounce};
}

void icosphere(int subdivisions, std::vector<Vec3>& v, std::vector<Tri>& f) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
       {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  f = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
       {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8}, {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back({(v[a][0] + v[b][0]) / 2, (v[a][1] + v[b][1]) / 2, (v[a][2] + v[b][2]) / 2});
      return mid[key] = static_cast<int>(v.size() - 1);
    };
    std::vector<Tri> g;
    for (const Tri& x : f) {
      const int a = midpoint(x[0], x[1]), b = midpoint(x[1], x[2]), c = midpoint(x[2], x[0]);
      g.push_back({x[0], a, c});
      g.push_back({x[1], b, a});
      g.push_back({x[2], c, b});
      g.push_back({a, b, c});
    }
    f.swap(g);
  }
  for (Vec3& p : v) {
    const double l = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    for (double& c : p) c /= l;
  }
}

// A (nu x nv) quad grid, wrapped in u always and in v if wrap_v, as triangles.
std::vector<Tri> grid_mesh(int nu, int nv, bool wrap_v) {
  std::vector<Tri> f;
  const int rows = wrap_v ? nv : nv - 1;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < nu; ++i) {
      const int a = j * nu + i, b = j * nu + (i + 1) % nu;
      const int c = ((j + 1) % nv) * nu + i, d = ((j + 1) % nv) * nu + (i + 1) % nu;
      f.push_back({a, b, d});
      f.push_back({a, d, c});
    }
  return f;
}

}  // namespace

MeshAnimation ball_mesh(int subdivisions, int frames) {
  MeshAnimation m;
  m.name = "ball-mesh";
  std::vector<Vec3> base;
  icosphere(subdivisions, base, m.faces);
  for (int t = 0; t < frames; ++t) {
    std::vector<Vec3> p;
    for (const Vec3& b : base) p.push_back(ball_motion(b, t));
    m.positions.push_back(std::move(p));
    m.frame_files.push_back("ball-mesh frame " + std::to_string(t + 1));
  }
  return m;
}

MeshAnimation torus_mesh(int nu, int nv, int frames) {
  MeshAnimation m;
  m.name = "torus-mesh";
  m.faces = grid_mesh(nu, nv, true);
  for (int t = 0; t < frames; ++t) {
    const double twist = 0.6 * std::sin(2 * kPi * t / 30.0);
    std::vector<Vec3> p;
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        const double th = 2 * kPi * i / nu, ph = 2 * kPi * j / nv + twist * std::sin(2 * kPi * i / nu);
        p.push_back({(1 + 0.35 * std::cos(ph)) * std::cos(th), (1 + 0.35 * std::cos(ph)) * std::sin(th),
                     0.35 * std::sin(ph) + 0.1 * twist * std::cos(th)});
      }
    m.positions.push_back(std::move(p));
    m.frame_files.push_back("torus-mesh frame " + std::to_string(t + 1));
  }
  return m;
}

MeshAnimation tube_mesh(int nu, int nv, int frames) {
  MeshAnimation m;
  m.name = "tube-mesh";
  m.faces = grid_mesh(nu, nv, false);
  const double L = 2.0;
  for (int t = 0; t < frames; ++t) {
    const double kappa = (1.2 * std::sin(2 * kPi * t / 36.0) + 1e-3) / L;
    std::vector<Vec3> p;
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        const double s = L * j / (nv - 1) - L / 2, th = 2 * kPi * i / nu, phi = kappa * s;
        const double rr = 0.12 * (1 + 0.2 * std::sin(3 * kPi * (s / L + 0.5)));
        p.push_back({std::sin(phi) / kappa - rr * std::cos(th) * std::sin(phi), rr * std::sin(th),
                     (1 - std::cos(phi)) / kappa + rr * std::cos(th) * std::cos(phi)});
      }
    m.positions.push_back(std::move(p));
    m.frame_files.push_back("tube-mesh frame " + std::to_string(t + 1));
  }
  return m;
}

MeshAnimation two_balls_mesh(int frames) {
  MeshAnimation m = ball_mesh(1, frames);
  m.name = "two-balls";
  const size_t n = m.vertex_count();
  const size_t nf = m.faces.size();
  for (size_t i = 0; i < nf; ++i) m.faces.push_back({m.faces[i][0] + static_cast<int>(n), m.faces[i][1] + static_cast<int>(n), m.faces[i][2] + static_cast<int>(n)});
  for (auto& p : m.positions) {
    const size_t k = p.size();
    for (size_t i = 0; i < k; ++i) p.push_back({p[i][0] + 3, p[i][1], p[i][2]});
  }
  return m;
}

MeshAnimation mesh_by_name(const std::string& name, int frames) {
  if (name == "ball") return ball_mesh(3, frames);
  if (name == "torus") return torus_mesh(48, 24, frames);
  if (name == "tube") return tube_mesh(32, 40, frames);
  if (name == "two-balls") return two_balls_mesh(frames);
  throw std::runtime_error("unknown synthetic mesh '" + name + "' (ball, torus, tube, two-balls)");
}

GeometryVideo by_name(const std::string& name, int n, int frames) {
  if (name == "ball") return ball(n, frames);
  if (name == "torus") return torus(n, frames);
  if (name == "tube") return tube(n, frames);
  throw std::runtime_error("unknown synthetic sequence '" + name + "' (ball, torus, tube)");
}

}  // namespace gv::synth
