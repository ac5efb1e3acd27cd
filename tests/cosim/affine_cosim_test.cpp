// Co-simulation of rtl/affine.sv under Verilator against gv::affine (model/affine.cpp): random and
// saturating transforms, global and local, random back-pressure; word-for-word comparison and
// throughput in samples per clock.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "tests/cosim/seed.hpp"
#include "Vaffine.h"
#include "model/affine.hpp"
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
  int n, patches, frac, tfrac;
  double spread;  // deviation of the linear part from the identity
  double ready_prob;
};

void run_case(const Case& c, uint32_t seed, int bd = 16) {
  GV_SEEDED(seeded, seed);
  std::mt19937 rng(seeded);
  const int n = c.n, count = c.patches, area = n * n;
  std::vector<Sample> x[3], out[3];
  for (int ch = 0; ch < 3; ++ch) {
    x[ch].resize(area);
    out[ch].resize(area);
    for (int i = 0; i < area; ++i) x[ch][i] = static_cast<Sample>(static_cast<int>(rng() % (1u << bd)) - (1 << (bd - 1)));
  }
  const std::vector<int32_t> coef = random_affine(count, c.frac, c.tfrac, c.spread, rng);
  const std::vector<WeightEntry> w = random_weights(area, count, rng);
  const Sample* ref[3] = {x[0].data(), x[1].data(), x[2].data()};
  Sample* o[3] = {out[0].data(), out[1].data(), out[2].data()};
  std::vector<int32_t> centers(static_cast<size_t>(count) * 3);
  affine_centers(ref, n, 0, count == 16 ? 4 : (count == 4 ? 2 : 1), count, centers.data());
  const AffineParams ap{coef.data(), centers.data(), count, c.frac, c.tfrac};
  affine(ref, o, n, bd, ap, w.data());

  Harness<Vaffine> h([](Vaffine& v) {
    v.in_valid_i = 0;
    v.out_ready_i = 1;
    v.coef_we_i = 0;
  });
  Vaffine& d = *h.dut;
  d.frac_i = static_cast<uint8_t>(c.frac);
  d.bit_depth_i = static_cast<uint8_t>(bd);
  d.global_i = count == 1;
  for (int p = 0; p < count; ++p)
    for (int ch = 0; ch < 3; ++ch)
      for (int sel = 0; sel < 4; ++sel) {
        d.coef_we_i = 1;
        d.coef_patch_i = static_cast<uint8_t>(p);
        d.coef_chan_i = static_cast<uint8_t>(ch);
        d.coef_sel_i = static_cast<uint8_t>(sel);
        d.coef_data_i = sel == 3 ? static_cast<uint64_t>(affine_bias(ap, p, ch))
                                 : static_cast<uint64_t>(static_cast<int64_t>(coef[p * 12 + 4 * ch + sel]));
        h.tick();
      }
  d.coef_we_i = 0;
  const size_t total = static_cast<size_t>(area) * 3;
  const uint64_t cycles = h.stream(total, c.ready_prob, rng,
      [&](size_t k) {
        const int ch = static_cast<int>(k / area), i = static_cast<int>(k % area);
        d.in_chan_i = static_cast<uint8_t>(ch);
        d.in_x0_i = x[0][i];
        d.in_x1_i = x[1][i];
        d.in_x2_i = x[2][i];
        drive_entries(d, &w[static_cast<size_t>(i) * 4]);
      },
      [&](size_t k) { return check_beat("affine", d, k, n, out); });
  ASSERT_GT(cycles, 0u);
  const double spc = static_cast<double>(total) / static_cast<double>(cycles);
  std::printf("affine B=%d n=%d patches=%d F=%d spread=%.2f ready=%.2f: %zu samples in %llu cycles, %.3f samples/clock\n", bd,
              n, count, c.frac, c.spread, c.ready_prob, total, static_cast<unsigned long long>(cycles), spc);
  if (c.ready_prob == 1.0) expect_full_rate("affine", cycles, w, area, count == 1, kSerial, 3);
}

TEST(AffineCosim, GlobalAndLocalMatchTheModel) {
  run_case({33, 1, 14, 0, 0.05, 1.0}, 1);
  run_case({33, 16, 10, 0, 0.05, 1.0}, 2);
  run_case({65, 16, 20, 4, 0.02, 1.0}, 3);
}

TEST(AffineCosim, SaturationAndExtremeCoefficients) {
  run_case({33, 16, 24, 8, 4.0, 1.0}, 4);
  run_case({33, 4, 8, 0, 3.0, 1.0}, 5);
}

TEST(AffineCosim, ReducedBitDepthSaturatesToB) {
  run_case({33, 16, 16, 0, 3.0, 1.0}, 8, 10);
  run_case({33, 4, 12, 2, 1.0, 0.7}, 9, 12);
}

TEST(AffineCosim, RandomBackPressure) {
  run_case({33, 16, 16, 2, 0.1, 0.5}, 6);
  run_case({17, 1, 12, 1, 1.0, 0.3}, 7);
}

}  // namespace
}  // namespace gv
