// Fuzz target: the .ply reader and mesh validation, through load_animation as gv reads input.
#include <stdexcept>

#include "host/mesh.hpp"
#include "tests/fuzz/fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gv;
  const std::string path = fuzz::to_file(data, size, ".ply");
  try {
    const MeshAnimation m = load_animation(path);
    validate(m);
  } catch (const std::runtime_error&) {
    // bad input, named in the message
  }
  return 0;
}
