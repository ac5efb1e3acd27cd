// The conformance vectors (tests/vectors/README.md) for the suites that replay them: their
// folder, and a file of it read whole (the recorded "display md5" lines).
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace gv::test {

inline const std::filesystem::path kVectors = std::filesystem::path(GV_SOURCE_DIR) / "tests" / "vectors";

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace gv::test
