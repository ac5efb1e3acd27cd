// gv host: mean-value parametrization and stretch minimization (see param.hpp).
#include "host/param.hpp"

#include <klu.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace gv {

namespace {

inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// tan(angle/2) at the corner between vectors a and b: |a x b| / (|a||b| + a.b).
inline double tan_half(const Vec3& a, const Vec3& b) {
  const double la = norm(a), lb = norm(b);
  const double den = la * lb + dot(a, b);
  const double s = norm(cross(a, b));
  if (den <= 1e-300) return 1e3;
  return s / den;
}

}  // namespace

// SuiteSparse's KLU (Davis and Palamadai Natarajan 2010). A pattern (faces and fixed vertices) is
// assembled once: the compressed columns, and for every face corner's two weights the entry (or
// right-hand side) it adds to. Its fill-reducing ordering depends only on the pattern, so one
// symbolic analysis serves every system of that pattern; it is only read after it is made, so
// caches on several threads may share it.
struct MeanValuePattern {
  std::vector<Tri> faces;         // the pattern this assembly is for
  std::vector<char> fixed;
  std::vector<int> index;         // vertex -> unknown, -1 when fixed
  int n = 0;                      // unknowns
  std::vector<int> outer, inner;  // compressed columns
  std::vector<int> slot;          // per face corner c: entries of (i, j) and (i, k), -1 if j / k is fixed
  std::vector<int> diag;          // per unknown: its diagonal entry
  klu_common common;
  klu_symbolic* symbolic = nullptr;

  MeanValuePattern(const std::vector<Tri>& f, const std::vector<char>& x);
  ~MeanValuePattern() {
    if (symbolic) klu_free_symbolic(&symbolic, &common);
  }
  MeanValuePattern(const MeanValuePattern&) = delete;
  MeanValuePattern& operator=(const MeanValuePattern&) = delete;
  bool matches(const std::vector<Tri>& f, const std::vector<char>& x) const { return f == faces && x == fixed; }
};

MeanValuePattern::MeanValuePattern(const std::vector<Tri>& f, const std::vector<char>& x) : faces(f), fixed(x) {
  klu_defaults(&common);
  index.assign(fixed.size(), -1);
  for (size_t v = 0; v < fixed.size(); ++v)
    if (!fixed[v]) index[v] = n++;
  // Each unknown's neighbours in its row, sorted: the rows of the pattern. The mean-value matrix
  // is structurally symmetric (an edge between two free vertices gives both entries), so its rows
  // are also its compressed columns.
  std::vector<std::vector<int>> row(n);
  for (int r = 0; r < n; ++r) row[r].push_back(r);
  for (const Tri& t : faces)
    for (int c = 0; c < 3; ++c) {
      const int i = t[c];
      if (fixed[i]) continue;
      for (int o : {t[(c + 1) % 3], t[(c + 2) % 3]})
        if (!fixed[o]) row[index[i]].push_back(index[o]);
    }
  outer.assign(n + 1, 0);
  for (int r = 0; r < n; ++r) {
    std::sort(row[r].begin(), row[r].end());
    row[r].erase(std::unique(row[r].begin(), row[r].end()), row[r].end());
    outer[r + 1] = outer[r] + static_cast<int>(row[r].size());
  }
  inner.reserve(outer[n]);
  for (int r = 0; r < n; ++r) inner.insert(inner.end(), row[r].begin(), row[r].end());
  // Entry (i, o) is found in column o, whose row indices are sorted.
  auto entry = [&](int i, int o) {
    return static_cast<int>(std::lower_bound(inner.begin() + outer[o], inner.begin() + outer[o + 1], i) - inner.begin());
  };
  diag.resize(n);
  for (int r = 0; r < n; ++r) diag[r] = entry(r, r);
  slot.assign(faces.size() * 6, -1);
  for (size_t fi = 0; fi < faces.size(); ++fi)
    for (int c = 0; c < 3; ++c) {
      const Tri& t = faces[fi];
      const int i = t[c];
      if (fixed[i]) continue;
      const int j = t[(c + 1) % 3], k = t[(c + 2) % 3];
      if (!fixed[j]) slot[fi * 6 + c * 2] = entry(index[i], index[j]);
      if (!fixed[k]) slot[fi * 6 + c * 2 + 1] = entry(index[i], index[k]);
    }
  if (n == 0) return;
  symbolic = klu_analyze(n, outer.data(), inner.data(), &common);
  if (!symbolic) throw std::runtime_error("mean-value parametrization: KLU analysis failed (status " + std::to_string(common.status) + ")");
}

