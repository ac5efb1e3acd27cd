// Fuzz targets fuzz_obj, fuzz_ply, fuzz_gltf: a mesh file of extension GV_FUZZ_EXT (".obj", ".ply",
// ".gltf"; a glTF input that starts as a .glb does is named .glb) through load_animation and
// validate, as gv prepare reads its input.
#include <cstring>
#include <stdexcept>

#include "host/gltf.hpp"
#include "host/mesh.hpp"
#include "tests/fuzz/fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gv;
  const bool gltf = std::string(GV_FUZZ_EXT) == ".gltf";
  const bool glb = gltf && size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const std::string path = fuzz::to_file(data, size, glb ? ".glb" : GV_FUZZ_EXT);
  try {
    // glTF under a tighter sampling bound (as the stream targets decode under tighter limits):
    // the default allows seconds of work natively, minutes under the sanitizers.
    GltfOptions g;
    g.max_work = 1 << 20;
    g.max_decoded_bytes = size_t{1} << 24;
    const MeshAnimation m = gltf ? load_gltf(path, g) : load_animation(path);
    validate(m);
  } catch (const std::runtime_error&) {
    // bad input, named in the message
  }
  return 0;
}
