// MD5 (RFC 1321), freestanding (md5.hpp).
#include "firmware/md5.hpp"

#include <string.h>

namespace gv::fw {

namespace {

// K[i] = floor(|sin(i + 1)| * 2^32), i = 0..63 (RFC 1321 §3.4, the table T).
constexpr uint32_t kK[64] = {
    0xd76aa478u, 0xe8c7b756u, 0x242070dbu, 0xc1bdceeeu,
    0xf57c0fafu, 0x4787c62au, 0xa8304613u, 0xfd469501u,
    0x698098d8u, 0x8b44f7afu, 0xffff5bb1u, 0x895cd7beu,
    0x6b901122u, 0xfd987193u, 0xa679438eu, 0x49b40821u,
    0xf61e2562u, 0xc040b340u, 0x265e5a51u, 0xe9b6c7aau,
    0xd62f105du, 0x02441453u, 0xd8a1e681u, 0xe7d3fbc8u,
    0x21e1cde6u, 0xc33707d6u, 0xf4d50d87u, 0x455a14edu,
    0xa9e3e905u, 0xfcefa3f8u, 0x676f02d9u, 0x8d2a4c8au,
    0xfffa3942u, 0x8771f681u, 0x6d9d6122u, 0xfde5380cu,
    0xa4beea44u, 0x4bdecfa9u, 0xf6bb4b60u, 0xbebfbc70u,
    0x289b7ec6u, 0xeaa127fau, 0xd4ef3085u, 0x04881d05u,
    0xd9d4d039u, 0xe6db99e5u, 0x1fa27cf8u, 0xc4ac5665u,
    0xf4292244u, 0x432aff97u, 0xab9423a7u, 0xfc93a039u,
    0x655b59c3u, 0x8f0ccc92u, 0xffeff47du, 0x85845dd1u,
    0x6fa87e4fu, 0xfe2ce6e0u, 0xa3014314u, 0x4e0811a1u,
    0xf7537e82u, 0xbd3af235u, 0x2ad7d2bbu, 0xeb86d391u,
};
// Left-rotation amounts per step (RFC 1321 §3.4, rounds 1 to 4).
constexpr uint8_t kS[64] = {
    7, 12, 17, 22, 7, 12, 17, 22, 7, 12, 17, 22, 7, 12, 17, 22, 5, 9,  14, 20, 5, 9,  14, 20, 5, 9,  14, 20, 5, 9,  14, 20,
    4, 11, 16, 23, 4, 11, 16, 23, 4, 11, 16, 23, 4, 11, 16, 23, 6, 10, 15, 21, 6, 10, 15, 21, 6, 10, 15, 21, 6, 10, 15, 21,
};

uint32_t rotl(uint32_t x, uint32_t s) { return (x << s) | (x >> (32 - s)); }

}  // namespace

void Md5::block(const uint8_t* p) {
  uint32_t x[16];
  for (int i = 0; i < 16; ++i)
    x[i] = static_cast<uint32_t>(p[4 * i]) | static_cast<uint32_t>(p[4 * i + 1]) << 8 |
           static_cast<uint32_t>(p[4 * i + 2]) << 16 | static_cast<uint32_t>(p[4 * i + 3]) << 24;
  uint32_t a = h_[0], b = h_[1], c = h_[2], d = h_[3];
  for (int i = 0; i < 64; ++i) {
    uint32_t f;
    int g;
    if (i < 16) {
      f = (b & c) | (~b & d);
      g = i;
    } else if (i < 32) {
      f = (d & b) | (~d & c);
      g = (5 * i + 1) % 16;
    } else if (i < 48) {
      f = b ^ c ^ d;
      g = (3 * i + 5) % 16;
    } else {
      f = c ^ (b | ~d);
      g = (7 * i) % 16;
    }
    const uint32_t t = d;
    d = c;
    c = b;
    b = b + rotl(a + f + kK[i] + x[g], kS[i]);
    a = t;
  }
  h_[0] += a;
  h_[1] += b;
  h_[2] += c;
  h_[3] += d;
}

void Md5::update(const void* data, size_t len) {
  if (len == 0) return;  // data may be null then (memcpy may not be given null)
  const uint8_t* p = static_cast<const uint8_t*>(data);
  size_t have = static_cast<size_t>(len_ % 64);
  len_ += len;
  if (have > 0) {
    const size_t take = len < 64 - have ? len : 64 - have;
    memcpy(buf_ + have, p, take);
    p += take;
    len -= take;
    if (have + take < 64) return;
    block(buf_);
  }
  for (; len >= 64; p += 64, len -= 64) block(p);
  if (len > 0) memcpy(buf_, p, len);
}

void Md5::finish(uint8_t out[16]) {
  const uint64_t bits = len_ * 8;
  uint8_t pad[72] = {0x80};
  const size_t have = static_cast<size_t>(len_ % 64);
  const size_t n = have < 56 ? 56 - have : 120 - have;  // to 56 bytes mod 64, then the length
  for (int i = 0; i < 8; ++i) pad[n + static_cast<size_t>(i)] = static_cast<uint8_t>(bits >> (8 * i));
  update(pad, n + 8);
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) out[4 * i + k] = static_cast<uint8_t>(h_[i] >> (8 * k));
}

void frame_md5(const DecodedFrame& f, uint8_t out[16]) {
  Md5 h;
  const size_t area = static_cast<size_t>(f.n) * static_cast<size_t>(f.n);
  uint8_t buf[128];
  for (int c = 0; c < kChannels; ++c)
    for (size_t i = 0; i < area; i += 64) {
      const size_t n = area - i < 64 ? area - i : 64;
      for (size_t k = 0; k < n; ++k) {
        const uint16_t v = static_cast<uint16_t>(f.plane[c][i + k]);
        buf[2 * k] = static_cast<uint8_t>(v);
        buf[2 * k + 1] = static_cast<uint8_t>(v >> 8);
      }
      h.update(buf, 2 * n);
    }
  h.finish(out);
}

void md5_hex(const uint8_t md5[16], char out[33]) {
  const char* digits = "0123456789abcdef";
  for (int i = 0; i < 16; ++i) {
    out[2 * i] = digits[md5[i] >> 4];
    out[2 * i + 1] = digits[md5[i] & 15];
  }
  out[32] = 0;
}

}  // namespace gv::fw
