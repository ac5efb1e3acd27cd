// The SystemC bench of the two patch kernels, `affine` and `blend` (tests/hls): the HLS kernel
// (hls/affine.hpp, hls/blend.hpp) and the RTL kernel verilated with --sc (rtl/affine.sv,
// rtl/blend.sv) on one clock. A job resets both, writes the same coefficient words into both
// tables (one a clock), streams the same sample beats into each under one output back-pressure,
// and collects each one's results. Samples per beat: three (affine's x0..x2) or two (blend's
// P0, P1); each test file binds those ports (bind_samples).
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "model/common.hpp"
#include "model/weights.hpp"
#include "tests/hls/bench.hpp"

namespace gv::test {

struct CoefWord {
  int patch, chan, sel;
  int64_t value;
};
template <int NIn>
struct PatchBeat {
  int chan;
  Sample x[NIn];
  uint32_t patch;   // four 8-bit patch indices, entry k at bits 8k
  uint64_t weight;  // four 9-bit weights, entry k at bits 9k
};
inline void pack_entries(const WeightEntry* w, uint32_t* patch, uint64_t* weight) {
  *patch = 0;
  *weight = 0;
  for (int k = 0; k < kWeightsPerSample; ++k) {
    *patch |= static_cast<uint32_t>(w[k].patch) << (8 * k);
    *weight |= static_cast<uint64_t>(w[k].weight) << (9 * k);
  }
}

template <class Hls, class Rtl, int NIn>
struct PatchBench : BenchBase {
  static constexpr int kPatchBits = 8;
  // The HLS kernel's signals.
  sc_signal<sc_uint<5>> h_frac, h_bit_depth;
  sc_signal<bool> h_global, h_coef_we, h_in_valid, h_in_ready, h_out_valid;
  sc_signal<sc_uint<kPatchBits>> h_coef_patch;
  sc_signal<sc_uint<2>> h_coef_chan, h_coef_sel, h_in_chan;
  sc_signal<sc_int<64>> h_coef_data;
  sc_signal<sc_int<hls::kSampleBits>> h_in[NIn], h_out_data;
  sc_signal<sc_uint<kWeightsPerSample * kPatchBits>> h_in_patch;
  sc_signal<sc_uint<kWeightsPerSample * hls::kWeightBits>> h_in_weight;
  // The RTL kernel's (Verilator's port types).
  sc_signal<uint32_t> r_frac, r_bit_depth, r_coef_patch, r_coef_chan, r_coef_sel, r_in_chan, r_in[NIn], r_in_patch,
      r_out_data;
  sc_signal<bool> r_global, r_coef_we, r_in_valid, r_in_ready, r_out_valid;
  sc_signal<uint64_t> r_coef_data, r_in_weight;
  Hls hls{"hls"};
  Rtl rtl{"rtl"};

  explicit PatchBench(sc_module_name name) : BenchBase(name) {
    hls.clk(clock);
    hls.rst_n(rst_n);
    hls.frac(h_frac);
    hls.bit_depth(h_bit_depth);
    hls.global(h_global);
    hls.coef_we(h_coef_we);
    hls.coef_patch(h_coef_patch);
    hls.coef_chan(h_coef_chan);
    hls.coef_sel(h_coef_sel);
    hls.coef_data(h_coef_data);
    hls.in_valid(h_in_valid);
    hls.in_ready(h_in_ready);
    hls.in_chan(h_in_chan);
    hls.in_patch(h_in_patch);
    hls.in_weight(h_in_weight);
    hls.out_valid(h_out_valid);
    hls.out_ready(out_ready);
    hls.out_data(h_out_data);
    rtl.clk_i(clock);
    rtl.rst_ni(rst_n);
    rtl.frac_i(r_frac);
    rtl.bit_depth_i(r_bit_depth);
    rtl.global_i(r_global);
    rtl.coef_we_i(r_coef_we);
    rtl.coef_patch_i(r_coef_patch);
    rtl.coef_chan_i(r_coef_chan);
    rtl.coef_sel_i(r_coef_sel);
    rtl.coef_data_i(r_coef_data);
    rtl.in_valid_i(r_in_valid);
    rtl.in_ready_o(r_in_ready);
    rtl.in_chan_i(r_in_chan);
    rtl.in_patch_i(r_in_patch);
    rtl.in_weight_i(r_in_weight);
    rtl.out_valid_o(r_out_valid);
    rtl.out_ready_i(out_ready);
    rtl.out_data_o(r_out_data);
    bind_samples(*this);
  }
  void idle() override {
    h_in_valid = false;
    r_in_valid = false;
    h_coef_we = false;
    r_coef_we = false;
  }

