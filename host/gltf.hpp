// gv host: glTF 2.0 input (.gltf, .glb) through Debian's TinyGLTF: the first mesh's triangles,
// welded, evaluated per frame from its animation: morph-target weights, node transforms and
// skinning (glTF 2.0 specification, sections 3.7-3.11).
#pragma once

#include <string>

#include "host/mesh.hpp"

namespace gv {

struct GltfOptions {
  double fps = 30;       // frames sampled per second of the animation
  int animation = 0;     // which animation
  // Sampling work allowed: frames x (vertices + nodes), so a small file cannot ask for hours.
  double max_work = 1 << 25;
  // Bytes that EXT_meshopt_compression (gltfpack -c) may decode the file's buffers into.
  size_t max_decoded_bytes = size_t{1} << 30;
};

MeshAnimation load_gltf(const std::string& path, const GltfOptions& opt = {});

}  // namespace gv
