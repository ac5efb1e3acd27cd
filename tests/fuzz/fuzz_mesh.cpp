// Fuzz targets fuzz_obj, fuzz_ply, fuzz_gltf: a mesh file of extension GV_FUZZ_EXT (".obj", ".ply",
// ".gltf") through load_animation and validate, as gv prepare reads its input.
#include <stdexcept>

#include "host/gltf.hpp"
#include "host/mesh.hpp"
#include "tests/fuzz/fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gv;
  const std::string path = fuzz::to_file(data, size, GV_FUZZ_EXT);
  try {
    // glTF under a tighter sampling bound (as the stream targets decode under tighter limits):
    // the default allows seconds of work natively, minutes under the sanitizers.
    GltfOptions g;
    g.max_work = 1 << 20;
    const MeshAnimation m = std::string(GV_FUZZ_EXT) == ".gltf" ? load_gltf(path, g) : load_animation(path);
    validate(m);
  } catch (const std::runtime_error&) {
    // bad input, named in the message
  }
  return 0;
}
