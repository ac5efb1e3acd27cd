// gv host: file I/O, MD5 (OpenSSL EVP) and the progress bar.
#include "host/io.hpp"

#include <openssl/evp.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace gv {

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  std::vector<uint8_t> d((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) throw std::runtime_error(path + ": read error");
  return d;
}

void write_file_atomic(const std::string& path, const std::vector<uint8_t>& data) {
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

Progress::Progress(std::string label, uint64_t total)
    : label_(std::move(label)), total_(total ? total : 1), tty_(isatty(STDERR_FILENO)) {}

Progress::~Progress() { finish(); }

void Progress::tick(uint64_t done) {
  if (!tty_ || done_) return;
  const int pct = static_cast<int>(100 * done / total_);
  if (pct == last_) return;
  last_ = pct;
  const int width = 30, fill = pct * width / 100;
  std::fprintf(stderr, "\r%s [%.*s%*s] %3d%% (%llu/%llu)", label_.c_str(), fill,
               "##############################", width - fill, "", pct,
               static_cast<unsigned long long>(done), static_cast<unsigned long long>(total_));
  std::fflush(stderr);
}

void Progress::finish() {
  if (!tty_ || done_) return;
  done_ = true;
  if (last_ >= 0) std::fprintf(stderr, "\n");
}

}  // namespace gv
