// gv fuzz targets: shared helpers (fuzz.hpp).
#include <unistd.h>

#include <cstdio>
#include <stdexcept>

#include "tests/fuzz/fuzz.hpp"

namespace gv::fuzz {

std::string to_file(const uint8_t* data, size_t size, const char* ext) {
  static const std::string dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  const std::string path = dir + "/gv-fuzz-" + std::to_string(getpid()) + ext;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::logic_error("fuzz: cannot write " + path);
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
  return path;
}

}  // namespace gv::fuzz