// One system after another of a pattern. The first is factored with partial pivoting; later ones
// reuse its pivot order (klu_refactor), which is stable here because a mean-value matrix is
// diagonally dominant (each row's weights are positive and sum to its diagonal). A
// refactorization whose pivot growth is poor is redone afresh.
struct MeanValueSolver {
  std::shared_ptr<const MeanValuePattern> pattern;
  std::vector<double> values, rhs;  // this system's entries; right-hand sides u then v
  klu_common common;
  klu_numeric* numeric = nullptr;

  MeanValueSolver() { klu_defaults(&common); }
  ~MeanValueSolver() { release(); }
  void release() {
    if (numeric) klu_free_numeric(&numeric, &common);
  }
  void use(std::shared_ptr<const MeanValuePattern> p) {
    release();
    pattern = std::move(p);
    values.resize(pattern->inner.size());
    rhs.resize(2 * static_cast<size_t>(pattern->n));
  }
  void factor();
};

void MeanValueSolver::factor() {
  const MeanValuePattern& p = *pattern;
  int* const ap = const_cast<int*>(p.outer.data());  // KLU's interface is not const; it only reads them
  int* const ai = const_cast<int*>(p.inner.data());
  klu_symbolic* const sym = p.symbolic;
  double* const ax = values.data();
  if (numeric) {
    if (klu_refactor(ap, ai, ax, sym, numeric, &common) && common.status == KLU_OK &&
        klu_rgrowth(ap, ai, ax, sym, numeric, &common) && common.rgrowth > 1e-8)
      return;
    klu_free_numeric(&numeric, &common);
  }
  numeric = klu_factor(ap, ai, ax, sym, &common);
  if (!numeric || common.status != KLU_OK) {
    if (numeric) klu_free_numeric(&numeric, &common);
    throw std::runtime_error("mean-value parametrization: singular system (a vertex without fixed path to the boundary?)");
  }
}

MeanValueCache::MeanValueCache() : solver(std::make_unique<MeanValueSolver>()) {}
MeanValueCache::~MeanValueCache() = default;
MeanValueCache MeanValueCache::share() const {
  MeanValueCache c;
  if (solver->pattern) c.solver->use(solver->pattern);
  return c;
}
MeanValueCache::MeanValueCache(MeanValueCache&&) noexcept = default;

void mean_value_pattern(const std::vector<Tri>& faces, const std::vector<char>& fixed, MeanValueCache& cache) {
  MeanValueSolver& s = *cache.solver;
  if (!s.pattern || !s.pattern->matches(faces, fixed)) s.use(std::make_shared<const MeanValuePattern>(faces, fixed));
}

void mean_value_map(const std::vector<Tri>& faces, const std::vector<Vec3>& pos, const std::vector<char>& fixed,
                    const std::vector<double>& scale, std::vector<Vec2>& uv) {
  MeanValueCache once;
  mean_value_map(faces, pos, fixed, scale, uv, once);
}

void mean_value_map(const std::vector<Tri>& faces, const std::vector<Vec3>& pos, const std::vector<char>& fixed,
                    const std::vector<double>& scale, std::vector<Vec2>& uv, MeanValueCache& cache) {
  mean_value_pattern(faces, fixed, cache);
  MeanValueSolver& s = *cache.solver;
  const MeanValuePattern& p = *s.pattern;
  if (p.n == 0) return;
  std::fill(s.values.begin(), s.values.end(), 0.0);
  std::fill(s.rhs.begin(), s.rhs.end(), 0.0);
  double* const bu = s.rhs.data();
  double* const bv = s.rhs.data() + p.n;
  // For each corner i of each face, the edges (i, j) and (i, k) each get tan(alpha/2)/|e|, alpha the
  // angle at i in this face: summing over faces gives Floater's mean-value weight.
  for (size_t fi = 0; fi < faces.size(); ++fi)
    for (int c = 0; c < 3; ++c) {
      const Tri& t = faces[fi];
      const int i = t[c];
      if (fixed[i]) continue;
      const int r = p.index[i];
      const int far[2] = {t[(c + 1) % 3], t[(c + 2) % 3]};
      const Vec3 e[2] = {sub(pos[far[0]], pos[i]), sub(pos[far[1]], pos[i])};
      const double th = tan_half(e[0], e[1]);
      for (int q = 0; q < 2; ++q) {
        const int o = far[q];
        double w = th / std::max(norm(e[q]), 1e-300);
        if (!scale.empty()) w /= scale[o];
        s.values[p.diag[r]] += w;
        const int at = p.slot[fi * 6 + c * 2 + q];
        if (at < 0) {
          bu[r] += w * uv[o][0];
          bv[r] += w * uv[o][1];
        } else {
          s.values[at] -= w;
        }
      }
    }
  s.factor();
  if (!klu_solve(p.symbolic, s.numeric, p.n, 2, s.rhs.data(), &s.common))
    throw std::runtime_error("mean-value parametrization: KLU solve failed");
  for (size_t v = 0; v < pos.size(); ++v)
    if (!fixed[v]) uv[v] = {bu[p.index[v]], bv[p.index[v]]};
}

