// gv encoder half: range encoder and embedded bit-plane encoder, the exact duals of entropy.hpp.
#pragma once

#include <vector>

#include "entropy.hpp"

namespace gv {

class RangeEncoder {
 public:
  void bin(uint16_t* p, int bit);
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

}  // namespace gv
