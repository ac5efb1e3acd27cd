// gv host: surface distances through an AABB tree (see metric.hpp).
#include "host/metric.hpp"

#include "host/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <numeric>
#include <random>

namespace gv {

namespace {

inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline Vec3 mad(const Vec3& a, double s, const Vec3& b) { return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]}; }

// Closest point on triangle abc to p, by Voronoi regions (Ericson, Real-Time Collision Detection,
// section 5.1.5); returns the squared distance.
double point_triangle_sq(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  auto sq = [&](const Vec3& q) { const Vec3 d = sub(p, q); return dot(d, d); };
  if (d1 <= 0 && d2 <= 0) return sq(a);
  const Vec3 bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return sq(b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return sq(mad(a, d1 / (d1 - d3), ab));
  const Vec3 cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return sq(c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return sq(mad(a, d2 / (d2 - d6), ac));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return sq(mad(b, (d4 - d3) / ((d4 - d3) + (d5 - d6)), sub(c, b)));
  const double den = 1 / (va + vb + vc);
  const double v = vb * den, w = vc * den;
  return sq(mad(mad(a, v, ab), w, ac));
}

struct Box {
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  void add(const Vec3& p) {
    for (int k = 0; k < 3; ++k) { lo[k] = std::min(lo[k], p[k]); hi[k] = std::max(hi[k], p[k]); }
  }
  double distance_sq(const Vec3& p) const {
    double d = 0;
    for (int k = 0; k < 3; ++k) {
      const double e = p[k] < lo[k] ? lo[k] - p[k] : (p[k] > hi[k] ? p[k] - hi[k] : 0);
      d += e * e;
    }
    return d;
  }
};

}  // namespace

struct Bvh::Impl {
  struct Node {
    Box box;
    int left = -1, right = -1;  // children, or -1 for a leaf
    int begin = 0, end = 0;     // leaf triangle range in order
  };
  const TriMesh* m;
  std::vector<int> order;
  std::vector<Node> nodes;
  std::vector<Vec3> centroid;

  int build(int begin, int end) {
    Node nd;
    Box cb;
    for (int i = begin; i < end; ++i) {
      for (int v : m->f[order[i]]) nd.box.add(m->v[v]);
      cb.add(centroid[order[i]]);
    }
    const int id = static_cast<int>(nodes.size());
    nodes.push_back(nd);
    if (end - begin <= 4) {
      nodes[id].begin = begin;
      nodes[id].end = end;
      return id;
    }
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (cb.hi[k] - cb.lo[k] > cb.hi[axis] - cb.lo[axis]) axis = k;
    const int mid = (begin + end) / 2;
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](int x, int y) { return centroid[x][axis] < centroid[y][axis]; });
    const int l = build(begin, mid), r = build(mid, end);
    nodes[id].left = l;
    nodes[id].right = r;
    return id;
  }
};

Bvh::Bvh(const TriMesh& m) : impl_(new Impl) {
  impl_->m = &m;
  impl_->order.resize(m.f.size());
  std::iota(impl_->order.begin(), impl_->order.end(), 0);
  impl_->centroid.resize(m.f.size());
  for (size_t i = 0; i < m.f.size(); ++i)
    for (int k = 0; k < 3; ++k)
      impl_->centroid[i][k] = (m.v[m.f[i][0]][k] + m.v[m.f[i][1]][k] + m.v[m.f[i][2]][k]) / 3;
  impl_->nodes.reserve(2 * m.f.size() / 4 + 2);
  if (!m.f.empty()) impl_->build(0, static_cast<int>(m.f.size()));
}
Bvh::~Bvh() = default;
Bvh::Bvh(Bvh&&) noexcept = default;

