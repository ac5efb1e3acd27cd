// gv reference model: shared types, limits and status codes (docs/bitstream.md §2).
//
// Everything in model/ except the *_enc.cpp files is freestanding-safe: no heap, no exceptions,
// no floating point in any decoded sample. The firmware compiles these files as they are.
#pragma once

#include <stddef.h>
#include <stdint.h>

namespace gv {

using Sample = int16_t;  // one decoded geometry-image sample (one channel), B <= 16 bits
using Coef = int32_t;    // wavelet coefficient / idwt datapath word

inline constexpr int kChannels = 3;
inline constexpr int kMinGrid = 3;
inline constexpr int kMaxGrid = 4097;      // perimeter 4(N-1) must fit in u16
inline constexpr int kMaxLevels = 12;
inline constexpr int kMinBitDepth = 8;
inline constexpr int kMaxBitDepth = 16;
inline constexpr int kMaxShift = 6;        // subband weight shift (docs/bitstream.md §4.4)
inline constexpr int kMaxTopPlane = 30;    // |coded magnitude| < 2^30
inline constexpr int kMaxPatchGrid = 16;   // P <= 16, so at most 256 patches
inline constexpr int kWeightsPerSample = 4;  // K: patch weights kept per sample (§6.2)
inline constexpr int kWeightOne = 256;       // Q0.8 weights, 256 == 1.0
inline constexpr int kWeightShift = 8;       // log2(kWeightOne)
inline constexpr int kMaxGroupSize = 16;
// Fixed-point fractions of the frame header (§6.2): F of affine, Fb of blend.
inline constexpr int kMinAffineFrac = 8, kMaxAffineFrac = 24;
inline constexpr int kMinBlendFrac = 6, kMaxBlendFrac = 16;
inline constexpr uint32_t kMaxPacketPayload = 1u << 28;

// idwt datapath: every lifting result is clamped to [-2^(B+7), 2^(B+7)-1] (§5.3).
inline constexpr int kDatapathHeadroom = 7;

enum class Status : uint8_t {
  kOk = 0,
  kTruncated,         // input ended inside a syntax element
  kBadSync,           // packet does not start with the sync word
  kBadCrc,            // packet CRC-32 mismatch
  kBadPacketType,
  kBadVersion,
  kBadGrid,           // N, L or their relation out of range
  kBadFilter,
  kBadBitDepth,
  kBadShift,
  kBadDequant,       // dequantization exponent out of range
  kBadPatchGrid,
  kBadOverlap,
  kBadWeightTable,
  kBadStitch,         // stitch sideband out of range or overlapping
  kBadFrameType,
  kBadReference,      // referenced frame not in the reference buffer
  kBadTransform,      // transform/blend mode or precision out of range
  kBadCoefficient,    // an affine/blend coefficient outside its legal range
  kBadTopPlane,
  kBadPayloadLength,
  kBadIndex,
  kNoSequenceHeader,
  kWorkspaceTooSmall,
  kRangeOverflow,     // forward transform left the idwt datapath range (encoder side)
  kHardwareFault,     // a decoder core reported an error or did not finish (firmware side)
  kLimitExceeded,     // the stream asks for more than the decoding application allows (§13.1)
  kBadMesh,           // the mesh header of the original-connectivity layer (§17.1)
  kBadVertices,       // a vertex packet of the original-connectivity layer (§17.2)
};

// Short fixed English text per status, naming the syntax element at fault.
const char* status_text(Status s);

// The filter ids of the sequence header (§4.2, docs/wavelets.md).
enum class Filter : uint8_t { kLeGall53 = 0, kDD97 = 1, kDD137 = 2 };
inline constexpr int kFilterCount = 3;

enum class FrameType : uint8_t { kI = 0, kP = 1, kB = 2 };
enum class TransformMode : uint8_t { kIdentity = 0, kGlobal = 1, kLocal = 2 };
enum class BlendMode : uint8_t { kGlobal = 0, kLocal = 1 };

inline constexpr int sample_min(int bit_depth) { return -(1 << (bit_depth - 1)); }
inline constexpr int sample_max(int bit_depth) { return (1 << (bit_depth - 1)) - 1; }

inline constexpr int64_t clamp64(int64_t v, int64_t lo, int64_t hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}
inline constexpr int32_t clamp32(int32_t v, int32_t lo, int32_t hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

// Grid side after skipping `lod` finest wavelet levels.
inline constexpr int lod_size(int n, int lod) { return ((n - 1) >> lod) + 1; }

// Lays consecutive regions out in one buffer, each at a multiple of `align` (a power of two):
// offset() returns where the next region of `bytes` starts; take() the same as a pointer into
// `base`. With base == nullptr take() only measures. The allocation-free layouts of the decoder
// workspace and of the firmware's shared memory.
struct Carver {
  uint8_t* base = nullptr;
  size_t align = 64;
  size_t used = 0;
  size_t offset(size_t bytes) {
    const size_t at = (used + align - 1) & ~(align - 1);
    used = at + bytes;
    return at;
  }
  template <typename T>
  T* take(size_t count) {
    const size_t at = offset(count * sizeof(T));
    return base ? reinterpret_cast<T*>(base + at) : nullptr;
  }
};

}  // namespace gv
