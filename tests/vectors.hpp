// The conformance vectors (tests/vectors/README.md) for the suites that replay them: their
// folder, and a file of it read whole (the recorded "display md5" lines).
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace gv::test {

inline const std::filesystem::path kVectors = std::filesystem::path(GV_SOURCE_DIR) / "tests" / "vectors";

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Every recorded MD5 list: a stream of the folder and a level of detail it was recorded at
// (`NAME.md5` for lod 0, `NAME.lodK.md5`), in directory order.
struct Md5List {
  std::filesystem::path stream, md5;
  int lod;
};
inline std::vector<Md5List> md5_lists() {
  std::vector<Md5List> out;
  for (const auto& e : std::filesystem::directory_iterator(kVectors)) {
    if (e.path().extension() != ".gv") continue;
    for (int lod = 0; lod <= 4; ++lod) {
      std::filesystem::path want = e.path();
      want.replace_extension(lod == 0 ? ".md5" : ".lod" + std::to_string(lod) + ".md5");
      if (std::filesystem::exists(want)) out.push_back({e.path(), want, lod});
    }
  }
  return out;
}

}  // namespace gv::test
