// Kernel `affine` for high-level synthesis: the P-frame predictor of §10 as rtl/affine.sv
// computes it, one channel-sample per clock, in SystemC's synthesizable subset.
//   y_k = sat((a_c0 x0 + a_c1 x1 + a_c2 x2 + b_c) >> F)   for each entry k (its patch's row)
//   out = (sum_k w_k y_k + 128) >> 8                      (a global beat: patch 0, weight 256)
// b_c is the per-patch constant the firmware folds (model/affine.cpp, affine_bias). Ports and
// coefficient words are the RTL kernel's: sel 0..2 write a_c0..a_c2, sel 3 writes b_c.
#pragma once

#include "hls/common.hpp"

namespace gv::hls {

// |a| < 2^(F+4) with F <= 24 (§6.2): 29 bits with the sign.
inline constexpr int kAffineCoefBits = kMaxAffineFrac + 4 + 1;  // 29
// |b_c| < 3 * 2^28 * 2^15 + 2^39 + 2^41 + 2^23 < 2^46 (rtl/affine.sv), and the row's sum
// |a x| * 3 + b < 2^46 + 3 * 2^43 < 2^47: 48 bits with the sign.
inline constexpr int kAffineBiasBits = 47;
inline constexpr int kAffineSumBits = 48;

template <int PatchBits = 8>
struct Affine : sc_module {
  static constexpr int kPatches = 1 << PatchBits;
  using Sample = sc_int<kSampleBits>;

  sc_in_clk clk;
  sc_in<bool> rst_n;
  sc_in<sc_uint<5>> frac;       // F
  sc_in<sc_uint<5>> bit_depth;  // B: outputs saturate to B bits
  sc_in<bool> global;
  sc_in<bool> coef_we;
  sc_in<sc_uint<PatchBits>> coef_patch;
  sc_in<sc_uint<2>> coef_chan;  // 3 is ignored
  sc_in<sc_uint<2>> coef_sel;
  sc_in<sc_int<64>> coef_data;
  sc_in<bool> in_valid;
  sc_out<bool> in_ready;
  sc_in<sc_uint<2>> in_chan;  // 3 is taken as 2
  sc_in<Sample> in_x0, in_x1, in_x2;
  sc_in<sc_uint<kWeightsPerSample * PatchBits>> in_patch;
  sc_in<sc_uint<kWeightsPerSample * kWeightBits>> in_weight;
  sc_out<bool> out_valid;
  sc_in<bool> out_ready;
  sc_out<Sample> out_data;

  SC_HAS_PROCESS(Affine);
  explicit Affine(sc_module_name name) : sc_module(name) {
    SC_CTHREAD(run, clk.pos());
    reset_signal_is(rst_n, false);
  }

 private:
  sc_int<kAffineCoefBits> a_[kPatches][kChannels][kChannels];  // [patch][output channel][input]
  sc_int<kAffineBiasBits> b_[kPatches][kChannels];

  void run() {
    OutQueue<Sample> q;
    q.clear();
    bool ready = false;
    in_ready.write(false);
    out_valid.write(false);
    out_data.write(0);
    wait();
    while (true) {
      if (coef_we.read() && coef_chan.read() < kChannels) {
        const int p = coef_patch.read(), c = coef_chan.read(), sel = coef_sel.read();
        if (sel == 3) b_[p][c] = coef_data.read();
        else a_[p][c][sel] = coef_data.read();
      }
      const bool took = q.count > 0 && out_ready.read();
      const bool got = ready && in_valid.read();
      if (took) q.pop();
      if (got) {
        const int c = in_chan.read() > 2 ? 2 : static_cast<int>(in_chan.read());
        const sc_int<kSampleBits> x[kChannels] = {in_x0.read(), in_x1.read(), in_x2.read()};
        int patch[kWeightsPerSample];
        sc_uint<kWeightBits> w[kWeightsPerSample];
        entries<PatchBits>(global.read(), in_patch.read(), in_weight.read(), patch, w);
        Sample y[kWeightsPerSample];
        for (int k = 0; k < kWeightsPerSample; ++k) {
          const int p = patch[k];
          sc_int<kAffineSumBits> v = b_[p][c];
          for (int j = 0; j < kChannels; ++j) v += a_[p][c][j] * x[j];
          y[k] = saturate<kAffineSumBits>(v >> frac.read(), bit_depth.read());
        }
        q.push(mix(y, w));
      }
      ready = q.count < 2;
      in_ready.write(ready);
      out_valid.write(q.count > 0);
      out_data.write(q.data[0]);
      wait();
    }
  }
};

}  // namespace gv::hls
