// gv host: boundary mapping, parametrization, stitch table and rasterization (see gim.hpp).
#include "host/gim.hpp"

#include "host/parallel.hpp"

#include "model/output.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace gv {

namespace {

inline double dist3(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

Vec2 perimeter_point(int n, double q) {
  const double e = n - 1;
  if (q < e) return {q, 0};
  if (q < 2 * e) return {e, q - e};
  if (q < 3 * e) return {e - (q - 2 * e), e};
  return {0, e - (q - 3 * e)};
}

// Splits edge (a, b) of the extended mesh at fraction t: new vertex, faces, cut edges.
int split_edge(Parametrization& p, int a, int b, double t) {
  const int v = static_cast<int>(p.original_vertices + p.splits.size());
  p.splits.push_back({a, b, t});
  std::vector<Tri> out;
  out.reserve(p.faces.size() + 2);
  for (const Tri& f : p.faces) {
    int k = -1;
    for (int c = 0; c < 3; ++c)
      if ((f[c] == a && f[(c + 1) % 3] == b) || (f[c] == b && f[(c + 1) % 3] == a)) k = c;
    if (k < 0) { out.push_back(f); continue; }
    const int x = f[k], y = f[(k + 1) % 3], z = f[(k + 2) % 3];
    out.push_back({x, v, z});
    out.push_back({v, y, z});
  }
  p.faces.swap(out);
  if (p.cut.erase(edge_of(a, b))) {
    p.cut.insert(edge_of(a, v));
    p.cut.insert(edge_of(v, b));
  }
  return v;
}

}  // namespace

std::vector<std::vector<Vec3>> extended_positions(const MeshAnimation& m, const Parametrization& p) {
  std::vector<std::vector<Vec3>> out(m.frame_count());
  for (size_t f = 0; f < m.frame_count(); ++f) {
    out[f] = m.positions[f];
    for (const Split& s : p.splits) {
      const Vec3 &a = out[f][s.a], &b = out[f][s.b];
      out[f].push_back({a[0] + s.t * (b[0] - a[0]), a[1] + s.t * (b[1] - a[1]), a[2] + s.t * (b[2] - a[2])});
    }
  }
  return out;
}

Parametrization parametrize(const MeshAnimation& m, const std::set<Edge>& cut, const GimOptions& opt) {
  const int n = opt.n;
  const int G = 1 << opt.lod;
  if ((n - 1) % G != 0) throw std::runtime_error("--size " + std::to_string(n) + " is not a multiple of 2^" + std::to_string(opt.lod) + " plus one");
  const int E = n - 1;
  const long Q = 4L * E;  // perimeter in grid units
  const long U = Q / G;   // perimeter in allocation units
  Parametrization p;
  p.n = n;
  p.original_vertices = m.vertex_count();
  p.faces = m.faces;
  p.cut = cut;
  // Orientation: the boundary must run counter-clockwise in (column, row) so that faces map with
  // positive area; for a mesh oriented the other way, reverse every face (the image mirrors).
  {
    const CutMesh c0 = cut_open(p.faces, p.original_vertices, p.cut);
    if (!c0.disk) throw std::runtime_error(m.name + ": the cut does not open the mesh into a disk");
    std::vector<Vec2> uv(c0.orig.size(), Vec2{0, 0});
    std::vector<char> fixed(c0.orig.size(), 0);
    std::vector<Vec3> cp(c0.orig.size());
    for (size_t v = 0; v < cp.size(); ++v) cp[v] = m.positions[0][c0.orig[v]];
    for (size_t k = 0; k < c0.loop.size(); ++k) {
      const double th = 2 * 3.14159265358979323846 * k / c0.loop.size();
      uv[c0.loop[k]] = {std::cos(th), std::sin(th)};
      fixed[c0.loop[k]] = 1;
    }
    mean_value_map(c0.faces, cp, fixed, {}, uv);
    double area = 0;
    for (const Tri& t : c0.faces)
      area += (uv[t[1]][0] - uv[t[0]][0]) * (uv[t[2]][1] - uv[t[0]][1]) - (uv[t[2]][0] - uv[t[0]][0]) * (uv[t[1]][1] - uv[t[0]][1]);
    if (area < 0)
      for (Tri& t : p.faces) std::swap(t[1], t[2]);
  }
  std::vector<std::vector<Vec3>> pos = extended_positions(m, p);

  // Segment lengths do not change with splits (new vertices lie on the edges), so the allocation
  // is computed once, on the first pass, and reused.
  std::map<std::vector<int>, long> alloc_units;  // canonical segment -> units
  long offset = -1;
  std::vector<double> perim;  // per loop occurrence
  for (int pass = 0; pass < 256; ++pass) {
    const size_t nv = p.original_vertices + p.splits.size();
    p.cm = cut_open(p.faces, nv, p.cut);
    if (!p.cm.disk) throw std::runtime_error(m.name + ": the cut does not open the mesh into a disk");
    std::vector<int> nodes = cut_nodes(p.cut, nv);
    std::vector<char> is_node(nv, 0);
    for (int v : nodes) is_node[v] = 1;
    std::vector<int> loop = p.cm.loop;
    const size_t L = loop.size();
    size_t first = L;
    for (size_t i = 0; i < L; ++i)
      if (is_node[p.cm.orig[loop[i]]]) { first = i; break; }
    if (first == L) throw std::runtime_error(m.name + ": cut boundary without a cut-node");
    std::rotate(loop.begin(), loop.begin() + static_cast<long>(first), loop.end());
    // Segments between node occurrences; canonical key = the lexicographically smaller of the
    // original-vertex sequence and its reverse, so both copies of a cut path share it.
    struct Seg { size_t begin, end; std::vector<int> key; double len; int mult; long units; };
    std::vector<Seg> segs;
    for (size_t i = 0; i < L;) {
      size_t j = i + 1;
      while (j < L && !is_node[p.cm.orig[loop[j]]]) ++j;
      Seg s{i, j, {}, 0, 1, 0};
      // Vertices added by splits are left out of the key, so it survives them.
      std::vector<int> seq;
      for (size_t k = i; k <= j; ++k) {
        const int o = p.cm.orig[loop[k % L]];
        if (static_cast<size_t>(o) < p.original_vertices) seq.push_back(o);
      }
      std::vector<int> rev(seq.rbegin(), seq.rend());
      s.key = std::min(seq, rev);
      for (size_t k = i; k < j; ++k) {
        double l = 0;
        for (const auto& fr : pos) l += dist3(fr[p.cm.orig[loop[k]]], fr[p.cm.orig[loop[(k + 1) % L]]]);
        s.len += l / pos.size();
      }
      segs.push_back(s);
      i = j;
    }
    std::map<std::vector<int>, int> mult;
    for (const Seg& s : segs) ++mult[s.key];
    for (Seg& s : segs) s.mult = mult[s.key];
    if (alloc_units.empty()) {
      // Units in proportion to length, at least one per segment, twins equal.
      std::map<std::vector<int>, std::pair<double, int>> cls;  // key -> (len, mult)
      for (const Seg& s : segs) cls[s.key] = {s.len, s.mult};
      double total = 0;
      long count = 0;
      for (const auto& [k, v] : cls) { total += v.first * v.second; count += v.second; }
      if (count > U) throw std::runtime_error(m.name + ": the cut has " + std::to_string(count) + " boundary segments, more than a " + std::to_string(n) + " grid can place on its coarse perimeter (" + std::to_string(U) + "); use a larger --size");
      std::map<std::vector<int>, double> ideal;
      long used = 0;
      for (const auto& [k, v] : cls) {
        ideal[k] = total > 0 ? U * v.first / total : 1.0;
        alloc_units[k] = std::max(1L, static_cast<long>(std::floor(ideal[k])));
        used += alloc_units[k] * v.second;
      }
      auto pick = [&](bool add, long need_mult) {
        const std::vector<int>* best = nullptr;
        double score = 0;
        for (const auto& [k, v] : cls) {
          if (need_mult && v.second != need_mult) continue;
          if (!add && alloc_units[k] <= 1) continue;
          const double sc = add ? ideal[k] - alloc_units[k] : alloc_units[k] - ideal[k];
          if (!best || sc > score) { best = &k; score = sc; }
        }
        return best;
      };
      while (used != U) {
        const long gap = U - used;
        const std::vector<int>* k = nullptr;
        if (gap > 0) {
          k = pick(true, gap == 1 ? 1 : 0);
          if (!k) k = pick(true, 0);
          if (cls[*k].second > gap) { k = pick(false, 1); if (!k) throw std::runtime_error(m.name + ": cannot balance the perimeter"); alloc_units[*k] -= 1; used -= 1; continue; }
          alloc_units[*k] += 1;
          used += cls[*k].second;
        } else {
          k = pick(false, -gap == 1 ? 1 : 0);
          if (!k) k = pick(false, 0);
          if (!k) throw std::runtime_error(m.name + ": cannot balance the perimeter");
          alloc_units[*k] -= 1;
          used -= cls[*k].second;
        }
      }
    }
    // Raw positions (grid units) of the node occurrences, then the offset that puts perimeter 0
    // on a coarse grid point near the middle of the longest segment.
    std::vector<long> seg_start(segs.size());
    long acc = 0;
    size_t longest = 0;
    for (size_t s = 0; s < segs.size(); ++s) {
      segs[s].units = alloc_units.at(segs[s].key);
      seg_start[s] = acc;
      acc += segs[s].units * G;
      if (segs[s].len > segs[longest].len) longest = s;
    }
    if (acc != Q) throw std::runtime_error("internal: perimeter allocation does not close");
    if (offset < 0) offset = seg_start[longest] + (segs[longest].units / 2) * G;
    perim.assign(L, 0.0);
    for (size_t s = 0; s < segs.size(); ++s) {
      const Seg& sg = segs[s];
      double cum = 0;
      for (size_t k = sg.begin; k < sg.end; ++k) {
        const double frac = sg.len > 0 ? cum / sg.len : static_cast<double>(k - sg.begin) / (sg.end - sg.begin);
        double q = seg_start[s] + frac * sg.units * G - offset;
        q = std::fmod(q + 2.0 * Q, static_cast<double>(Q));
        perim[k] = q;
        double l = 0;
        for (const auto& fr : pos) l += dist3(fr[p.cm.orig[loop[k]]], fr[p.cm.orig[loop[(k + 1) % L]]]);
        cum += l / pos.size();
      }
    }
    // Node occurrences sit exactly on coarse grid points.
    for (size_t s = 0; s < segs.size(); ++s)
      perim[segs[s].begin] = static_cast<double>(((seg_start[s] - offset) % Q + Q) % Q);
    // Corners: each must be a vertex; split the boundary edge that spans one.
    bool changed = false;
    for (int c = 0; c < 4 && !changed; ++c) {
      const double corner = static_cast<double>(c) * E;
      for (size_t k = 0; k < L; ++k) {
        const double a = perim[k];
        double b = perim[(k + 1) % L];
        if (b <= a) b += Q;  // the edge that wraps past position 0
        double cc = corner;
        if (cc < a - 1e-9) cc += Q;
        if (std::fabs(cc - a) < 1e-7 || std::fabs(cc - b) < 1e-7) break;  // already a vertex
        if (cc > a && cc < b) {
          const double t = (cc - a) / (b - a);
          split_edge(p, p.cm.orig[loop[k]], p.cm.orig[loop[(k + 1) % L]], t);
          ++p.corner_splits;
          changed = true;
          break;
        }
      }
    }
    if (!changed) {
      // Interior edges with both ends on the boundary would be squashed onto the border.
      std::vector<char> on_b(p.cm.orig.size(), 0);
      for (int v : loop) on_b[v] = 1;
      std::set<std::pair<int, int>> bhalf;
      for (size_t k = 0; k < L; ++k) bhalf.insert({loop[k], loop[(k + 1) % L]});
      std::set<Edge> squashed;  // in original-vertex terms
      for (const Tri& f : p.cm.faces)
        for (int c = 0; c < 3; ++c) {
          const int x = f[c], y = f[(c + 1) % 3];
          if (on_b[x] && on_b[y] && !bhalf.count({x, y}) && !bhalf.count({y, x}))
            squashed.insert(edge_of(p.cm.orig[x], p.cm.orig[y]));
        }
      for (const Edge& e : squashed) {
        split_edge(p, e.first, e.second, 0.5);
        ++p.edge_splits;
        changed = true;
      }
    }
    if (changed) {
      pos = extended_positions(m, p);
      continue;
    }
    // Fixed boundary on the square, free interior.
    std::vector<char> fixed(p.cm.orig.size(), 0);
    p.uv.assign(p.cm.orig.size(), Vec2{0, 0});
    for (size_t k = 0; k < L; ++k) {
      p.uv[loop[k]] = perimeter_point(n, perim[k]);
      fixed[loop[k]] = 1;
    }
    std::vector<std::vector<Vec3>> cut_frames;
    const size_t nf = opt.stretch.all_frames ? pos.size() : 1;
    for (size_t f = 0; f < nf; ++f) {
      std::vector<Vec3> cp(p.cm.orig.size());
      for (size_t v = 0; v < cp.size(); ++v) cp[v] = pos[f][p.cm.orig[v]];
      cut_frames.push_back(std::move(cp));
    }
    minimize_stretch(p.cm.faces, cut_frames, fixed, p.uv, opt.stretch, &p.stretch);
    // Boundary vertices slide along their segment (cut-nodes and corners stay), the two copies of
    // a cut path mirrored so that the stitch's complementary pairs stay one surface point: the
    // fans at cut-path ends, squeezed against the border by arc-length placement, open up. Each
    // round is kept only if it lowers the stretch.
    for (int round = 0; round < opt.slide_rounds; ++round) {
      const StretchEnergy energy(p.cm.faces, cut_frames, opt.stretch.all_frames);
      std::vector<long> twin(L, -1);  // loop index of the other copy
      std::vector<double> mirror(L, 0);  // q + q_twin, mod Q
      std::map<std::vector<int>, std::vector<size_t>> pairs;
      for (size_t si = 0; si < segs.size(); ++si)
        if (segs[si].mult == 2) pairs[segs[si].key].push_back(si);
      for (const auto& [k, pr] : pairs) {
        const Seg &A = segs[pr[0]], &B = segs[pr[1]];
        const double sum = perim[A.begin] + perim[B.end % L];
        for (size_t i = 1; A.begin + i < A.end; ++i) {
          const size_t ka = A.begin + i, kb = (B.end + L - i) % L;
          twin[ka] = static_cast<long>(kb);
          twin[kb] = static_cast<long>(ka);
          mirror[ka] = mirror[kb] = sum;
        }
      }
      std::vector<char> is_start(L, 0);
      for (const Seg& sg : segs) is_start[sg.begin] = 1;
      auto corner = [&](double q) {
        for (int c = 0; c < 4; ++c)
          if (std::fabs(q - c * static_cast<double>(E)) < 1e-6) return true;
        return false;
      };
      std::vector<Vec2> uv = p.uv;
      std::vector<double> pq = perim;
      auto wrap = [&](double q) { return std::fmod(q + 2.0 * Q, static_cast<double>(Q)); };
      for (int pass = 0; pass < 6; ++pass)
        for (size_t k = 0; k < L; ++k) {
          if (is_start[k] || corner(pq[k]) || (twin[k] >= 0 && static_cast<size_t>(twin[k]) < k)) continue;
          const size_t kp = (k + L - 1) % L, kn = (k + 1) % L;
          double lo = pq[kp], hi = pq[kn], q0 = pq[k];
          if (lo > q0) lo -= Q;
          if (hi < q0) hi += Q;
          const long t = twin[k];
          if (t >= 0 && corner(pq[t])) continue;  // a corner's twin stays with it
          double tlo = 0, thi = 0;  // the twin's neighbours bound q too, mirrored
          if (t >= 0) {
            const size_t tp = (static_cast<size_t>(t) + L - 1) % L, tn = (static_cast<size_t>(t) + 1) % L;
            const double qt = pq[t];
            double a = pq[tp], b = pq[tn];
            if (a > qt) a -= Q;
            if (b < qt) b += Q;
            // q_twin = mirror - q: q_twin in (a, b) <=> q in (mirror - b, mirror - a), near q0.
            tlo = q0 + (qt - b);
            thi = q0 + (qt - a);
            lo = std::max(lo, tlo);
            hi = std::min(hi, thi);
          }
          auto place = [&](double q) {
            Vec2 a = perimeter_point(n, wrap(q)), b{};
            double e = energy.ring(loop[k], a, uv);
            if (t >= 0) {
              b = perimeter_point(n, wrap(mirror[k] - q));
              e += energy.ring(loop[t], b, uv);
            }
            return e;
          };
          double best_q = q0, best_e = place(q0);
          const double span = hi - lo;
          for (double step = 0.25 * span; step > 0.002 * span; step *= 0.5)
            for (double sg : {1.0, -1.0}) {
              const double q = best_q + sg * step;
              if (q <= lo + 0.01 * span || q >= hi - 0.01 * span) continue;
              const double e = place(q);
              if (e < best_e) { best_e = e; best_q = q; }
            }
          if (best_q != q0) {
            pq[k] = wrap(best_q);
            uv[loop[k]] = perimeter_point(n, pq[k]);
            if (t >= 0) {
              pq[t] = wrap(mirror[k] - best_q);
              uv[loop[t]] = perimeter_point(n, pq[t]);
            }
          }
        }
      // The interior again, for the new boundary.
      std::vector<Vec2> trial = uv;
      StretchReport rep;
      minimize_stretch(p.cm.faces, cut_frames, fixed, trial, opt.stretch, &rep);
      if (!(rep.final < p.stretch.final)) break;
      p.uv = trial;
      perim = pq;
      rep.floater = p.stretch.floater;
      p.stretch = rep;
    }
    // Stitch table: cut-node groups and complementary-pair runs.
    std::map<int, std::vector<uint16_t>> node_pos;
    for (size_t s = 0; s < segs.size(); ++s)
      node_pos[p.cm.orig[loop[segs[s].begin]]].push_back(static_cast<uint16_t>(std::lround(perim[segs[s].begin])));
    for (auto& [v, q] : node_pos)
      if (q.size() >= 2) {
        if (q.size() > 16) throw std::runtime_error(m.name + ": a cut-node joins more than 16 boundary copies");
        std::sort(q.begin(), q.end());
        p.stitch.groups.push_back(q);
      }
    std::map<std::vector<int>, std::vector<size_t>> twins;
    for (size_t s = 0; s < segs.size(); ++s)
      if (segs[s].mult == 2) twins[segs[s].key].push_back(s);
    for (const auto& [k, pair] : twins) {
      const size_t A = pair[0], B = pair[1];
      const long pa = std::lround(perim[segs[A].begin]);
      const long pbend = std::lround(perim[segs[B].end % L]);
      const long len = segs[A].units * G - 1;
      if (len < 1) continue;
      p.stitch.runs.push_back({static_cast<uint16_t>((pa + 1) % Q), static_cast<uint16_t>((pbend - 1 + Q) % Q),
                               static_cast<uint16_t>(len), 0});
    }
    return p;
  }
  throw std::runtime_error(m.name + ": too many degeneracy splits");
}

Raster rasterize(const Parametrization& p) {
  const int n = p.n;
  Raster r;
  r.n = n;
  r.face.assign(static_cast<size_t>(n) * n, -1);
  r.bary.assign(static_cast<size_t>(n) * n, {0, 0, 0});
  std::vector<double> best(static_cast<size_t>(n) * n, -1e300);
  for (size_t f = 0; f < p.cm.faces.size(); ++f) {
    const Tri& t = p.cm.faces[f];
    const Vec2 &a = p.uv[t[0]], &b = p.uv[t[1]], &c = p.uv[t[2]];
    const double det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
    if (std::fabs(det) < 1e-300) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a[0], b[0], c[0]}) - 1e-6)));
    const int x1 = std::min(n - 1, static_cast<int>(std::ceil(std::max({a[0], b[0], c[0]}) + 1e-6)));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a[1], b[1], c[1]}) - 1e-6)));
    const int y1 = std::min(n - 1, static_cast<int>(std::ceil(std::max({a[1], b[1], c[1]}) + 1e-6)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double l1 = ((b[0] - x) * (c[1] - y) - (c[0] - x) * (b[1] - y)) / det;
        const double l2 = ((c[0] - x) * (a[1] - y) - (a[0] - x) * (c[1] - y)) / det;
        const double l3 = 1 - l1 - l2;
        const double worst = std::min({l1, l2, l3});
        const size_t i = static_cast<size_t>(y) * n + x;
        if (worst > best[i]) {
          best[i] = worst;
          r.face[i] = static_cast<int>(f);
          r.bary[i] = {l1, l2, l3};
        }
      }
  }
  for (size_t i = 0; i < best.size(); ++i) {
    if (best[i] < -1e-6) ++r.outside;
    if (r.face[i] < 0) throw std::runtime_error("rasterization: a grid sample lies in no face");
    // Clamp tiny negative coordinates from rounding onto the face.
    auto& b = r.bary[i];
    double s = 0;
    for (double& x : b) { x = std::max(0.0, x); s += x; }
    for (double& x : b) x /= s;
  }
  return r;
}

