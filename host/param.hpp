// gv host: planar parametrization of a cut mesh: Floater's mean-value map with a fixed boundary
// (Floater 2003), the L2 geometric stretch of Sander, Snyder, Gortler and Hoppe (2001), and its
// minimization by iteratively reweighted mean-value maps (Yoshizawa, Belyaev and Seidel 2004),
// on one frame or averaged over frames (thesis section 3.1.2).
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "host/cut.hpp"
#include "host/mesh.hpp"

namespace gv {

using Vec2 = std::array<double, 2>;

// Solves for the free vertices (fixed[v] == 0) of `uv` with mean-value weights of `pos` (one
// position per cut vertex), each weight divided by scale[j] of its far vertex when scale is not
// empty. Throws if the system is singular.
void mean_value_map(const std::vector<Tri>& faces, const std::vector<Vec3>& pos, const std::vector<char>& fixed,
                    const std::vector<double>& scale, std::vector<Vec2>& uv);

// The sparse LU of mean-value systems of one pattern (the same faces and fixed vertices), for
// solving one mesh's frames in turn: the pattern's assembly and fill-reducing ordering are made on
// the first solve and reused, and later factorizations reuse the first one's pivot order. share()
// gives another cache of the same pattern (made already, and only read) for another thread.
struct MeanValueSolver;
struct MeanValueCache {
  MeanValueCache();
  ~MeanValueCache();
  MeanValueCache(MeanValueCache&&) noexcept;
  MeanValueCache(const MeanValueCache&) = delete;
  MeanValueCache& operator=(const MeanValueCache&) = delete;
  MeanValueCache share() const;
  std::unique_ptr<MeanValueSolver> solver;
};
// Makes the cache's pattern for these faces and fixed vertices unless it has it (no solve).
void mean_value_pattern(const std::vector<Tri>& faces, const std::vector<char>& fixed, MeanValueCache& cache);
void mean_value_map(const std::vector<Tri>& faces, const std::vector<Vec3>& pos, const std::vector<char>& fixed,
                    const std::vector<double>& scale, std::vector<Vec2>& uv, MeanValueCache& cache);

// Sander's normalized L2 stretch of the map uv -> pos (1 = no stretch); per-face stretch squared
// times 3-D area in `face` if given. Flipped or degenerate faces count as stretch 1e6.
double l2_stretch(const std::vector<Tri>& faces, const std::vector<Vec3>& pos, const std::vector<Vec2>& uv,
                  std::vector<double>* face_stretch = nullptr);

struct StretchOptions {
  int iterations = 12;       // reweighted mean-value solves (Yoshizawa et al.)
  int local_passes = 8;      // sweeps of per-vertex line searches (Sander et al.)
  bool all_frames = false;  // minimize the stretch averaged over frames (thesis' future work)
};
struct StretchReport {
  double floater = 0, final = 0;  // L2 stretch (reference frame, or frame average)
  int iterations = 0;
};

// The L2 stretch energy of single faces for local moves (Sander et al.): per face, the sum over the
// frames used of its 3-D area times its squared stretch; a flipped or degenerate face is 1e300.
class StretchEnergy {
 public:
  StretchEnergy(const std::vector<Tri>& faces, const std::vector<std::vector<Vec3>>& frames, bool all_frames);
  double face(size_t f, const Vec2& a, const Vec2& b, const Vec2& c) const;
  // The energy of v's faces with v at q and every other vertex at uv.
  double ring(int v, const Vec2& q, const std::vector<Vec2>& uv) const;
  const std::vector<std::vector<int>>& vertex_faces() const { return vfaces_; }

 private:
  const std::vector<Tri>& faces_;
  const std::vector<std::vector<Vec3>>& frames_;
  size_t nf_;
  std::vector<std::vector<int>> vfaces_;
  std::vector<std::vector<double>> area3_;
};

// Minimizes the L2 stretch starting from the mean-value map, keeping fixed vertices in place.
// `frames` are per-cut-vertex positions; the first is the reference frame.
void minimize_stretch(const std::vector<Tri>& faces, const std::vector<std::vector<Vec3>>& frames,
                      const std::vector<char>& fixed, std::vector<Vec2>& uv, const StretchOptions& opt,
                      StretchReport* report);

}  // namespace gv
