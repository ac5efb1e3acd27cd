// gv host: the global cut that opens a mesh animation into a disk (thesis section 4.1.2,
// algorithm 6.1.1; Gu, Gortler and Hoppe, "Geometry Images", 2002): the initial cut graph for any
// genus and open boundaries, cutting along it, and the greedy stretch-driven augmentation over all
// frames.
#pragma once

#include <functional>
#include <set>
#include <utility>
#include <vector>

#include "host/mesh.hpp"

namespace gv {

using Edge = std::pair<int, int>;  // (min, max) vertex indices
inline Edge edge_of(int a, int b) { return a < b ? Edge{a, b} : Edge{b, a}; }

struct Topology {
  std::set<Edge> boundary;       // edges with one face
  int genus = 0;
  int boundary_loops = 0;
  int euler = 0;
};
Topology topology(const std::vector<Tri>& faces, size_t nv);

// The mesh cut open along `cut` (which must include every boundary edge): each face corner gets
// the copy of its vertex for its wedge. Faces keep their order.
struct CutMesh {
  std::vector<int> orig;      // cut vertex -> original vertex
  std::vector<Tri> faces;     // over cut vertices
  std::vector<int> loop;      // boundary loop (cut vertices), following boundary half-edges
  bool disk = false;          // one boundary loop, Euler characteristic 1
};
CutMesh cut_open(const std::vector<Tri>& faces, size_t nv, const std::set<Edge>& cut);

// Initial cut graph: the edges no dual-spanning-tree edge crosses, with dangling trees pruned;
// boundary edges always stay. For a closed genus-0 mesh, two adjacent edges.
std::set<Edge> initial_cut(const std::vector<Tri>& faces, size_t nv);

// Vertices of the cut graph with degree other than two, plus one vertex on each cycle of degree-two
// vertices (so every cut path runs between two cut-nodes).
std::vector<int> cut_nodes(const std::set<Edge>& cut, size_t nv);

struct CutOptions {
  int max_iterations = 40;
  int frames = 0;        // frames used for the stretch average: 0 = all, else evenly spaced
  int patience = 0;      // further paths tried after one that does not lower the stretch
  bool augment = true;
};
struct CutReport {
  int iterations = 0;
  std::vector<double> stretch;  // frame-averaged L2 stretch after each accepted step (first: initial)
  size_t cut_edges = 0;
};
// The global cut: initial cut, then greedy augmentation while the frame-averaged L2 stretch of a
// Floater (mean-value) parametrization onto a circle decreases.
std::set<Edge> global_cut(const MeshAnimation& m, const CutOptions& opt, CutReport* report,
                          const std::function<void(int)>& progress = {});

// Frame-averaged edge lengths of the original mesh (proxy metric of the thesis).
std::vector<double> mean_edge_length(const MeshAnimation& m, const std::vector<Edge>& edges);

}  // namespace gv
