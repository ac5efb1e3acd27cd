// gv host: files, digests and progress reporting for the command line.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace gv {

// "-" names standard input (read_file, decode_file) or standard output (write_file_atomic).
inline bool is_stdio(const std::string& path) { return path == "-"; }
// Reads a whole file ("-": standard input); throws std::runtime_error naming the file on failure.
std::vector<uint8_t> read_file(const std::string& path);
// Writes `path` through a temporary file in the same folder and renames it into place, so a
// failed or interrupted write never leaves a partial file under the final name. "-" writes
// standard output.
void write_file_atomic(const std::string& path, const std::vector<uint8_t>& data);
std::string md5_hex(const void* data, size_t len);

// Outputs never replace what gv did not create unless the user asks: throws, naming `out`, if it
// exists and `overwrite` is false, if it is a folder, or if it is one of `inputs` (the same file
// by path or by identity) or a folder holding one of them.
void check_output(const std::string& out, const std::vector<std::string>& inputs, bool overwrite);
// True if `inner` is `outer` or lies inside the folder `outer` (after resolving both).
bool path_within(const std::string& inner, const std::string& outer);

// A frame-file name pattern: one integer field %d, %5d or %05d (width up to 9), and %% for a
// literal percent sign; anything else is refused, so user text never reaches a format string.
class FramePattern {
 public:
  explicit FramePattern(std::string pattern);  // throws, naming the pattern, when it is malformed
  std::string name(uint64_t number) const;
  const std::string& pattern() const { return pattern_; }

 private:
  std::string pattern_, head_, tail_;
  int width_ = 0;
  bool zero_ = false;
};

// Output files that appear together or not at all: each is written under a temporary name in a
// hidden folder beside its final place (stage), and commit() moves them all into place after
// checking that none would replace a file (unless overwrite). Files not committed are removed.
class StagedFiles {
 public:
  StagedFiles() = default;
  ~StagedFiles();
  StagedFiles(const StagedFiles&) = delete;
  StagedFiles& operator=(const StagedFiles&) = delete;
  // The temporary path to write `final_path` to (its folder is created if missing).
  std::string stage(const std::string& final_path);
  void commit(bool overwrite);
  size_t size() const { return files_.size(); }

 private:
  struct File { std::string final_path, temp_path; };
  std::vector<File> files_;
  std::vector<std::pair<std::string, std::string>> dirs_;  // final folder, staging folder
};

// How much the command line says on stderr besides errors: -q quiet (errors only), normal
// (progress and a summary), -v verbose (also each step, progress as plain lines).
enum class Verbosity { kQuiet, kNormal, kVerbose };
void set_verbosity(Verbosity v);
Verbosity verbosity();
// A line of information on stderr ("label: text"), dropped when quiet.
void inform(const std::string& line);

// Progress on stderr: a one-line bar on a terminal; elsewhere (a log, a pipe, or -v) a plain
// line at 25 %, 50 %, 75 % and every 5 seconds between, and a last line with the time taken;
// nothing when quiet.
class Progress {
 public:
  Progress(std::string label, uint64_t total);
  ~Progress();
  void tick(uint64_t done);
  void reset(uint64_t total) { total_ = total ? total : 1; }
  void finish();

 private:
  std::string label_;
  uint64_t total_;
  bool tty_, quiet_;
  bool done_ = false;
  int last_ = -1;
  uint64_t at_ = 0;
  double start_, last_line_;
};

}  // namespace gv