  // Resets both kernels, configures them, writes `words` into both tables and streams `beats`,
  // the output ready with probability `ready`. Results into hy and ry; clocks into ch and cr.
  void run(int frac, int bit_depth, bool global, const std::vector<CoefWord>& words,
           const std::vector<PatchBeat<NIn>>& beats, double ready, std::mt19937& rng, std::vector<Sample>& hy,
           std::vector<Sample>& ry, uint64_t& ch, uint64_t& cr) {
    h_frac = frac;
    r_frac = frac;
    h_bit_depth = bit_depth;
    r_bit_depth = bit_depth;
    h_global = global;
    r_global = global;
    reset();
    for (const CoefWord& w : words) {
      h_coef_we = true;
      r_coef_we = true;
      h_coef_patch = w.patch;
      r_coef_patch = w.patch;
      h_coef_chan = w.chan;
      r_coef_chan = w.chan;
      h_coef_sel = w.sel;
      r_coef_sel = w.sel;
      h_coef_data = w.value;
      r_coef_data = static_cast<uint64_t>(w.value);
      tick();
    }
    h_coef_we = false;
    r_coef_we = false;
    tick();
    const size_t total = beats.size();
    hy.assign(total, 0);
    ry.assign(total, 0);
    Lane h, r;
    std::bernoulli_distribution rdy(ready);
    bool ready_q = false;
    const uint64_t limit = now + 64 * total + 1000;
    while ((h.got < total || r.got < total) && now < limit) {
      h.edge(h_in_ready.read(), h_out_valid.read(), ready_q, now,
             [&](size_t k) { hy[k] = static_cast<Sample>(h_out_data.read().to_int()); });
      r.edge(r_in_ready.read(), r_out_valid.read(), ready_q, now,
             [&](size_t k) { ry[k] = static_cast<Sample>(r_out_data.read()); });
      ready_q = rdy(rng);
      out_ready = ready_q;
      h.valid = h.sent < total;
      h_in_valid = h.valid;
      if (h.valid) {
        const PatchBeat<NIn>& b = beats[h.sent];
        h_in_chan = b.chan;
        for (int j = 0; j < NIn; ++j) h_in[j] = b.x[j];
        h_in_patch = b.patch;
        h_in_weight = b.weight;
      }
      r.valid = r.sent < total;
      r_in_valid = r.valid;
      if (r.valid) {
        const PatchBeat<NIn>& b = beats[r.sent];
        r_in_chan = static_cast<uint32_t>(b.chan);
        for (int j = 0; j < NIn; ++j) r_in[j] = static_cast<uint32_t>(static_cast<uint16_t>(b.x[j]));
        r_in_patch = b.patch;
        r_in_weight = b.weight;
      }
      tick();
    }
    h_in_valid = false;
    r_in_valid = false;
    if (h.got < total || r.got < total)
      ADD_FAILURE() << "stalled: HLS gave " << h.got << ", RTL " << r.got << " of " << total << " samples";
    ch = h.cycles();
    cr = r.cycles();
  }
};

// Beat k of a channel-major stream over n x n planes: channel k / n^2, sample k % n^2. Compares
// both kernels' results with the model's planes and reports the first difference.
inline bool compare_planes(const char* kernel, const std::string& what, int n, const std::vector<Sample> want[kChannels],
                           const std::vector<Sample>& hy, const std::vector<Sample>& ry) {
  const size_t area = static_cast<size_t>(n) * n;
  for (size_t k = 0; k < hy.size(); ++k) {
    const int ch = static_cast<int>(k / area);
    const size_t i = k % area;
    if (hy[k] != want[ch][i] || ry[k] != want[ch][i]) {
      ADD_FAILURE() << "kernel " << kernel << " (" << what << "), channel " << ch << ", sample " << i << " (row " << i / n
                    << ", col " << i % n << "): model " << want[ch][i] << ", HLS " << hy[k] << ", RTL " << ry[k];
      return false;
    }
  }
  return true;
}

}  // namespace gv::test
