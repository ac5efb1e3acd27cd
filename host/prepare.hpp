// gv host: the encoder's pre-process as one step (`gv prepare`): mesh animation -> validated,
// globally cut, parametrized and resampled geometry video, with its files (docs/formats.md).
#pragma once

#include <array>
#include <functional>
#include <string>

#include "host/cut.hpp"
#include "host/frame.hpp"
#include "host/gim.hpp"
#include "host/mesh.hpp"

namespace gv {

struct PrepareOptions {
  GimOptions gim;
  CutOptions cut;
  // Minimize the stretch on the first frame and averaged over every frame, and keep the map whose
  // geometry images are nearer the original (the L2 shape distance, measured on kStretchProbe
  // frames spread over the sequence): the first frame wins on cowheavy (resampling L2 1.88
  // against 2.15), every frame on horse-gallop (1.74 against 2.49). false: gim.stretch as set.
  bool choose_stretch = false;
  // Choose the grid (gim.n is then not used): auto_grid[0], or auto_grid[1] where the smaller
  // grid's resampling L2 (the same probe) is above auto_grid_floor_e4, the larger one's samples
  // (float) fit in auto_grid_max_bytes and it measures nearer. The floor is the error of Draco
  // -qp 11, mid quality, on the shared sequences (0.91 and 0.79 x 1e-4): above it no rate reaches
  // that quality. Both shared sequences take 513 (resampling L2 cowheavy 1.88 -> 0.68,
  // horse-gallop 1.74 -> 0.65; Hausdorff 53.0 -> 25.7, 36.1 -> 17.7), at 4x the samples and 2.5x
  // gv encode's time, with its L2 within 1% or lower at 1, 2, 4 and 8 bpvf.
  bool choose_size = false;
  std::array<int, 2> auto_grid = {257, 513};
  double auto_grid_floor_e4 = 1.0;
  // 4 GiB / (513^2 x 3 x 4 bytes) = 1360 frames (cowheavy's 204 take 0.64 GB; gv encode of its
  // meshes at 2 bpvf peaks at 0.94 GB, /usr/bin/time).
  double auto_grid_max_bytes = 4.0 * (1ull << 30);
};
inline constexpr int kStretchProbeFrames = 12, kStretchProbeSamples = 4000;
// The stretch by name, as gv prepare --stretch takes it: auto (choose_stretch), first or all.
// False, `opt` unchanged, for any other name.
inline bool set_stretch(PrepareOptions& opt, const std::string& name) {
  if (name != "auto" && name != "first" && name != "all") return false;
  opt.choose_stretch = name == "auto";
  opt.gim.stretch.all_frames = name == "all";
  return true;
}

struct PrepareTimes {
  double load = 0, validate = 0, cut = 0, parametrize = 0, rasterize = 0;
};

struct Prepared {
  GeometryVideo video;
  Parametrization param;
  std::set<Edge> cut;
  CutReport cut_report;
  Topology topo;
  PrepareTimes times;
  size_t outside = 0;
  // With choose_stretch: the probe's L2 (x 1e-4 of the diagonal) of the first-frame map and of the
  // every-frame map; 0 when not measured.
  double probe_l2_first = 0, probe_l2_all = 0;
  bool stretch_all_frames = false;  // the map kept minimizes the stretch over every frame
  // With choose_size: the grids tried and the probe's L2 on each; 0 when not measured.
  std::array<int, 2> grid_sizes = {0, 0};
  std::array<double, 2> probe_l2_size = {0, 0};
  std::string grid_choice;  // with choose_size: the grid kept and why, for the user
};

// Cuts, parametrizes and resamples a validated animation. `stage` reports progress.
Prepared prepare(const MeshAnimation& m, const PrepareOptions& opt,
                 const std::function<void(const std::string&)>& stage = {});

// Files of a prepared sequence: prepare.json, stitch.txt, cut.txt, param.obj, frames/NNNN.gim and
// preview.png. Written to a temporary folder and renamed into place.
// Writes the prepared folder `dir` complete or not at all: into a hidden folder beside it, swapped
// in at the end. An existing `dir` is replaced only with `overwrite` and only if it is itself a
// gv prepared folder; `dir` must not be or hold any of `inputs` (check_prepared_output).
void write_prepared(const std::string& dir, const MeshAnimation& m, const Prepared& p,
                    const std::vector<std::string>& inputs = {}, bool overwrite = false);
// Throws, naming `dir`, where write_prepared would refuse it: before the work starts.
void check_prepared_output(const std::string& dir, const std::vector<std::string>& inputs, bool overwrite);

// Reads a folder written by write_prepared back as a geometry video.
GeometryVideo read_prepared(const std::string& dir);
bool is_prepared_dir(const std::string& path);
// The original animation's vertex count (for bits per vertex) from the folder's prepare.json.
size_t prepared_vertices(const std::string& dir);

// Raw geometry image (docs/formats.md): "GVGI", u32 version 1, u32 N, u32 3, then float32 x, y, z
// planes, little-endian, row-major.
void write_gim(const std::string& path, const GeometryImage& img);
GeometryImage read_gim(const std::string& path);

// A 16-bit RGB PNG of an image, each channel scaled to its own range.
void write_png16(const std::string& path, const GeometryImage& img);

}  // namespace gv
