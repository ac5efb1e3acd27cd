// High-level-synthesis kernels (hls/): the widths every kernel shares, each from the formula of
// the model it mirrors (model/common.hpp), the saturations, and the two-entry output queue that
// lets a kernel take a beat and give one in the same clock with registered handshakes.
//
// The port protocol is the RTL kernels' (rtl/gv_assert.svh): a beat moves at a rising clock
// edge where valid and ready are both high; valid and the data are held until then; in_ready and
// out_valid are registered (written by the process, so they change only at an edge).
//
// Everything here is in Accellera's synthesizable subset of SystemC (hls/README.md): SC_CTHREAD
// processes, sc_int/sc_uint of static widths, fixed-size arrays, loops with static bounds, no
// dynamic memory, pointers, recursion, floating point or exceptions. tests/hls/subset_check.py
// enforces it on every declaration in namespace gv::hls.
#pragma once

#include <systemc.h>

#include "model/common.hpp"

namespace gv::hls {

// A decoded sample: B <= kMaxBitDepth bits (§2).
inline constexpr int kSampleBits = kMaxBitDepth;  // 16
// The idwt datapath word: every lifting result lies in [-2^(B+7), 2^(B+7) - 1] (§5.3), B + 8 bits.
inline constexpr int kCoefBits = kMaxBitDepth + kDatapathHeadroom + 1;  // 24
// A Q0.8 patch weight, 0..kWeightOne (§6.2).
inline constexpr int kWeightBits = kWeightShift + 1;  // 9
// Bits of an unsigned count 0..n: ceil(log2(n + 1)), at least 1.
constexpr int bits_for(int n) {
  for (int b = 1; b < 31; ++b)
    if ((1 << b) > n) return b;
  return 31;
}

// Saturation of a wide value to the B-bit signed range of §2 (B = bit_depth, taken into
// kMinBitDepth..kSampleBits).
template <int W>
inline sc_int<kSampleBits> saturate(const sc_int<W>& v, const sc_uint<5>& bit_depth) {
  const int b = bit_depth < kMinBitDepth ? kMinBitDepth : (bit_depth > kSampleBits ? kSampleBits : int(bit_depth));
  const sc_int<W> hi = (sc_int<W>(1) << (b - 1)) - 1;
  const sc_int<W> lo = -(sc_int<W>(1) << (b - 1));
  return v > hi ? sc_int<kSampleBits>(hi) : (v < lo ? sc_int<kSampleBits>(lo) : sc_int<kSampleBits>(v));
}

// The patch mix of affine and blend (§10.2, §11): (sum_k w_k y_k + 2^7) >> 8 over a sample's
// four weight entries; |sum| < 4 * 2^9 * 2^15. A global beat has one entry of weight 1.0.
inline constexpr int kMixBits = kSampleBits + kWeightBits + 2;  // 27
inline sc_int<kSampleBits> mix(const sc_int<kSampleBits> (&y)[kWeightsPerSample],
                               const sc_uint<kWeightBits> (&w)[kWeightsPerSample]) {
  sc_int<kMixBits> acc = kWeightOne / 2;
  for (int k = 0; k < kWeightsPerSample; ++k) acc += sc_int<kMixBits>(w[k]) * y[k];
  return sc_int<kSampleBits>(acc >> kWeightShift);
}

// A beat's four weight entries (docs/registers.md, the kernels' in_patch and in_weight): entry k's
// patch at bits k*PatchBits, its weight at bits k*kWeightBits; a global beat is one entry, patch
// 0 with weight 1.0.
template <int PatchBits>
inline void entries(bool global, const sc_uint<kWeightsPerSample * PatchBits>& patches,
                    const sc_uint<kWeightsPerSample * kWeightBits>& weights, int (&patch)[kWeightsPerSample],
                    sc_uint<kWeightBits> (&weight)[kWeightsPerSample]) {
  for (int k = 0; k < kWeightsPerSample; ++k) {
    patch[k] = global ? 0 : static_cast<int>(patches.range(k * PatchBits + PatchBits - 1, k * PatchBits));
    weight[k] = global ? (k == 0 ? kWeightOne : 0) : static_cast<int>(weights.range(k * kWeightBits + kWeightBits - 1, k * kWeightBits));
  }
}

// The output register of a kernel, two entries deep: with in_ready = (entries < 2) registered,
// a result computed at an edge always has room, and with the output always ready the kernel
// takes one beat and gives one every clock. (An HLS tool's handshake channel of depth 2.)
template <class T>
struct OutQueue {
  T data[2];
  sc_uint<2> count;
  void clear() {
    count = 0;
    data[0] = T();
    data[1] = T();
  }
  bool has_room() const { return count < 2; }
  void pop() {
    data[0] = data[1];
    count = count - 1;
  }
  void push(const T& v) {
    data[count == 0 ? 0 : 1] = v;
    count = count + 1;
  }
};

}  // namespace gv::hls
