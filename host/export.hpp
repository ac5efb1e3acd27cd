// gv host: decoded geometry videos as meshes: OBJ or PLY per frame, or one glTF 2.0 file with a
// morph target per frame (or a mesh per frame); texture coordinates are the grid position.
#pragma once

#include <string>
#include <vector>

#include "host/frame.hpp"
#include "model/syntax.hpp"

namespace gv {

// Decoded frames in coordinates (bitstream.md §4.3), in display order.
struct DecodedVideo {
  int n = 0;
  double fps = 30;
  std::vector<uint32_t> display;
  std::vector<FloatImage> frames;
};

FloatImage dequantize(const Frame& f, const SequenceHeader& h);

// `pattern` holds a printf-style integer field (frame_%04d.obj), filled with the 1-based frame
// number; the extension picks the format (.obj, .ply).
void write_mesh_frames(const DecodedVideo& v, const std::string& pattern);
// One .gltf or .glb: the first frame as the base mesh and every frame as a morph target animated
// with STEP weights (morph = true), or one mesh node per frame shown in turn (morph = false).
void write_gltf(const DecodedVideo& v, const std::string& path, bool morph);

}  // namespace gv
