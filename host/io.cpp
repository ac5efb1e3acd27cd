// gv host: file I/O, MD5 (OpenSSL EVP) and the progress bar.
#include "host/io.hpp"

#include <openssl/evp.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <system_error>

namespace gv {

std::vector<uint8_t> read_file(const std::string& path) {
  if (is_stdio(path)) {
    std::vector<uint8_t> d;
    uint8_t b[1 << 16];
    size_t got;
    while ((got = std::fread(b, 1, sizeof b, stdin)) > 0) d.insert(d.end(), b, b + got);
    if (std::ferror(stdin)) throw std::runtime_error("standard input: read error: " + std::string(std::strerror(errno)));
    return d;
  }
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  std::vector<uint8_t> d((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) throw std::runtime_error(path + ": read error");
  return d;
}

void write_file_atomic(const std::string& path, const std::vector<uint8_t>& data) {
  if (is_stdio(path)) {
    if (std::fwrite(data.data(), 1, data.size(), stdout) != data.size() || std::fflush(stdout) != 0)
      throw std::runtime_error("standard output: write error: " + std::string(std::strerror(errno)));
    return;
  }
  const std::filesystem::path p(path);
  std::string tmp_name = ".";
  tmp_name.append(p.filename().string()).append(".part");  // (GCC 12 -Wrestrict misfires on a + chain)
  const std::filesystem::path tmp = p.parent_path() / tmp_name;
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error(path + ": cannot create: " + std::strerror(errno));
    f.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
    f.flush();
    if (!f) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error(path + ": write error");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, p, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot rename into place");
  }
}

std::string md5_hex(const void* data, size_t len) {
  unsigned char out[EVP_MAX_MD_SIZE];
  unsigned int olen = 0;
  if (EVP_Digest(data, len, out, &olen, EVP_md5(), nullptr) != 1)
    throw std::runtime_error("md5: OpenSSL EVP_Digest failed");
  static const char* hex = "0123456789abcdef";
  std::string s;
  for (unsigned int i = 0; i < olen; ++i) {
    s.push_back(hex[out[i] >> 4]);
    s.push_back(hex[out[i] & 15]);
  }
  return s;
}

namespace fs = std::filesystem;

bool path_within(const std::string& inner, const std::string& outer) {
  std::error_code ec;
  const fs::path a = fs::weakly_canonical(fs::absolute(inner, ec), ec);
  const fs::path b = fs::weakly_canonical(fs::absolute(outer, ec), ec);
  auto ai = a.begin();
  for (auto bi = b.begin(); bi != b.end(); ++bi, ++ai) {
    if (bi->empty()) continue;  // a trailing separator
    if (ai == a.end() || *ai != *bi) return false;
  }
  return true;
}

void check_output(const std::string& out, const std::vector<std::string>& inputs, bool overwrite) {
  if (is_stdio(out)) return;
  std::error_code ec;
  for (const std::string& in : inputs) {
    if (in.empty()) continue;
    const bool same = fs::exists(in, ec) && fs::exists(out, ec) ? fs::equivalent(in, out, ec) : path_within(out, in) && path_within(in, out);
    if (same) throw std::runtime_error(out + ": is also an input; refusing to write over it");
    if (path_within(in, out)) throw std::runtime_error(out + ": holds the input " + in + "; refusing to write over it");
  }
  const fs::file_status st = fs::symlink_status(out, ec);
  if (fs::exists(st)) {
    if (fs::is_directory(st)) throw std::runtime_error(out + ": is a folder");
    if (!overwrite) throw std::runtime_error(out + ": exists (use --overwrite to replace it)");
  }
}

FramePattern::FramePattern(std::string pattern) : pattern_(std::move(pattern)) {
  int fields = 0;
  std::string* part = &head_;
  auto bad = [&](const std::string& why) {
    return std::runtime_error(pattern_ + ": " + why + " (the name needs one frame field such as %04d; %% for a literal %)");
  };
  for (size_t i = 0; i < pattern_.size(); ++i) {
    const char c = pattern_[i];
    if (c != '%') { part->push_back(c); continue; }
    if (i + 1 < pattern_.size() && pattern_[i + 1] == '%') { part->push_back('%'); ++i; continue; }
    size_t j = i + 1;
    const bool zero = j < pattern_.size() && pattern_[j] == '0';
    if (zero) ++j;
    int width = 0, digits = 0;
    while (j < pattern_.size() && pattern_[j] >= '0' && pattern_[j] <= '9' && digits < 2) {
      width = width * 10 + (pattern_[j] - '0');
      ++j;
      ++digits;
    }
    if (j >= pattern_.size() || pattern_[j] != 'd') throw bad("unsupported field '" + pattern_.substr(i, j - i + 1) + "'");
    if (width > 9) throw bad("field width over 9");
    if (++fields > 1) throw bad("more than one frame field");
    zero_ = zero;
    width_ = width;
    part = &tail_;
    i = j;
  }
  if (fields == 0) throw bad("no frame field");
}

std::string FramePattern::name(uint64_t number) const {
  std::string d = std::to_string(number);
  if (static_cast<int>(d.size()) < width_) d.insert(0, static_cast<size_t>(width_) - d.size(), zero_ ? '0' : ' ');
  return head_ + d + tail_;
}

StagedFiles::~StagedFiles() {
  std::error_code ec;
  for (const auto& [final_dir, stage_dir] : dirs_) fs::remove_all(stage_dir, ec);
}

std::string StagedFiles::stage(const std::string& final_path) {
  fs::path parent = fs::path(final_path).parent_path();
  if (parent.empty()) parent = ".";
  std::string stage_dir;
  for (const auto& [f, sd] : dirs_)
    if (f == parent.string()) stage_dir = sd;
  if (stage_dir.empty()) {
    std::error_code ec;
    fs::create_directories(parent, ec);
    std::string templ = (parent / ".gv-staging-XXXXXX").string();
    if (!::mkdtemp(templ.data())) throw std::runtime_error(final_path + ": cannot create: " + std::strerror(errno));
    dirs_.push_back({parent.string(), templ});
    stage_dir = templ;
  }
  File f{final_path, (fs::path(stage_dir) / (std::to_string(files_.size()) + "-" + fs::path(final_path).filename().string())).string()};
  files_.push_back(f);
  return f.temp_path;
}

void StagedFiles::commit(bool overwrite) {
  std::error_code ec;
  std::map<std::string, int> seen;
  for (const File& f : files_) {
    if (seen[f.final_path]++) throw std::runtime_error(f.final_path + ": two outputs have this name");
    const fs::file_status st = fs::symlink_status(f.final_path, ec);
    if (fs::exists(st) && (fs::is_directory(st) || !overwrite))
      throw std::runtime_error(f.final_path + (fs::is_directory(st) ? ": is a folder" : ": exists (use --overwrite to replace it)"));
  }
  for (const File& f : files_) {
    fs::rename(f.temp_path, f.final_path, ec);
    if (ec) throw std::runtime_error(f.final_path + ": cannot move into place: " + ec.message());
  }
  files_.clear();
}

namespace {
Verbosity g_verbosity = Verbosity::kNormal;
double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

void set_verbosity(Verbosity v) { g_verbosity = v; }
Verbosity verbosity() { return g_verbosity; }
void inform(const std::string& line) {
  if (g_verbosity != Verbosity::kQuiet) std::fprintf(stderr, "%s\n", line.c_str());
}

Progress::Progress(std::string label, uint64_t total)
    : label_(std::move(label)),
      total_(total ? total : 1),
      tty_(isatty(STDERR_FILENO) && g_verbosity == Verbosity::kNormal),
      quiet_(g_verbosity == Verbosity::kQuiet),
      start_(now_seconds()),
      last_line_(start_) {}

Progress::~Progress() { finish(); }

void Progress::tick(uint64_t done) {
  if (quiet_ || done_) return;
  at_ = done;
  const int pct = static_cast<int>(100 * std::min(done, total_) / total_);
  if (pct == last_) return;
  if (tty_) {
    last_ = pct;
    const int width = 30, fill = pct * width / 100;
    std::fprintf(stderr, "\r%s [%.*s%*s] %3d%% (%llu/%llu)", label_.c_str(), fill,
                 "##############################", width - fill, "", pct,
                 static_cast<unsigned long long>(done), static_cast<unsigned long long>(total_));
    std::fflush(stderr);
    return;
  }
  const double t = now_seconds();
  // A line at each quarter, and every 5 seconds between them.
  const bool quarter = pct / 25 != (last_ < 0 ? 0 : last_ / 25) && pct < 100;
  if (!quarter && t - last_line_ < 5.0) return;
  last_ = pct;
  last_line_ = t;
  std::fprintf(stderr, "%s: %llu of %llu (%d %%), %.1f s\n", label_.c_str(), static_cast<unsigned long long>(done),
               static_cast<unsigned long long>(total_), pct, t - start_);
}

void Progress::finish() {
  if (quiet_ || done_) return;
  done_ = true;
  if (tty_) {
    if (last_ >= 0) std::fprintf(stderr, "\n");
    return;
  }
  if (at_ > 0)
    std::fprintf(stderr, "%s: %llu done in %.1f s\n", label_.c_str(), static_cast<unsigned long long>(at_), now_seconds() - start_);
}

}  // namespace gv