double l2_stretch(const std::vector<Tri>& faces, const std::vector<Vec3>& pos, const std::vector<Vec2>& uv,
                  std::vector<double>* face_stretch) {
  double num = 0, a3 = 0, a2 = 0;
  if (face_stretch) face_stretch->assign(faces.size(), 0.0);
  for (size_t f = 0; f < faces.size(); ++f) {
    const Tri& t = faces[f];
    const Vec3 &p1 = pos[t[0]], &p2 = pos[t[1]], &p3 = pos[t[2]];
    const double s1 = uv[t[0]][0], s2 = uv[t[1]][0], s3 = uv[t[2]][0];
    const double t1 = uv[t[0]][1], t2 = uv[t[1]][1], t3 = uv[t[2]][1];
    const double A = ((s2 - s1) * (t3 - t1) - (s3 - s1) * (t2 - t1)) / 2;
    const double area3 = norm(cross(sub(p2, p1), sub(p3, p1))) / 2;
    double l2sq;
    if (A <= 1e-300) {
      l2sq = 1e12;
    } else {
      Vec3 Ss, St;
      for (int k = 0; k < 3; ++k) {
        Ss[k] = (p1[k] * (t2 - t3) + p2[k] * (t3 - t1) + p3[k] * (t1 - t2)) / (2 * A);
        St[k] = (p1[k] * (s3 - s2) + p2[k] * (s1 - s3) + p3[k] * (s2 - s1)) / (2 * A);
      }
      l2sq = (dot(Ss, Ss) + dot(St, St)) / 2;
    }
    num += l2sq * area3;
    a3 += area3;
    a2 += std::max(A, 0.0);
    if (face_stretch) (*face_stretch)[f] = std::sqrt(l2sq);
  }
  if (a3 <= 0) return 0;
  return std::sqrt(num / a3) * std::sqrt(a2 / a3);
}

StretchEnergy::StretchEnergy(const std::vector<Tri>& faces, const std::vector<std::vector<Vec3>>& frames, bool all_frames)
    : faces_(faces), frames_(frames), nf_(all_frames ? frames.size() : 1), vfaces_(frames[0].size()), area3_(nf_) {
  for (size_t f = 0; f < faces.size(); ++f)
    for (int v : faces[f]) vfaces_[v].push_back(static_cast<int>(f));
  for (size_t k = 0; k < nf_; ++k) {
    area3_[k].resize(faces.size());
    for (size_t f = 0; f < faces.size(); ++f) {
      const Tri& t = faces[f];
      area3_[k][f] = norm(cross(sub(frames[k][t[1]], frames[k][t[0]]), sub(frames[k][t[2]], frames[k][t[0]]))) / 2;
    }
  }
}

double StretchEnergy::face(size_t f, const Vec2& a, const Vec2& b, const Vec2& c) const {
  const Tri& t = faces_[f];
  const double A = ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])) / 2;
  if (A <= 1e-14) return 1e300;
  double e = 0;
  for (size_t k = 0; k < nf_; ++k) {
    const Vec3 &p1 = frames_[k][t[0]], &p2 = frames_[k][t[1]], &p3 = frames_[k][t[2]];
    double ss = 0, tt = 0;
    for (int d = 0; d < 3; ++d) {
      const double Ss = (p1[d] * (b[1] - c[1]) + p2[d] * (c[1] - a[1]) + p3[d] * (a[1] - b[1])) / (2 * A);
      const double St = (p1[d] * (c[0] - b[0]) + p2[d] * (a[0] - c[0]) + p3[d] * (b[0] - a[0])) / (2 * A);
      ss += Ss * Ss;
      tt += St * St;
    }
    e += area3_[k][f] * (ss + tt) / 2;
  }
  return e;
}

double StretchEnergy::ring(int v, const Vec2& q, const std::vector<Vec2>& uv) const {
  double e = 0;
  for (int f : vfaces_[v]) {
    const Tri& t = faces_[f];
    e += face(static_cast<size_t>(f), t[0] == v ? q : uv[t[0]], t[1] == v ? q : uv[t[1]], t[2] == v ? q : uv[t[2]]);
  }
  return e;
}

