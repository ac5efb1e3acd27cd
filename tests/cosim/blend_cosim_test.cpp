// Co-simulation of rtl/blend.sv under Verilator against gv::blend (model/blend.cpp): random and
// saturating inputs, global and local blends, random back-pressure; word-for-word comparison and
// throughput in samples per clock.
#include <gtest/gtest.h>

#include <cstdio>
#include <deque>
#include <memory>
#include <random>
#include <vector>

#include "tests/cosim/seed.hpp"
#include "Vblend.h"
#include "model/blend.hpp"
#include "model/weights.hpp"
#include "tests/cosim/harness.hpp"
#include "verilated.h"

namespace gv {
namespace {

// Built twice (tests/CMakeLists.txt): the kernel as it is, and with Serial = 1 (GV_SERIAL).
#ifdef GV_SERIAL
constexpr bool kSerial = true;
#else
constexpr bool kSerial = false;
#endif

struct Case {
  int n;
  int patches;
  int frac, gfrac;
  bool saturate;
  double ready_prob;
};

void run_case(const Case& c, uint32_t seed, int bd = 16) {
  GV_SEEDED(seeded, seed);
  std::mt19937 rng(seeded);
  const int n = c.n, count = c.patches, area = n * n;
  std::vector<Sample> p0[3], p1[3], out[3];
  for (int ch = 0; ch < 3; ++ch) {
    p0[ch].resize(area);
    p1[ch].resize(area);
    out[ch].resize(area);
    for (int i = 0; i < area; ++i) {
      p0[ch][i] = static_cast<Sample>(static_cast<int>(rng() % (1u << bd)) - (1 << (bd - 1)));
      p1[ch][i] = static_cast<Sample>(static_cast<int>(rng() % (1u << bd)) - (1 << (bd - 1)));
    }
  }
  const std::vector<int32_t> coef = random_blend(count, c.frac, c.gfrac, c.saturate, rng);
  // Weight entries: four patches, weights a random partition of 256.
  const std::vector<WeightEntry> w = random_weights(area, count, rng);
  const Sample* a[3] = {p0[0].data(), p0[1].data(), p0[2].data()};
  const Sample* b[3] = {p1[0].data(), p1[1].data(), p1[2].data()};
  Sample* o[3] = {out[0].data(), out[1].data(), out[2].data()};
  const BlendParams bp{coef.data(), count, c.frac, c.gfrac};
  blend(a, b, o, n, bd, bp, w.data());

  Harness<Vblend> h([](Vblend& v) {
    v.in_valid_i = 0;
    v.out_ready_i = 1;
    v.coef_we_i = 0;
  });
  Vblend& d = *h.dut;
  d.frac_i = static_cast<uint8_t>(c.frac);
  d.bit_depth_i = static_cast<uint8_t>(bd);
  d.global_i = count == 1;
  for (int p = 0; p < count; ++p)
    for (int k = 0; k < 9; ++k) {
      d.coef_we_i = 1;
      d.coef_patch_i = static_cast<uint8_t>(p);
      d.coef_chan_i = static_cast<uint8_t>(k / 3);
      d.coef_sel_i = static_cast<uint8_t>(k % 3);
      // The table's words: alpha, beta and the folded constant (gv::blend_bias), as the firmware writes them.
      d.coef_data_i = static_cast<uint64_t>(k % 3 == 2 ? blend_bias(bp, p, k / 3) : int64_t{coef[p * 9 + k]});
      h.tick();
    }
  d.coef_we_i = 0;
  // Stream channel-major, as the model computes, with random output back-pressure.
  const size_t total = static_cast<size_t>(area) * 3;
  const uint64_t cycles = h.stream(total, c.ready_prob, rng,
      [&](size_t k) {
        const int ch = static_cast<int>(k / area), i = static_cast<int>(k % area);
        d.in_chan_i = static_cast<uint8_t>(ch);
        d.in_p0_i = p0[ch][i];
        d.in_p1_i = p1[ch][i];
        drive_entries(d, &w[static_cast<size_t>(i) * 4]);
      },
      [&](size_t k) { return check_beat("blend", d, k, n, out); });
  ASSERT_GT(cycles, 0u);
  const double spc = static_cast<double>(total) / static_cast<double>(cycles);
  std::printf("blend B=%d %s n=%d patches=%d ready=%.2f: %zu samples in %llu cycles, %.3f samples/clock\n", bd,
              c.saturate ? "saturating" : "typical", n, count, c.ready_prob, total,
              static_cast<unsigned long long>(cycles), spc);
  if (c.ready_prob == 1.0) expect_full_rate("blend", cycles, w, area, count == 1, kSerial, 2);
}

TEST(BlendCosim, GlobalAndLocalMatchTheModel) {
  run_case({33, 1, 12, 2, false, 1.0}, 1);
  run_case({33, 16, 12, 2, false, 1.0}, 2);
  run_case({65, 16, 14, 6, false, 1.0}, 3);
}

TEST(BlendCosim, SaturationAndExtremes) {
  run_case({33, 16, 16, 0, true, 1.0}, 4);
  run_case({33, 4, 6, 6, true, 1.0}, 5);
}

TEST(BlendCosim, ReducedBitDepthSaturatesToB) {
  run_case({33, 16, 16, 0, true, 1.0}, 8, 10);
  run_case({33, 4, 8, 3, true, 0.7}, 9, 12);
}

TEST(BlendCosim, RandomBackPressure) {
  run_case({33, 16, 12, 2, false, 0.5}, 6);
  run_case({17, 1, 10, 3, true, 0.2}, 7);
}

}  // namespace
}  // namespace gv
