// MD5 (RFC 1321), freestanding: the device's digest of a decoded frame, the same digest as
// `gv decode --md5` and the conformance vectors (docs/bitstream.md §14).
#pragma once

#include "model/decoder.hpp"

namespace gv::fw {

class Md5 {
 public:
  void update(const void* data, size_t len);
  void finish(uint8_t out[16]);  // the object is spent afterwards

 private:
  void block(const uint8_t* p);
  uint32_t h_[4] = {0x67452301u, 0xefcdab89u, 0x98badcfeu, 0x10325476u};
  uint8_t buf_[64] = {};
  uint64_t len_ = 0;  // bytes so far
};

// The frame's MD5: its samples as int16 little-endian, the x plane, then y, then z, row-major.
void frame_md5(const DecodedFrame& f, uint8_t out[16]);
// 32 lowercase hex digits and a terminating NUL.
void md5_hex(const uint8_t md5[16], char out[33]);

}  // namespace gv::fw
