// Kernel `blend` for high-level synthesis: the B-frame predictor of §11 as rtl/blend.sv computes
// it, one channel-sample per clock, in SystemC's synthesizable subset.
//   y_k = sat((alpha_c P0 + beta_c P1 + b_c) >> Fb)   for each entry k (its patch's row)
//   out = (sum_k w_k y_k + 128) >> 8                  (a global beat: patch 0, weight 256)
// b_c = (gamma_c << (Fb - Fg)) + 2^(Fb-1), folded by the firmware (model/blend.cpp, blend_bias).
// Ports and coefficient words are the RTL kernel's: sel 0 alpha, 1 beta, 2 b.
#pragma once

#include "hls/common.hpp"

namespace gv::hls {

// |alpha|, |beta| < 2^(Fb+2) with Fb <= 16 (§6.2): 19 bits and the sign.
inline constexpr int kBlendCoefBits = kMaxBlendFrac + 2 + 1;  // 19
// |gamma| < 2^(B+1+Fg), so |gamma << (Fb - Fg)| < 2^(B+1+Fb) = 2^33, plus 2^(Fb-1): 34 bits and
// the sign; the sum |alpha P0| + |beta P1| + |b| < 2 * 2^33 + 2^33 + 2^15 < 2^35.
inline constexpr int kBlendBiasBits = kMaxBitDepth + 1 + kMaxBlendFrac + 2;  // 35
inline constexpr int kBlendSumBits = kBlendBiasBits + 1;                     // 36

template <int PatchBits = 8>
struct Blend : sc_module {
  static constexpr int kPatches = 1 << PatchBits;
  using Sample = sc_int<kSampleBits>;

  sc_in_clk clk;
  sc_in<bool> rst_n;
  sc_in<sc_uint<5>> frac;       // Fb
  sc_in<sc_uint<5>> bit_depth;  // B: outputs saturate to B bits
  sc_in<bool> global;
  sc_in<bool> coef_we;
  sc_in<sc_uint<PatchBits>> coef_patch;
  sc_in<sc_uint<2>> coef_chan;  // 3 is ignored
  sc_in<sc_uint<2>> coef_sel;   // 3 is ignored
  sc_in<sc_int<64>> coef_data;
  sc_in<bool> in_valid;
  sc_out<bool> in_ready;
  sc_in<sc_uint<2>> in_chan;  // 3 is taken as 2
  sc_in<Sample> in_p0, in_p1;
  sc_in<sc_uint<kWeightsPerSample * PatchBits>> in_patch;
  sc_in<sc_uint<kWeightsPerSample * kWeightBits>> in_weight;
  sc_out<bool> out_valid;
  sc_in<bool> out_ready;
  sc_out<Sample> out_data;

  SC_HAS_PROCESS(Blend);
  explicit Blend(sc_module_name name) : sc_module(name) {
    SC_CTHREAD(run, clk.pos());
    reset_signal_is(rst_n, false);
  }

 private:
  sc_int<kBlendCoefBits> alpha_[kPatches][kChannels], beta_[kPatches][kChannels];
  sc_int<kBlendBiasBits> b_[kPatches][kChannels];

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
        if (sel == 0) alpha_[p][c] = coef_data.read();
        else if (sel == 1) beta_[p][c] = coef_data.read();
        else if (sel == 2) b_[p][c] = coef_data.read();
      }
      const bool took = q.count > 0 && out_ready.read();
      const bool got = ready && in_valid.read();
      if (took) q.pop();
      if (got) {
        const int c = in_chan.read() > 2 ? 2 : static_cast<int>(in_chan.read());
        const Sample p0 = in_p0.read(), p1 = in_p1.read();
        int patch[kWeightsPerSample];
        sc_uint<kWeightBits> w[kWeightsPerSample];
        entries<PatchBits>(global.read(), in_patch.read(), in_weight.read(), patch, w);
        Sample y[kWeightsPerSample];
        for (int k = 0; k < kWeightsPerSample; ++k) {
          const int p = patch[k];
          const sc_int<kBlendSumBits> v = alpha_[p][c] * p0 + beta_[p][c] * p1 + b_[p][c];
          y[k] = saturate<kBlendSumBits>(v >> frac.read(), bit_depth.read());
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
