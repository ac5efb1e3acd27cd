// Shared co-simulation plumbing for tests/cosim: one VerilatedContext per test with randReset(2)
// (random initial state flushes out reset bugs), idle inputs through reset, clocking, and the
// weight entries of kernels affine and blend, and the output check of their streams.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <numeric>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "model/weights.hpp"
#include "verilated.h"

namespace gv {

template <class V>
struct Harness {
  std::unique_ptr<VerilatedContext> ctx;
  std::unique_ptr<V> dut;
  uint64_t cycles = 0;
  // `idle` sets the inputs to a quiet state before reset (randReset would randomise them).
  template <class Idle>
  explicit Harness(Idle idle) : ctx(new VerilatedContext) {
    ctx->randReset(2);
    dut.reset(new V(ctx.get()));
    idle(*dut);
    dut->clk_i = 0;
    dut->rst_ni = 0;
    dut->eval();
    for (int i = 0; i < 4; ++i) tick();
    dut->rst_ni = 1;
    tick();
  }
  ~Harness() { dut->final(); }
  void tick() {
    dut->clk_i = 1;
    dut->eval();
    dut->clk_i = 0;
    dut->eval();
    ++cycles;
  }
  // Streams `total` input beats and takes `total` output beats, with the output ready at random
  // with probability `ready`. set(k) drives input beat k; take(k) checks output beat k (read from
  // *dut) and returns false to stop at a mismatch. Returns the cycles used, or 0 after a failure.
  template <class Set, class Take>
  uint64_t stream(size_t total, double ready, std::mt19937& rng, Set set, Take take) {
    size_t sent = 0, got = 0;
    const uint64_t start = cycles;
    std::bernoulli_distribution rdy(ready);
    while (got < total) {
      if (cycles - start > 64 * total + 1000) {
        ADD_FAILURE() << "stalled at output " << got << " of " << total;
        return 0;
      }
      dut->in_valid_i = sent < total;
      if (sent < total) set(sent);
      dut->out_ready_i = rdy(rng);
      dut->eval();
      const bool give = dut->in_valid_i && dut->in_ready_o, out = dut->out_valid_o && dut->out_ready_i;
      if (out && !take(got)) return 0;
      tick();
      if (give) ++sent;
      if (out) ++got;
    }
    dut->in_valid_i = 0;
    return cycles - start;
  }
};

// Four entries per sample over `count` patches, weights a random partition of 256.
inline std::vector<WeightEntry> random_weights(int area, int count, std::mt19937& rng) {
  std::vector<WeightEntry> w(static_cast<size_t>(area) * 4);
  for (int i = 0; i < area; ++i) {
    int left = 256;
    for (int k = 0; k < 4; ++k) {
      const int wk = k == 3 ? left : static_cast<int>(rng() % (left + 1));
      left -= wk;
      w[static_cast<size_t>(i) * 4 + k] = WeightEntry{static_cast<uint16_t>(wk), static_cast<uint8_t>(rng() % count), 0};
    }
  }
  return w;
}

// Affine transforms (count x 12: a00 a01 a02 d0 ...) within the ranges of bitstream.md §6.2: the
// linear part the identity plus N(0, spread), the translation N(0, 20000) samples, clamped to
// |a| < 2^(F+4) and |d| < 2^(17+Ft).
inline std::vector<int32_t> random_affine(int count, int frac, int tfrac, double spread, std::mt19937& rng) {
  std::normal_distribution<double> nd(0, spread);
  std::vector<int32_t> coef(static_cast<size_t>(count) * 12);
  for (int p = 0; p < count; ++p)
    for (int k = 0; k < 12; ++k) {
      const bool tr = k % 4 == 3;
      const double lim = std::ldexp(1.0, tr ? 16 + 1 + tfrac : frac + 4) - 1;
      const double v = tr ? nd(rng) * 20000 * std::ldexp(1.0, tfrac) : std::ldexp((k / 4 == k % 4 ? 1.0 : 0.0) + nd(rng), frac);
      coef[static_cast<size_t>(p) * 12 + k] = static_cast<int32_t>(std::clamp(std::round(v), -lim, lim));
    }
  return coef;
}

// Blends (count x 9: alpha_x beta_x gamma_x ...) within the ranges of bitstream.md §6.2: alpha and
// beta near one half, or (saturate) anywhere in |alpha|, |beta| < 2^(Fb+2), so alpha + beta goes
// far past 1; gamma anywhere in |gamma| < 2^(15+Fg).
inline std::vector<int32_t> random_blend(int count, int frac, int gfrac, bool saturate, std::mt19937& rng) {
  std::vector<int32_t> coef(static_cast<size_t>(count) * 9);
  const int lim_ab = (1 << (frac + 2)) - 1;
  for (int p = 0; p < count; ++p)
    for (int k = 0; k < 9; ++k) {
      int32_t& c = coef[static_cast<size_t>(p) * 9 + k];
      if (k % 3 == 2) c = static_cast<int32_t>(rng() % (1u << (16 + gfrac))) - (1 << (15 + gfrac));
      else if (saturate) c = static_cast<int32_t>(rng() % (2u * lim_ab + 1)) - lim_ab;
      else c = (1 << (frac - 1)) + static_cast<int32_t>(rng() % (1u << (frac - 2))) - (1 << (frac - 3));
    }
  return coef;
}

// Stitch groups over distinct samples of a plane of `area`: pairs, or with probability `nonpair`
// 3..16 members (as in real tables, pairs most often). start has groups + 1 entries.
inline void random_stitch_groups(int groups, double nonpair, int area, std::mt19937& rng, std::vector<uint32_t>& start,
                                 std::vector<uint32_t>& member) {
  std::vector<uint32_t> perm(static_cast<size_t>(area));
  std::iota(perm.begin(), perm.end(), 0u);
  std::shuffle(perm.begin(), perm.end(), rng);
  start.assign(1, 0);
  member.clear();
  size_t used = 0;
  for (int g = 0; g < groups; ++g) {
    const int size = std::uniform_real_distribution<double>(0, 1)(rng) < nonpair ? 3 + static_cast<int>(rng() % 14) : 2;
    for (int k = 0; k < size; ++k) member.push_back(perm[used++]);
    start.push_back(static_cast<uint32_t>(member.size()));
  }
}

// The clocks kernel affine or blend takes for a stream with the output always ready, less its
// pipeline latency: one per beat, or with Serial = 1 (rtl/patch_serial.sv) terms + 1 per weight
// entry evaluated, entry 0 always and the others when their weight is not 0 (global: entry 0).
inline uint64_t issue_clocks(const std::vector<WeightEntry>& w, int area, bool global, bool serial, int terms) {
  if (!serial) return static_cast<uint64_t>(area) * 3;
  uint64_t used = 0;
  for (int i = 0; i < area; ++i) {
    ++used;
    for (int k = 1; k < 4 && !global; ++k) used += w[static_cast<size_t>(i) * 4 + k].weight != 0;
  }
  return used * 3 * static_cast<uint64_t>(terms + 1);
}

// With the output always ready, kernel affine or blend issues a beat (Serial = 0) or a term
// (Serial = 1) every clock: its cycles are the issue clocks and at most 8 of pipeline latency.
inline void expect_full_rate(const char* kernel, uint64_t cycles, const std::vector<WeightEntry>& w, int area,
                             bool global, bool serial, int terms) {
  const uint64_t ideal = issue_clocks(w, area, global, serial, terms);
  std::printf("  %s: %llu issue clocks, %llu cycles\n", serial ? "serial" : "fast", static_cast<unsigned long long>(ideal),
              static_cast<unsigned long long>(cycles));
  EXPECT_GE(cycles, ideal) << kernel;
  EXPECT_LE(cycles, ideal + 8) << kernel << " must issue a term (or a beat) every clock";
}

// Drives kernel affine's or blend's in_patch_i (4 x 8 bits) and in_weight_i (4 x 9 bits) with one
// sample's four entries.
template <class V>
void drive_entries(V& d, const WeightEntry* w) {
  uint64_t p = 0, q = 0;
  for (int k = 0; k < 4; ++k) {
    p |= static_cast<uint64_t>(w[k].patch) << (8 * k);
    q |= static_cast<uint64_t>(w[k].weight) << (9 * k);
  }
  d.in_patch_i = static_cast<uint32_t>(p);
  d.in_weight_i = q;
}

// Checks output beat k of a channel-major stream over three n x n planes (channel k / n^2,
// sample k % n^2) against the model's `want`, naming the kernel, channel and sample on a mismatch.
template <class V>
bool check_beat(const char* kernel, const V& d, size_t k, int n, const std::vector<Sample> want[3]) {
  const size_t area = static_cast<size_t>(n) * n;
  const int ch = static_cast<int>(k / area);
  const size_t i = k % area;
  const Sample y = static_cast<Sample>(d.out_data_o);
  EXPECT_EQ(y, want[ch][i]) << "kernel " << kernel << ", channel " << ch << ", sample " << i << " (row " << i / n
                            << ", col " << i % n << "): expected " << want[ch][i] << ", RTL " << y;
  return y == want[ch][i];
}

}  // namespace gv
