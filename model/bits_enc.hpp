// gv encoder half: byte and bit writers matching bits.hpp (docs/bitstream.md §3).
#pragma once

#include <vector>

#include "bits.hpp"

namespace gv {

class ByteWriter {
 public:
  std::vector<uint8_t>& data() { return d_; }
  size_t size() const { return d_.size(); }
  void u8(uint32_t v) { put(v, 1); }
  void u16(uint32_t v) { put(v, 2); }
  void u32(uint32_t v) { put(v, 4); }
  void u64(uint64_t v) { put(v, 8); }
  void s32(int32_t v) { put(static_cast<uint32_t>(v), 4); }
  void bytes(const uint8_t* p, size_t k) { d_.insert(d_.end(), p, p + k); }
  void bytes(const std::vector<uint8_t>& v) { bytes(v.data(), v.size()); }

 private:
  void put(uint64_t v, int k) {
    for (int i = 0; i < k; ++i) d_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  std::vector<uint8_t> d_;
};

class BitWriter {
 public:
  void bit(uint32_t b) {
    if ((n_ & 7) == 0) d_.push_back(0);
    if (b) d_.back() |= static_cast<uint8_t>(0x80u >> (n_ & 7));
    ++n_;
  }
  void ue(uint32_t v) {
    uint64_t x = static_cast<uint64_t>(v) + 1;
    int len = 0;
    while ((x >> len) > 1) ++len;
    for (int i = 0; i < len; ++i) bit(0);
    for (int i = len; i >= 0; --i) bit(static_cast<uint32_t>((x >> i) & 1u));
  }
  void se(int32_t v) {
    int64_t x = v;
    ue(static_cast<uint32_t>(x > 0 ? 2 * x - 1 : -2 * x));
  }
  const std::vector<uint8_t>& data() const { return d_; }

 private:
  std::vector<uint8_t> d_;
  size_t n_ = 0;
};

}  // namespace gv
