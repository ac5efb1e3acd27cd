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
  int uv_frac = 4;              // places in 1/16 sample
  double tangent_ratio = 3.3;   // tangential step / normal step (the L2 distance weighs the normal)
  double rounding = 0.4;        // q = floor(|x| + rounding) towards the prediction (0.5: nearest)
};

struct VertexLayerResult {
  std::vector<uint8_t> stream;  // the input stream with the layer's packets, a new index and footer
  uint32_t step_t = 0, step_n = 0;
  uint64_t mesh_bytes = 0, vertex_bytes = 0;  // packets included
  double vertex_rms = 0;  // of the decoded vertices against the originals, in coordinates
};

// `gim` is a one-sequence stream of `m`'s geometry images; `uv` each original vertex's (column,
// row) on its grid (original_uv). Throws std::runtime_error, naming the element, on a stream it
// did not expect or a budget too small for the mesh header and the coarsest steps.
VertexLayerResult add_vertex_layer(const std::vector<uint8_t>& gim, const MeshAnimation& m, const std::vector<Vec2>& uv,
                                   const VertexLayerConfig& c, const std::function<void(const std::string&)>& note = {});

// The original-connectivity mode end to end: for each candidate grid size (those the cut fits),
// prepare, code the geometry images with (1 - share) of the bits and the layer with the rest, and
// keep the stream whose decoded vertices are nearest the originals (vertex RMS, which follows the
// L2 distance when the layer's steps set the error).
struct OriginalConfig {
  EncodeConfig gim;               // n, frames, vertices and bpv are set per candidate
  double bpv = 10;                // the whole file
  // The layer's shares of the bits: the first with every grid size and B-frame count, the others
  // on the grid and B-frames kept (measured at 2 bpvf on cowheavy: 0.35 gave L2 18.2, 0.65 26.4;
  // at 10 bpvf 0.65 is best).
  std::vector<double> shares = {0.65, 0.5, 0.35, 0.2};
  std::vector<int> sizes = {33, 65, 129, 257};
  // B-frames between references, each tried with each size (one B-frame measured better at 4
  // bpvf on cowheavy, none at 10: L2 7.38 / 8.12 and 0.915 / 0.797).
  std::vector<int> bframes = {0, 1};
  // The parametrization's stretch: chosen by measurement on the first size (PrepareOptions::
  // choose_stretch) and kept for the others, or over every frame / the first as set.
  bool choose_stretch = true, stretch_all_frames = false;
  VertexLayerConfig layer;        // budget is set per candidate
};
struct OriginalResult {
  std::vector<uint8_t> stream;
  int n = 0;
  uint64_t gim_bytes = 0;
  VertexLayerResult layer;        // stream moved out
  std::vector<EncodedFrameInfo> frames;
  double vertex_rms_e4 = 0;       // x 1e-4 of the first frame's bounding-box diagonal
  int bframes = 0;
  double share = 0;               // the layer share kept
  bool stretch_all_frames = false;
  std::vector<std::pair<int, double>> tried;  // grid size, vertex RMS x 1e-4, per candidate
};
OriginalResult encode_original(const MeshAnimation& m, const OriginalConfig& c, const std::function<void(const std::string&)>& note = {});

}  // namespace gv