double Bvh::distance_sq(const Vec3& p) const {
  const Impl& s = *impl_;
  double best = 1e300;
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top) {
    const Impl::Node& nd = s.nodes[stack[--top]];
    if (nd.box.distance_sq(p) >= best) continue;
    if (nd.left < 0) {
      for (int i = nd.begin; i < nd.end; ++i) {
        const Tri& t = s.m->f[s.order[i]];
        best = std::min(best, point_triangle_sq(p, s.m->v[t[0]], s.m->v[t[1]], s.m->v[t[2]]));
      }
      continue;
    }
    const double dl = s.nodes[nd.left].box.distance_sq(p), dr = s.nodes[nd.right].box.distance_sq(p);
    // Visit the nearer child first (pushed last).
    if (dl < dr) { stack[top++] = nd.right; stack[top++] = nd.left; }
    else { stack[top++] = nd.left; stack[top++] = nd.right; }
  }
  return best;
}

namespace {

std::vector<Vec3> area_samples(const TriMesh& m, int count, uint64_t seed) {
  std::vector<double> area(m.f.size());
  double total = 0;
  for (size_t i = 0; i < m.f.size(); ++i) {
    const Vec3 c = cross(sub(m.v[m.f[i][1]], m.v[m.f[i][0]]), sub(m.v[m.f[i][2]], m.v[m.f[i][0]]));
    area[i] = std::sqrt(dot(c, c)) / 2;
    total += area[i];
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec3> out;
  out.reserve(static_cast<size_t>(count) + m.f.size());
  double carry = u(rng);
  for (size_t i = 0; i < m.f.size(); ++i) {
    carry += total > 0 ? count * area[i] / total : 0;
    while (carry >= 1) {
      carry -= 1;
      double r1 = u(rng), r2 = u(rng);
      if (r1 + r2 > 1) { r1 = 1 - r1; r2 = 1 - r2; }
      const Vec3& a = m.v[m.f[i][0]];
      const Vec3 ab = sub(m.v[m.f[i][1]], a), ac = sub(m.v[m.f[i][2]], a);
      out.push_back(mad(mad(a, r1, ab), r2, ac));
    }
  }
  return out;
}

void one_way(const TriMesh& from, const TriMesh& to, int samples, uint64_t seed, double* rms, double* mx) {
  const std::vector<Vec3> pts = area_samples(from, samples, seed);
  const Bvh bvh(to);
  // Points in fixed chunks, summed in order: the same result on any number of threads.
  constexpr size_t kPointsPerChunk = 4096;
  const size_t chunks = chunk_count(pts.size(), kPointsPerChunk);
  std::vector<double> sum(chunks, 0), best(chunks, 0);
  for_chunks(pts.size(), kPointsPerChunk, [&](size_t c, size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const double d = bvh.distance_sq(pts[i]);
      sum[c] += d;
      best[c] = std::max(best[c], d);
    }
  });
  double s = 0, b = 0;
  for (size_t c = 0; c < chunks; ++c) { s += sum[c]; b = std::max(b, best[c]); }
  *rms = pts.empty() ? 0 : std::sqrt(s / pts.size());
  *mx = std::sqrt(b);
}

}  // namespace

SurfaceDistance surface_distance(const TriMesh& a, const TriMesh& b, int samples, uint64_t seed) {
  SurfaceDistance d;
  one_way(a, b, samples, seed, &d.rms_ab, &d.max_ab);
  one_way(b, a, samples, seed + 1, &d.rms_ba, &d.max_ba);
  return d;
}

double bbox_diagonal(const std::vector<Vec3>& v) {
  Box b;
  for (const Vec3& p : v) b.add(p);
  const Vec3 d = sub(b.hi, b.lo);
  return std::sqrt(dot(d, d));
}

double measure_diagonal(const std::vector<Vec3>& first_frame, const std::string& name) {
  const double d = bbox_diagonal(first_frame);
  if (!(d > 0) || !std::isfinite(d))
    throw std::runtime_error(name + ": the first frame's vertices are all at one point (its bounding-box diagonal, "
                             "the scale of the distances, is 0)");
  return d;
}

}  // namespace gv