void minimize_stretch(const std::vector<Tri>& faces, const std::vector<std::vector<Vec3>>& frames,
                      const std::vector<char>& fixed, std::vector<Vec2>& uv, const StretchOptions& opt,
                      StretchReport* report) {
  const size_t nv = frames[0].size();
  const size_t nf = opt.all_frames ? frames.size() : 1;
  auto stretch = [&](const std::vector<Vec2>& q, std::vector<double>* vertex) {
    double total = 0;
    std::vector<double> vnum(nv, 0.0), vden(nv, 0.0), fs;
    for (size_t k = 0; k < nf; ++k) {
      total += l2_stretch(faces, frames[k], q, vertex ? &fs : nullptr);
      if (!vertex) continue;
      for (size_t f = 0; f < faces.size(); ++f) {
        const Tri& t = faces[f];
        const double area3 = norm(cross(sub(frames[k][t[1]], frames[k][t[0]]), sub(frames[k][t[2]], frames[k][t[0]]))) / 2;
        for (int v : t) {
          vnum[v] += area3 * fs[f] * fs[f];
          vden[v] += area3;
        }
      }
    }
    if (vertex) {
      vertex->assign(nv, 1.0);
      for (size_t v = 0; v < nv; ++v)
        if (vden[v] > 0) (*vertex)[v] = std::sqrt(vnum[v] / vden[v]);
    }
    return total / nf;
  };
  std::vector<double> scale;
  MeanValueCache cache;  // every reweighted solve has the same pattern
  mean_value_map(faces, frames[0], fixed, scale, uv, cache);
  std::vector<double> vs;
  double best = stretch(uv, &vs);
  StretchReport rep;
  rep.floater = best;
  std::vector<Vec2> best_uv = uv;
  scale.assign(nv, 1.0);
  for (int it = 0; it < opt.iterations; ++it) {
    for (size_t v = 0; v < nv; ++v) scale[v] *= std::max(vs[v], 1e-6);
    std::vector<Vec2> q = uv;
    mean_value_map(faces, frames[0], fixed, scale, q, cache);
    const double s = stretch(q, &vs);
    if (!(s < best * (1 - 1e-4))) break;
    best = s;
    best_uv = q;
    uv = q;
    rep.iterations = it + 1;
  }
  uv = best_uv;
  // Then Sander et al.'s local optimization: move one free vertex at a time along random lines,
  // keeping the 1-ring unflipped, to lower the L2 stretch of its faces. It removes what the
  // global reweighting leaves, such as slivers squeezed against the fixed boundary.
  const StretchEnergy energy(faces, frames, opt.all_frames);
  const std::vector<std::vector<int>>& vfaces = energy.vertex_faces();
  auto ring_energy = [&](int v, const Vec2& q) { return energy.ring(v, q, uv); };
  uint64_t rng = 0x9E3779B97F4A7C15ull;
  auto rnd = [&]() {
    rng ^= rng << 13; rng ^= rng >> 7; rng ^= rng << 17;
    return static_cast<double>(rng >> 11) / 9007199254740992.0;
  };
  for (int pass = 0; pass < opt.local_passes; ++pass) {
    for (size_t v = 0; v < nv; ++v) {
      if (fixed[v] || vfaces[v].empty()) continue;
      // Step scale: the mean length of the 1-ring's edges in the plane.
      double r = 0;
      int cnt = 0;
      for (int f : vfaces[v])
        for (int w : faces[f])
          if (w != static_cast<int>(v)) {
            r += std::hypot(uv[w][0] - uv[v][0], uv[w][1] - uv[v][1]);
            ++cnt;
          }
      r /= std::max(cnt, 1);
      double best_e = ring_energy(static_cast<int>(v), uv[v]);
      for (int tries = 0; tries < 2; ++tries) {
        const double th = 2 * 3.14159265358979323846 * rnd();
        const double dx = std::cos(th), dy = std::sin(th);
        for (double step = 0.5 * r; step > 0.01 * r; step *= 0.5)
          for (double sgn : {1.0, -1.0}) {
            const Vec2 q{uv[v][0] + sgn * step * dx, uv[v][1] + sgn * step * dy};
            const double e = ring_energy(static_cast<int>(v), q);
            if (e < best_e) { best_e = e; uv[v] = q; }
          }
      }
    }
  }
  double s = 0;
  for (size_t k = 0; k < nf; ++k) s += l2_stretch(faces, frames[k], uv);
  rep.final = s / nf;
  if (report) *report = rep;
}

}  // namespace gv
