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
  std::vector<uint8_t> bytes;
  int top_plane = 0;
  // bytes.size() is the lossless length; any prefix is a valid payload.
};

// Encodes n*n coefficients (interleaved layout). `prm.top_plane` is ignored and computed.
// Returns kRangeOverflow if a shifted magnitude reaches 2^30.
Status encode_channel(const Coef* coefs, const ChannelParams& prm, EncodedChannel* out);

// The magnitudes encode_channel codes, each |c| << its subband's shift, n*n of them into out (in
// no particular order): what the bit-plane coder spends its bits on, most significant first, for
// estimating a channel's cost before coding it.
void coded_magnitudes(const Coef* coefs, const ChannelParams& prm, uint64_t* out);

}  // namespace gv
