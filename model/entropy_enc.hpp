// gv encoder half: range encoder and embedded bit-plane encoder, the exact duals of entropy.hpp.
#pragma once

#include <vector>

#include "entropy.hpp"

namespace gv {

class RangeEncoder {
 public:
  // One binary decision with adaptive probability *p (inline: the bit-plane coder's inner loop).
  void bin(uint16_t* p, int bit) {
    const uint32_t bound = (range_ >> kProbBits) * *p;
    if (!bit) {
      range_ = bound;
      *p = static_cast<uint16_t>(*p + (((1u << kProbBits) - *p) >> kProbAdapt));
    } else {
      low_ += bound;
      range_ -= bound;
      *p = static_cast<uint16_t>(*p - (*p >> kProbAdapt));
    }
    while (range_ < (1u << 24)) {
      range_ <<= 8;
      shift_low();
    }
  }
  // Flushes and returns the payload. The decoder's reads then match byte for byte (§7.1).
  std::vector<uint8_t> finish();
  // Bytes that no later bin can change: a prefix of what finish() will return.
  size_t settled() const { return out_.size(); }
  // Bytes a decoder reads to decode every bin so far: the settled ones, the carry-pending ones, and
  // the four a decoder's 32-bit code register holds beyond them (§7.1).
  uint64_t written() const { return out_.size() + cache_size_ - (first_ ? 1 : 0) + 4; }
  // Stops without flushing and returns the settled bytes.
  std::vector<uint8_t> settled_bytes() { return std::move(out_); }

 private:
  void shift_low();
  uint64_t low_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
  uint8_t cache_ = 0;
  uint64_t cache_size_ = 1;
  bool first_ = true;
  std::vector<uint8_t> out_;
};

struct EncodedChannel {
  // Complete: the lossless payload. Otherwise the first bytes of it, more than the limit
  // encode_channel was given. Either way any prefix is a valid payload.
  std::vector<uint8_t> bytes;
  int top_plane = 0;
  bool complete = true;
  // written() after each pass coded in full, pass p = (top_plane - 1 - plane) * subbands + subband:
  // the bytes that decode the channel to the end of that pass.
  std::vector<uint32_t> pass_bytes;
};

// Encodes n*n coefficients (interleaved layout). `prm.top_plane` is ignored and computed.
// Stops once more than `limit` bytes are settled (out->complete false): an encoder that will cut
// the payload to at most `limit` bytes needs no more. Returns kRangeOverflow if a shifted
// magnitude reaches 2^30.
Status encode_channel(const Coef* coefs, const ChannelParams& prm, EncodedChannel* out,
                      size_t limit = SIZE_MAX);

// The magnitudes encode_channel codes, each |c| << its subband's shift, n*n of them into out (in
// no particular order): what the bit-plane coder spends its bits on, most significant first, for
// estimating a channel's cost before coding it.
void coded_magnitudes(const Coef* coefs, const ChannelParams& prm, uint64_t* out);

}  // namespace gv
