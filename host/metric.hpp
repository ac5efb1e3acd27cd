// gv host: the thesis' shape distance (section 7.1): symmetric RMS point-to-surface distance,
// sampled densely and uniformly by area, normalised by the first frame's bounding-box diagonal;
// Hausdorff distance; and, for meshes that share connectivity, vertex RMS and the KG error
// (Karni and Gotsman 2004).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "host/mesh.hpp"

namespace gv {

struct TriMesh {
  std::vector<Vec3> v;
  std::vector<Tri> f;
};

// Axis-aligned bounding-box tree over a mesh's triangles, for closest-point queries.
class Bvh {
 public:
  explicit Bvh(const TriMesh& m);
  ~Bvh();
  Bvh(Bvh&&) noexcept;
  // Squared distance from p to the surface.
  double distance_sq(const Vec3& p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct SurfaceDistance {
  double rms_ab = 0, rms_ba = 0;  // RMS of distances from samples of a to b, and of b to a
  double max_ab = 0, max_ba = 0;
  double rms() const { return rms_ab > rms_ba ? rms_ab : rms_ba; }
  double hausdorff() const { return max_ab > max_ba ? max_ab : max_ba; }
};

// `samples` points per direction, spread over the surface in proportion to area (stratified:
// each triangle gets its share, placed by a fixed-seed generator, so results are repeatable).
// The Hausdorff figure is the largest sampled distance: a lower bound that converges with samples.
SurfaceDistance surface_distance(const TriMesh& a, const TriMesh& b, int samples = 40000, uint64_t seed = 1);

double bbox_diagonal(const std::vector<Vec3>& v);
// The scale of the error measures (x 1e-4 of the first frame's bounding-box diagonal): throws,
// naming `name`, where that frame's vertices are all at one point.
double measure_diagonal(const std::vector<Vec3>& first_frame, const std::string& name);

}  // namespace gv