GeometryVideo resample(const MeshAnimation& m, const Parametrization& p, const Raster& r) {
  const std::vector<std::vector<Vec3>> pos = extended_positions(m, p);
  GeometryVideo v;
  v.name = m.name;
  v.n = p.n;
  v.stitch = p.stitch;
  const size_t area = static_cast<size_t>(p.n) * p.n;
  v.frames.resize(pos.size());
  for_chunks(pos.size(), 1, [&](size_t f, size_t, size_t) {  // the frames at once on the pool
    const auto& fr = pos[f];
    GeometryImage& img = v.frames[f];
    img.n = p.n;
    for (auto& c : img.c) c.resize(area);
    for (size_t i = 0; i < area; ++i) {
      const Tri& t = p.cm.faces[r.face[i]];
      for (int c = 0; c < 3; ++c) {
        double x = 0;
        for (int k = 0; k < 3; ++k) x += r.bary[i][k] * fr[p.cm.orig[t[k]]][c];
        img.c[c][i] = static_cast<float>(x);
      }
    }
  });
  return v;
}

std::vector<Tri> grid_triangles(int n) {
  std::vector<uint32_t> v(3 * grid_triangle_count(n));
  gv::grid_triangles(n, v.data());
  std::vector<Tri> t(grid_triangle_count(n));
  for (size_t k = 0; k < t.size(); ++k)
    t[k] = {static_cast<int>(v[3 * k]), static_cast<int>(v[3 * k + 1]), static_cast<int>(v[3 * k + 2])};
  return t;
}

