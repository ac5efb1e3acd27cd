// gv host: from a cut mesh animation to geometry images (thesis sections 3.2.2, 6.1.1): boundary
// mapping to the square with cut-nodes on the coarsest level-of-detail grid, degeneracy splits
// replayed on every frame, stretch-minimizing interior parametrization, the stitch table, exact
// barycentric rasterization, and the inverse: a mesh from a geometry image (figure 6-4).
#pragma once

#include <string>
#include <vector>

#include "host/cut.hpp"
#include "host/frame.hpp"
#include "host/mesh.hpp"
#include "host/metric.hpp"
#include "host/param.hpp"

namespace gv {

struct GimOptions {
  int n = 257;
  int lod = 2;              // cut-nodes on multiples of 2^lod: 257 decimates to 129 and 65 crack-free
  int slide_rounds = 3;     // rounds of boundary vertices sliding along their segment (0: arc length)
  StretchOptions stretch;
};

// A new vertex on the edge (a, b) at fraction t from a; a, b index the extended vertex set.
struct Split {
  int a, b;
  double t;
};

struct Parametrization {
  int n = 0;
  size_t original_vertices = 0;
  std::vector<Split> splits;     // vertex original_vertices + k is splits[k]
  std::vector<Tri> faces;        // extended mesh
  std::set<Edge> cut;            // over the extended mesh
  CutMesh cm;                    // the extended mesh cut open
  std::vector<Vec2> uv;          // per cut vertex: (column, row) in [0, N-1]^2
  StitchTable stitch;
  StretchReport stretch;
  int corner_splits = 0, edge_splits = 0;
};

// Positions of the extended vertex set in every frame (splits replayed).
std::vector<std::vector<Vec3>> extended_positions(const MeshAnimation& m, const Parametrization& p);

Parametrization parametrize(const MeshAnimation& m, const std::set<Edge>& cut, const GimOptions& opt);

// Each original vertex's (column, row) in the plane: that of its first copy in the cut mesh (a vertex on
// the cut has several, all the same surface point).
std::vector<Vec2> original_uv(const Parametrization& p);

// For each grid sample: the cut face holding it and its barycentric coordinates.
struct Raster {
  int n = 0;
  std::vector<int> face;
  std::vector<std::array<double, 3>> bary;
  size_t outside = 0;  // samples found in no face (snapped to the nearest)
};
Raster rasterize(const Parametrization& p);

// Resamples every frame of `m` on the grid.
GeometryVideo resample(const MeshAnimation& m, const Parametrization& p, const Raster& r);

// The regular triangulation of an N x N grid, §14 (model/output.hpp), as Tri. Vertex (r, c) is
// r*N + c.
std::vector<Tri> grid_triangles(int n);
// A geometry image as a mesh: its samples on `grid`, the triangulation grid_triangles(f.n).
template <class T>
TriMesh grid_mesh(const Planes<T>& f, const std::vector<Tri>& grid);  // T: float or double

}  // namespace gv
