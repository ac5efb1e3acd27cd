// gv reference model: bounded byte and bit readers, Exp-Golomb codes, CRC-32 (docs/bitstream.md §3).
#pragma once

#include "common.hpp"

namespace gv {

// CRC-32/IEEE 802.3 (reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF).
uint32_t crc32(const uint8_t* data, size_t len, uint32_t crc = 0);

// Little-endian fixed-width fields. Every read is bounds-checked; after the first failure
// ok() stays false and reads return 0, so a parser can check once per syntax structure.
class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t len) : p_(data), n_(len) {}
  bool ok() const { return ok_; }
  size_t pos() const { return pos_; }
  size_t remaining() const { return ok_ ? n_ - pos_ : 0; }
  const uint8_t* here() const { return p_ + pos_; }
  uint8_t u8() { return static_cast<uint8_t>(take(1)); }
  uint16_t u16() { return static_cast<uint16_t>(take(2)); }
  uint32_t u32() { return static_cast<uint32_t>(take(4)); }
  uint64_t u64() { return take(8); }
  int32_t s32() { return static_cast<int32_t>(u32()); }
  // Skips `k` bytes, returning a pointer to them (nullptr if they are not all there).
  const uint8_t* bytes(size_t k) {
    if (!ok_ || k > n_ - pos_) { ok_ = false; return nullptr; }
    const uint8_t* r = p_ + pos_;
    pos_ += k;
    return r;
  }

 private:
  uint64_t take(int k) {
    if (!ok_ || static_cast<size_t>(k) > n_ - pos_) { ok_ = false; return 0; }
    uint64_t v = 0;
    for (int i = 0; i < k; ++i) v |= static_cast<uint64_t>(p_[pos_ + i]) << (8 * i);
    pos_ += k;
    return v;
  }
  const uint8_t* p_;
  size_t n_;
  size_t pos_ = 0;
  bool ok_ = true;
};

// MSB-first bit reader with ue(v)/se(v) Exp-Golomb codes (as in H.264 §9.1).
class BitReader {
 public:
  BitReader(const uint8_t* data, size_t len) : p_(data), n_(len) {}
  bool ok() const { return ok_; }
  uint32_t bit() {
    if (!ok_ || pos_ >= n_ * 8) { ok_ = false; return 0; }
    uint32_t b = (p_[pos_ >> 3] >> (7 - (pos_ & 7))) & 1u;
    ++pos_;
    return b;
  }
  // ue(v): up to 31 leading zeros, so values < 2^32 - 1.
  uint32_t ue() {
    int zeros = 0;
    while (ok_ && bit() == 0) {
      if (++zeros > 31) { ok_ = false; return 0; }
    }
    if (!ok_) return 0;
    uint64_t v = 1;
    for (int i = 0; i < zeros; ++i) v = (v << 1) | bit();
    return ok_ ? static_cast<uint32_t>(v - 1) : 0;
  }
  // se(v): k>0 -> 2k-1, k<=0 -> -2k.
  int32_t se() {
    uint32_t k = ue();
    if (!ok_) return 0;
    int64_t v = (k & 1u) ? (static_cast<int64_t>(k) + 1) / 2 : -static_cast<int64_t>(k) / 2;
    return static_cast<int32_t>(v);
  }

 private:
  const uint8_t* p_;
  size_t n_;
  size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace gv