template <class T>
TriMesh grid_mesh(const Planes<T>& f, const std::vector<Tri>& grid) {
  TriMesh m;
  m.f = grid;
  m.v.resize(static_cast<size_t>(f.n) * f.n);
  for (size_t i = 0; i < m.v.size(); ++i) m.v[i] = {f.c[0][i], f.c[1][i], f.c[2][i]};
  return m;
}
template TriMesh grid_mesh(const GeometryImage& f, const std::vector<Tri>& grid);
template TriMesh grid_mesh(const FloatImage& f, const std::vector<Tri>& grid);

std::vector<Vec2> original_uv(const Parametrization& p) {
  std::vector<Vec2> uv(p.original_vertices);
  std::vector<char> seen(p.original_vertices, 0);
  for (size_t i = 0; i < p.cm.orig.size(); ++i) {
    const int o = p.cm.orig[i];
    if (o < 0 || static_cast<size_t>(o) >= p.original_vertices || seen[o]) continue;
    seen[o] = 1;
    uv[o] = p.uv[i];
  }
  for (size_t o = 0; o < seen.size(); ++o)
    if (!seen[o]) throw std::runtime_error("parametrization: original vertex " + std::to_string(o + 1) + " has no place in the plane");
  return uv;
}

}  // namespace gv
