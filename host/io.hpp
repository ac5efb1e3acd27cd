// gv host: files, digests and progress reporting for the command line.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace gv {

// Reads a whole file; throws std::runtime_error naming the file on failure.
std::vector<uint8_t> read_file(const std::string& path);
// Writes `path` through a temporary file in the same folder and renames it into place, so a
// failed or interrupted write never leaves a partial file under the final name.
void write_file_atomic(const std::string& path, const std::vector<uint8_t>& data);
std::string md5_hex(const void* data, size_t len);

// A one-line progress bar on stderr, drawn only when stderr is a terminal.
class Progress {
 public:
  Progress(std::string label, uint64_t total);
  ~Progress();
  void tick(uint64_t done);
  void finish();

 private:
  std::string label_;
  uint64_t total_;
  bool tty_;
  bool done_ = false;
  int last_ = -1;
};

}  // namespace gv
