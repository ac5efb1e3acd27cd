// gv host: the encoder of the original-connectivity layer (docs/bitstream.md §17). Given a coded
// geometry video, it adds the mesh header (the original faces, each vertex's place in the plane)
// and, after every frame, the vertex packet that takes each original vertex from the decoded
// frame back to its own position, at steps chosen so the layer fills its byte budget.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "host/encoder.hpp"
#include "host/mesh.hpp"
#include "host/param.hpp"

namespace gv {

struct VertexLayerConfig {
  uint64_t budget = 0;          // bytes for the mesh header and every vertex packet
  // Places in 2^-uv_frac sample; -1: by the grid, (n - 1) 2^U near 1024 within U = 2..4 (33 and
  // 65: 4, 129: 3, 257 and 513: 2). Measured with gv eval, one B-frame and the share fixed:
  // horse-gallop at 2 bpvf on 257x257, L2 3.13 at U = 4, 2.91 at 2, 2.93 at 1 (the mesh header
  // shrinks by two bits a coordinate); cowheavy at 4 bpvf on 513x513, 5.209 at 4, 5.177 at 2.
  int uv_frac = -1;
  // Tried in pairs at the budget, the pair with the least probe L2 kept. The tangential step over
  // the normal step (the L2 distance weighs the normal): on cowheavy (gv eval's L2) at 4 bpvf on
  // 257x257 4.5 gives 5.33 against 3.3's 5.41 (2.5: 5.60, 6: 5.42); at 8 bpvf on 33x33, 1.68
  // against 1.55. The rounding, q = floor(|x| + rounding) towards the prediction (0.5: nearest):
  // at 4 bpvf on 257x257, 0.25 gives 5.41 against 0.4's 5.62 (0.2 and 0.3 as 0.25); at 8 bpvf on
  // 33x33, 1.63 against 1.55. A wider dead zone pays where the layer is sparse.
  std::vector<double> tangent_ratios = {3.3, 4.5};
  std::vector<double> roundings = {0.25, 0.4};
  // A B-frame's dead zone is wider by this (its rounding is rounding - b_widen, q = the prediction
  // while |x| < 1 - rounding + b_widen): no layer predicts from a B-frame's, so its bytes do more
  // in the references'. gv eval on cowheavy at 3 bpvf (513x513, share 0.34, the same rate): L2
  // 7.65 at 0, 7.47 at 0.15, 7.39 at 0.25, 7.30 at 0.5, 7.29 at 0.75, 7.33 at 1.25, 7.44 at 5.25
  // (a B-frame's layer its reference's), 8.10 at -0.15; horse-gallop at 4 bpvf (65x65, 0.68)
  // 0.730 -> 0.726 at 0.75. A B-frame's packet keeps its references' steps: with the images
  // fitted, steps of 0.8, 1.3 and 1.6 times them measured further (cowheavy at 3 bpvf on 513x513,
  // share 0.35: 6.96, 7.40, 7.98 against 6.86; horse-gallop at 4 bpvf on 65x65, 0.68: 0.715,
  // 0.780, 0.838 against 0.652).
  double b_widen = 0.75;
  // The probe (0 frames: none; the first pair is kept): the L2 distance of the
  // decoded original meshes on this many frames spread over the sequence, at probe_samples per
  // direction (gv eval's measure, at fewer samples).
  int probe_frames = 24, probe_samples = 4000;
};

struct VertexLayerResult {
  std::vector<uint8_t> stream;  // the input stream with the layer's packets, a new index and footer
  uint32_t step_t = 0, step_n = 0;
  double rounding = 0, tangent_ratio = 0;  // the pair kept
  uint64_t mesh_bytes = 0, vertex_bytes = 0;  // packets included
  double vertex_rms = 0;  // of the decoded vertices against the originals, in coordinates
  double probe_l2_e4 = 0;  // the probe's mean L2, x 1e-4 of the first frame's bounding-box diagonal
};

// Each vertex's place as the mesh header codes it (docs/bitstream.md §17.1): `uv` (column, row)
// in 2^-uv_frac sample, rounded and held within the n x n grid; uv_frac -1: by the grid
// (VertexLayerConfig::uv_frac). Throws std::invalid_argument above the format's 2^-8.
struct Places {
  int uv_frac = 0;
  std::vector<uint32_t> u, v;
};
Places layer_places(const std::vector<Vec2>& uv, int n, int uv_frac);

// The geometry images fitted to the original vertices, for the original-connectivity mode, whose
// output is the vertices alone: each frame's interior samples, per channel, minimize
//   sum over interior samples (4 x - its four neighbours)^2
//     + weight * sum over vertices (the bilinear sample at its place - the vertex)^2,
// the perimeter held at its resampled values (the cut's twins stay equal; the system is positive
// definite). The piecewise-linear resampling's creases cost the wavelets bits that buy nothing at
// the vertices, and its bilinear samples miss the vertices where a cell holds several; the fit is
// smooth where no vertex is and nearer the vertices where several share a cell. One
// factorization per grid, one solve per frame.
void fit_images(GeometryVideo& video, const MeshAnimation& m, const Places& places, double weight);
// The fit's weight on an n x n grid for a mesh of `vertices`: 20 min(1, vertices / n^2)^0.8, the
// sparser the vertices on the grid the smoother (measured by gv eval, see vertices.cpp).
double fit_weight(int n, size_t vertices);

// `gim` is a one-sequence stream of `m`'s geometry images; `uv` each original vertex's (column,
// row) on its grid (original_uv). Throws std::runtime_error, naming the element, on a stream it
// did not expect or a budget too small for the mesh header and the coarsest steps.
VertexLayerResult add_vertex_layer(const std::vector<uint8_t>& gim, const MeshAnimation& m, const std::vector<Vec2>& uv,
                                   const VertexLayerConfig& c, const std::function<void(const std::string&)>& note = {});

// The original-connectivity mode end to end: candidates of grid size, B-frames and layer share,
// each prepared, its geometry images coded with (1 - share) of the bits at every frame's share
// and the layer with the rest; the nearest candidates of the two sizes with the least probe L2
// are coded again with the geometry images at constant slope (gim.slope), each kept if that is
// nearer still.
struct OriginalConfig {
  EncodeConfig gim;               // n, frames, vertices and bpv are set per candidate
  double bpv = 10;                // the whole file
  // The search (empty shares: the first layer share is first_share(bpv), and the others step
  // from it by 0.15 while the probe L2 falls, within 0.15..0.8): every size the cut fits, at the
  // first share with each B-frame count, then at its better count the other shares; a B-frame
  // count that gives the same geometry images is not coded again. Measured on cowheavy (L2,
  // constant slope): at 2 bpvf 513x513 and 0.3 is best (15.18; 0.45 15.99), at 4 bpvf 513x513
  // and 0.45 (5.34; 257x257 5.62, 65x65 6.08), at 8 bpvf 33x33 and 0.65 (1.56; 129x129 and 0.6
  // 1.70). On horse-gallop at 4 bpvf 65x65 wants 0.61 and more (gv eval L2 0.671, 0.645 at
  // 0.68), ranked at 0.46 below 513x513: the shares are searched on every size. Then half steps
  // of 0.075 around the nearest candidate.
  std::vector<double> shares;
  std::vector<int> sizes = {33, 65, 129, 257, 513};
  // B-frames between references (one B-frame measured better at 4 bpvf on cowheavy, none at 8 on
  // 33x33: L2 1.71 against 1.82; with the images fitted, at 3 bpvf on 513x513 and share 0.35,
  // one 6.86, two 7.04, three 7.52).
  std::vector<int> bframes = {1, 0};
  // The parametrization's stretch: chosen by measurement on the first size (PrepareOptions::
  // choose_stretch) and kept for the others, or over every frame / the first as set.
  bool choose_stretch = true, stretch_all_frames = false;
  // Each size's geometry images fitted to the vertices (fit_images at fit_weight), or as
  // resampled. Measured by gv eval at fixed configurations (vertices.cpp): cowheavy at 3 bpvf
  // 513x513 L2 7.35 -> 6.86, 257x257 7.54 -> 6.92, 129x129 7.79 -> 6.83, at 8 bpvf 33x33 1.56 ->
  // 1.39; horse-gallop at 2 bpvf 257x257 2.84 -> 2.60, at 4 bpvf 65x65 0.726 -> 0.652.
  bool fit = true;
  // The candidate kept, coded again at each of these P-frame shares (gim.p_share's place; the
  // I-frame's share is 1), kept where nearer. Measured by gv eval at fixed configurations (the
  // size, one B-frame and the layer share given), L2 at P-frame shares 0.3 / 0.45 / 0.6:
  // cowheavy at 3 bpvf 513x513 0.35 6.860 / 6.828 / 6.761 (0.15 6.99, 0.75 6.84, 1 8.40); at
  // 2 bpvf 0.30 12.42 / 12.37; horse-gallop at 4 bpvf 65x65 0.68 0.6525 / 0.6389 / 0.6476 (1
  // 0.671), at 2 bpvf 0.60 2.897 / 2.883.
  std::vector<double> p_shares = {0.45, 0.6};
  VertexLayerConfig layer;        // budget is set per candidate
};
struct OriginalResult {
  std::vector<uint8_t> stream;
  int n = 0;
  uint64_t gim_bytes = 0;
  VertexLayerResult layer;        // stream moved out
  std::vector<EncodedFrameInfo> frames;
  double vertex_rms_e4 = 0;       // x 1e-4 of the first frame's bounding-box diagonal
  double probe_l2_e4 = 0;         // the kept candidate's probe L2 (VertexLayerResult)
  int bframes = 0;
  double share = 0;               // the layer share kept
  bool slope = false;             // the geometry images at constant slope
  double p_share = 0;             // the P-frame share kept (OriginalConfig::p_shares)
  double fit_weight = 0;          // the geometry images fitted to the vertices at this weight; 0: as resampled
  bool stretch_all_frames = false;
  struct Tried {
    int n, bframes;
    double share;
    bool slope;
    double probe_l2_e4;
    double p_share;
  };
  std::vector<Tried> tried;       // every candidate, in the order coded
};
// The search's first layer share at a rate: 0.3 + 0.04 bpv within 0.3..0.65 (the best of 0.3,
// 0.45 and 0.6 on cowheavy: 0.3 at 2 bpvf, 0.45 at 4, 0.6 and 0.65 at 8).
double first_share(double bpv);
OriginalResult encode_original(const MeshAnimation& m, const OriginalConfig& c, const std::function<void(const std::string&)>& note = {});

}  // namespace gv
