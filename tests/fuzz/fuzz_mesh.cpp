// Fuzz targets fuzz_obj, fuzz_ply, fuzz_gltf: a mesh file of extension GV_FUZZ_EXT (".obj", ".ply",
// ".gltf") through load_animation and validate, as gv prepare reads its input.
#include <stdexcept>

#include "host/mesh.hpp"
#include "tests/fuzz/fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gv;
  const std::string path = fuzz::to_file(data, size, GV_FUZZ_EXT);
  try {
    const MeshAnimation m = load_animation(path);
    validate(m);
  } catch (const std::runtime_error&) {
    // bad input, named in the message
  }
  return 0;
}
