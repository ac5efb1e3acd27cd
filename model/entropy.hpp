// gv reference model: adaptive binary range coder and the embedded bit-plane coder of each
// channel's wavelet coefficients (docs/bitstream.md §7).
//
// The bit-plane coder is a quadtree set-partitioning coder in the family of SPECK/EZBC
// (Islam & Pearlman 1999; Hsiang & Woods 2000), chosen over SPIHT because its sets are plain
// rectangles, so it works unchanged on the odd c*2^L+1 subbands of geometry images. The thesis
// (section 6.2) used EZW with arithmetic coding for the same embedded property.
#pragma once

#include "common.hpp"

namespace gv {

// Adaptive bit model: probability of a 0 in Q0.11, 11-bit, adapted with shift 5.
inline constexpr int kProbBits = 11;
inline constexpr uint16_t kProbInit = 1u << (kProbBits - 1);  // 0.5, round(2^11 * 0.5)
inline constexpr int kProbAdapt = 5;

class RangeDecoder {
 public:
  RangeDecoder(const uint8_t* data, size_t len);
  // False once a renormalization needed a byte past the end: every bin decoded before that
  // equals the bin the full payload gives (prefix property, §7.1).
  bool live() const { return live_; }
  // Decodes one bin with adaptive probability *p. Only call while live().
  int bin(uint16_t* p);
  size_t bytes_read() const { return pos_; }

 private:
  const uint8_t* d_;
  size_t n_;
  size_t pos_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
  uint32_t code_ = 0;
  bool live_ = true;
};

// One subband of the in-place (interleaved) wavelet layout, §5.4.
struct Subband {
  int level;        // 1 = finest; the LL band carries level L
  int orient;       // 0 = LL, 1 = HL (x high), 2 = LH (y high), 3 = HH
  int row0, col0;   // first grid position
  int step;         // grid distance between neighbouring coefficients (2^level)
  int rows, cols;   // size of the subband rectangle
};

inline constexpr int subband_count(int levels) { return 3 * levels + 1; }

// The adaptive contexts of one channel payload (§7.2), shared by the decoder and the encoder.
inline constexpr int kMaxSubbands = 3 * kMaxLevels + 1;
inline constexpr int kSetContexts = 16;
struct BitplaneContexts {
  uint16_t set[kMaxSubbands][kSetContexts];
  uint16_t leaf[kMaxSubbands][3];
  uint16_t sign[kMaxSubbands];
  uint16_t ref[kMaxSubbands][2];
  void reset() {
    uint16_t* p = &set[0][0];
    for (size_t i = 0; i < sizeof(*this) / sizeof(uint16_t); ++i) p[i] = kProbInit;
  }
};
// Subband `index` in coding order: LL_L, then HL_l, LH_l, HH_l for l = L..1.
Subband subband_at(int n, int levels, int index);

// Bytes of scratch the bit-plane decoder needs for an n x n grid with `levels` levels.
size_t entropy_workspace_bytes(int n, int levels);

struct ChannelParams {
  int n;                  // grid side N
  int levels;             // L
  int bit_depth;          // B
  const uint8_t* shifts;  // L+1 subband weight shifts, §4.4
  int top_plane;          // number of coded bit planes, 0..30
};

struct ChannelStats {
  uint32_t bins = 0;          // bins decoded
  int planes_complete = 0;    // bit planes decoded to the end
  bool exhausted = false;     // payload ended before the last plane
};

// Decodes one channel's embedded payload into `out` (n*n coefficients, interleaved layout).
// Never reads outside payload[0, len) or work[0, work_len). A payload cut at any byte decodes.
Status decode_channel(const uint8_t* payload, size_t len, const ChannelParams& prm, Coef* out,
                      uint8_t* work, size_t work_len, ChannelStats* stats);

}  // namespace gv
