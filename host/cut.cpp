// gv host: global cut (see cut.hpp).
#include "host/cut.hpp"

#include "host/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <stdexcept>

#include "host/param.hpp"

namespace gv {

namespace {

std::map<Edge, std::vector<int>> edge_faces(const std::vector<Tri>& faces) {
  std::map<Edge, std::vector<int>> ef;
  for (size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) ef[edge_of(faces[f][k], faces[f][(k + 1) % 3])].push_back(static_cast<int>(f));
  return ef;
}

}  // namespace

Topology topology(const std::vector<Tri>& faces, size_t nv) {
  Topology t;
  const auto ef = edge_faces(faces);
  for (const auto& [e, f] : ef)
    if (f.size() == 1) t.boundary.insert(e);
  // Boundary loops: components of the boundary edge graph.
  std::map<int, std::vector<int>> adj;
  for (const Edge& e : t.boundary) {
    adj[e.first].push_back(e.second);
    adj[e.second].push_back(e.first);
  }
  std::set<int> seen;
  for (const auto& [v, _] : adj) {
    if (seen.count(v)) continue;
    ++t.boundary_loops;
    std::vector<int> st{v};
    seen.insert(v);
    while (!st.empty()) {
      const int x = st.back();
      st.pop_back();
      for (int y : adj[x])
        if (seen.insert(y).second) st.push_back(y);
    }
  }
  std::vector<char> used(nv, 0);
  for (const Tri& f : faces)
    for (int v : f) used[v] = 1;
  const int V = static_cast<int>(std::count(used.begin(), used.end(), 1));
  t.euler = V - static_cast<int>(ef.size()) + static_cast<int>(faces.size());
  t.genus = (2 - t.euler - t.boundary_loops) / 2;
  return t;
}

CutMesh cut_open(const std::vector<Tri>& faces, size_t nv, const std::set<Edge>& cut) {
  // Union corners around each vertex across edges that are shared by two faces and not cut.
  const size_t nc = faces.size() * 3;
  std::vector<int> parent(nc);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  // Directed half-edges a->b (face f, corner k is a) sorted by (a, b); a repeated one (a
  // non-manifold or inconsistently oriented edge) is found as its last copy.
  struct Half {
    int a, b, corner;
    bool operator<(const Half& o) const { return a != o.a ? a < o.a : b != o.b ? b < o.b : corner < o.corner; }
  };
  std::vector<Half> half;
  half.reserve(nc);
  for (size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) half.push_back({faces[f][k], faces[f][(k + 1) % 3], static_cast<int>(3 * f + k)});
  std::sort(half.begin(), half.end());
  auto twin = [&](int a, int b) {  // corner of the last half-edge a->b, or -1
    auto it = std::upper_bound(half.begin(), half.end(), Half{a, b, std::numeric_limits<int>::max()});
    return it != half.begin() && (it - 1)->a == a && (it - 1)->b == b ? (it - 1)->corner : -1;
  };
  for (size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = faces[f][k], b = faces[f][(k + 1) % 3];
      if (cut.count(edge_of(a, b))) continue;
      const int t = twin(b, a);
      if (t < 0) continue;
      // This face's corner at a joins the twin face's corner at a; same for b.
      const int tf = t / 3, tk = t % 3;  // twin corner is b in face tf
      const int corner_a_here = static_cast<int>(3 * f + k), corner_b_here = static_cast<int>(3 * f + (k + 1) % 3);
      const int corner_b_twin = 3 * tf + tk, corner_a_twin = 3 * tf + (tk + 1) % 3;
      parent[find(corner_a_here)] = find(corner_a_twin);
      parent[find(corner_b_here)] = find(corner_b_twin);
    }
  CutMesh cm;
  std::vector<int> rep_vertex(nc, -1);  // corner class -> cut vertex, numbered in corner order
  cm.faces.resize(faces.size());
  for (size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      int& v = rep_vertex[find(static_cast<int>(3 * f + k))];
      if (v < 0) {
        v = static_cast<int>(cm.orig.size());
        cm.orig.push_back(faces[f][k]);
      }
      cm.faces[f][k] = v;
    }
  (void)nv;
  // Boundary half-edges of the cut mesh: those without a twin.
  std::vector<std::pair<int, int>> chalf;
  chalf.reserve(nc);
  for (const Tri& t : cm.faces)
    for (int k = 0; k < 3; ++k) chalf.push_back({t[k], t[(k + 1) % 3]});
  std::sort(chalf.begin(), chalf.end());
  chalf.erase(std::unique(chalf.begin(), chalf.end()), chalf.end());
  const size_t ncv = cm.orig.size();
  std::vector<int> next(ncv, -1);
  size_t bcount = 0;
  int start = -1;
  for (const auto& h : chalf)
    if (!std::binary_search(chalf.begin(), chalf.end(), std::pair<int, int>{h.second, h.first})) {
      if (next[h.first] >= 0) return cm;  // a vertex with two outgoing boundary edges: not a disk
      next[h.first] = h.second;
      if (start < 0) start = h.first;  // the least such vertex
      ++bcount;
    }
  if (start < 0) return cm;
  int v = start;
  do {
    cm.loop.push_back(v);
    if (next[v] < 0) return cm;
    v = next[v];
  } while (v != start && cm.loop.size() <= bcount);
  // Euler characteristic V - E + F, each edge once: a boundary half-edge alone, the others in pairs.
  const long edges = static_cast<long>((chalf.size() + bcount) / 2);
  const long euler = static_cast<long>(ncv) - edges + static_cast<long>(cm.faces.size());
  cm.disk = v == start && cm.loop.size() == bcount && euler == 1;
  return cm;
}

std::set<Edge> initial_cut(const std::vector<Tri>& faces, size_t nv) {
  const auto ef = edge_faces(faces);
  std::set<Edge> cut;
  for (const auto& [e, _] : ef) cut.insert(e);
  // Dual spanning tree by breadth-first search from face 0: crossed edges leave the cut.
  std::vector<char> seen(faces.size(), 0);
  std::queue<int> q;
  q.push(0);
  seen[0] = 1;
  while (!q.empty()) {
    const int f = q.front();
    q.pop();
    for (int k = 0; k < 3; ++k) {
      const Edge e = edge_of(faces[f][k], faces[f][(k + 1) % 3]);
      for (int g : ef.at(e))
        if (!seen[g]) {
          seen[g] = 1;
          cut.erase(e);
          q.push(g);
        }
    }
  }
  // Prune dangling edges (a vertex of cut degree one) that are not boundary edges.
  std::vector<int> degree(nv, 0);
  for (const Edge& e : cut) { ++degree[e.first]; ++degree[e.second]; }
  std::vector<std::vector<int>> adj(nv);
  for (const Edge& e : cut) { adj[e.first].push_back(e.second); adj[e.second].push_back(e.first); }
  std::queue<int> leaves;
  for (size_t v = 0; v < nv; ++v)
    if (degree[v] == 1) leaves.push(static_cast<int>(v));
  while (!leaves.empty()) {
    const int v = leaves.front();
    leaves.pop();
    if (degree[v] != 1) continue;
    for (int w : adj[v]) {
      const Edge e = edge_of(v, w);
      if (!cut.count(e)) continue;
      if (ef.at(e).size() == 1) break;  // boundary edges stay
      cut.erase(e);
      --degree[v];
      if (--degree[w] == 1) leaves.push(w);
      break;
    }
  }
  if (cut.empty()) {
    // Closed genus 0: cut along two adjacent edges (Gu et al. 2002, section 3).
    const Tri& t = faces[0];
    cut.insert(edge_of(t[0], t[1]));
    cut.insert(edge_of(t[1], t[2]));
  }
  return cut;
}

std::vector<int> cut_nodes(const std::set<Edge>& cut, size_t nv) {
  std::vector<int> degree(nv, 0);
  std::vector<std::vector<int>> adj(nv);
  for (const Edge& e : cut) {
    ++degree[e.first];
    ++degree[e.second];
    adj[e.first].push_back(e.second);
    adj[e.second].push_back(e.first);
  }
  std::vector<char> node(nv, 0);
  for (size_t v = 0; v < nv; ++v)
    if (degree[v] != 0 && degree[v] != 2) node[v] = 1;
  // Cycles made only of degree-two vertices get one node each.
  std::vector<char> seen(nv, 0);
  for (size_t v = 0; v < nv; ++v) {
    if (degree[v] != 2 || seen[v] || node[v]) continue;
    std::vector<int> comp;
    std::vector<int> st{static_cast<int>(v)};
    seen[v] = 1;
    bool has_node = false;
    while (!st.empty()) {
      const int x = st.back();
      st.pop_back();
      comp.push_back(x);
      for (int y : adj[x]) {
        if (node[y]) has_node = true;
        if (!seen[y] && degree[y] == 2 && !node[y]) { seen[y] = 1; st.push_back(y); }
      }
    }
    if (!has_node) node[*std::min_element(comp.begin(), comp.end())] = 1;
  }
  std::vector<int> out;
  for (size_t v = 0; v < nv; ++v)
    if (node[v]) out.push_back(static_cast<int>(v));
  return out;
}

std::vector<double> mean_edge_length(const MeshAnimation& m, const std::vector<Edge>& edges) {
  std::vector<double> len(edges.size(), 0.0);
  for (const auto& p : m.positions)
    for (size_t i = 0; i < edges.size(); ++i) {
      const Vec3 &a = p[edges[i].first], &b = p[edges[i].second];
      len[i] += std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
    }
  for (double& l : len) l /= static_cast<double>(m.positions.size());
  return len;
}

namespace {

// Per-face stretch of a mean-value map of the cut mesh onto the unit circle (boundary by arc length
// in this frame), normalised by the frame's maximum; and the frame's L2 stretch.
double circle_stretch(const CutMesh& cm, const std::vector<Vec3>& frame, std::vector<double>& face, MeanValueCache& cache) {
  std::vector<Vec3> pos(cm.orig.size());
  for (size_t v = 0; v < pos.size(); ++v) pos[v] = frame[cm.orig[v]];
  std::vector<Vec2> uv(pos.size(), Vec2{0, 0});
  std::vector<char> fixed(pos.size(), 0);
  const size_t nb = cm.loop.size();
  std::vector<double> cum(nb + 1, 0.0);
  for (size_t i = 0; i < nb; ++i) {
    const Vec3 &a = pos[cm.loop[i]], &b = pos[cm.loop[(i + 1) % nb]];
    cum[i + 1] = cum[i] + std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
  }
  for (size_t i = 0; i < nb; ++i) {
    const double th = 2 * 3.14159265358979323846 * cum[i] / cum[nb];
    uv[cm.loop[i]] = {std::cos(th), std::sin(th)};
    fixed[cm.loop[i]] = 1;
  }
  mean_value_map(cm.faces, pos, fixed, {}, uv, cache);
  const double s = l2_stretch(cm.faces, pos, uv, &face);
  const double mx = *std::max_element(face.begin(), face.end());
  if (mx > 0)
    for (double& x : face) x /= mx;
  return s;
}

}  // namespace

std::set<Edge> global_cut(const MeshAnimation& m, const CutOptions& opt, CutReport* report,
                          const std::function<void(int)>& progress) {
  const size_t nv = m.vertex_count();
  std::set<Edge> cut = initial_cut(m.faces, nv);
  CutReport rep;
  // Frames used for the stretch average.
  std::vector<size_t> frames;
  const size_t F = m.frame_count();
  const size_t want = opt.frames > 0 ? std::min<size_t>(opt.frames, F) : F;
  for (size_t k = 0; k < want; ++k) frames.push_back(want == 1 ? 0 : k * (F - 1) / (want - 1));
  // Proxy mesh for shortest paths: frame-averaged edge lengths.
  const auto ef = edge_faces(m.faces);
  std::vector<Edge> edges;
  for (const auto& [e, _] : ef) edges.push_back(e);
  const std::vector<double> elen = mean_edge_length(m, edges);
  std::vector<std::vector<std::pair<int, double>>> adj(nv);
  for (size_t i = 0; i < edges.size(); ++i) {
    adj[edges[i].first].push_back({edges[i].second, elen[i]});
    adj[edges[i].second].push_back({edges[i].first, elen[i]});
  }
  auto evaluate = [&](const std::set<Edge>& c, std::vector<double>& face_avg) {
    const CutMesh cm = cut_open(m.faces, nv, c);
    if (!cm.disk) throw std::runtime_error(m.name + ": the cut does not open the mesh into a disk");
    face_avg.assign(m.faces.size(), 0.0);
    // Frames in fixed chunks (up to 8, of 12 frames or more: each chunk's first frame is factored
    // afresh, the rest reuse its pivot order), each summed in frame order and the chunks in chunk
    // order: the same sums on any number of threads.
    const size_t kChunks = std::clamp<size_t>(frames.size() / 12, 1, 8);
    const size_t kFramesPerChunk = (frames.size() + kChunks - 1) / kChunks;
    const size_t chunks = chunk_count(frames.size(), kFramesPerChunk);
    MeanValueCache pattern;  // one assembly and ordering for every frame of this cut
    std::vector<char> fixed(cm.orig.size(), 0);
    for (int v : cm.loop) fixed[v] = 1;
    mean_value_pattern(cm.faces, fixed, pattern);
    std::vector<std::vector<double>> acc(chunks, std::vector<double>(m.faces.size(), 0.0));
    std::vector<double> total(chunks, 0.0);
    for_chunks(frames.size(), kFramesPerChunk, [&](size_t c, size_t b, size_t e) {
      std::vector<double> face;
      MeanValueCache cache = pattern.share();
      for (size_t k = b; k < e; ++k) {
        total[c] += circle_stretch(cm, m.positions[frames[k]], face, cache);
        for (size_t f = 0; f < face.size(); ++f) acc[c][f] += face[f];
      }
    });
    double s = 0;
    for (size_t c = 0; c < chunks; ++c) {
      s += total[c];
      for (size_t f = 0; f < face_avg.size(); ++f) face_avg[f] += acc[c][f];
    }
    for (double& x : face_avg) x /= frames.size();
    return s / frames.size();
  };
  std::vector<double> face_avg;
  double best = evaluate(cut, face_avg);
  rep.stretch.push_back(best);
  std::set<Edge> best_cut = cut;
  int misses = 0;
  for (int it = 0; opt.augment && it < opt.max_iterations; ++it) {
    if (progress) progress(it);
    // The worst face with a vertex off the cut; that vertex starts the path.
    std::vector<char> on_cut(nv, 0);
    for (const Edge& e : cut) on_cut[e.first] = on_cut[e.second] = 1;
    int src = -1;
    double worst = -1;
    for (size_t f = 0; f < m.faces.size(); ++f) {
      if (face_avg[f] <= worst) continue;
      for (int v : m.faces[f])
        if (!on_cut[v]) { src = v; worst = face_avg[f]; break; }
    }
    if (src < 0) break;
    // Dijkstra from src to the nearest cut vertex.
    std::vector<double> dist(nv, 1e300);
    std::vector<int> prev(nv, -1);
    using QE = std::pair<double, int>;
    std::priority_queue<QE, std::vector<QE>, std::greater<QE>> pq;
    dist[src] = 0;
    pq.push({0, src});
    int hit = -1;
    while (!pq.empty()) {
      const auto [d, x] = pq.top();
      pq.pop();
      if (d > dist[x]) continue;
      if (on_cut[x]) { hit = x; break; }
      for (const auto& [y, w] : adj[x])
        if (d + w < dist[y]) { dist[y] = d + w; prev[y] = x; pq.push({dist[y], y}); }
    }
    if (hit < 0) break;
    std::set<Edge> trial = cut;
    for (int x = hit; prev[x] >= 0; x = prev[x]) trial.insert(edge_of(x, prev[x]));
    std::vector<double> trial_face;
    const double s = evaluate(trial, trial_face);
    // Keep extending through up to `patience` steps that do not lower the stretch, but return
    // the best cut seen.
    cut.swap(trial);
    face_avg.swap(trial_face);
    if (s < best) {
      best = s;
      best_cut = cut;
      rep.stretch.push_back(best);
      rep.iterations = it + 1;
      misses = 0;
    } else if (++misses > opt.patience) {
      break;
    }
  }
  cut = best_cut;
  rep.cut_edges = cut.size();
  if (report) *report = rep;
  return cut;
}

}  // namespace gv
