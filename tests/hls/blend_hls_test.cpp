// SystemC co-simulation of kernel `blend`: hls/blend.hpp and rtl/blend.sv (verilated with
// --sc) side by side, fed the same coefficient words and sample beats, both compared with
// gv::blend word for word. Inputs as in tests/cosim/blend_cosim_test.cpp (typical and
// saturating blends, global and local, reduced bit depth, back-pressure) and two real cowheavy
// geometry images as the predictions P0, P1 with the sequence's own patch weights.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "Vblend.h"
#include "hls/blend.hpp"
#include "model/blend.hpp"
#include "tests/cosim/harness.hpp"
#include "tests/cosim/seed.hpp"
#include "tests/hls/patch_bench.hpp"

namespace gv::test {

using BlendBench = PatchBench<hls::Blend<8>, Vblend, 2>;
void bind_samples(BlendBench& b) {
  b.hls.in_p0(b.h_in[0]);
  b.hls.in_p1(b.h_in[1]);
  b.rtl.in_p0_i(b.r_in[0]);
  b.rtl.in_p1_i(b.r_in[1]);
}

namespace {

BlendBench& bench() {
  static BlendBench* b = new BlendBench("blend_bench");  // SystemC owns modules for the whole run
  return *b;
}

struct Case {
  int n, patches, frac, gfrac;
  bool saturate;  // alpha and beta anywhere in their range, alpha + beta far past 1
  double ready;
};

void run_case(const Case& c, const std::vector<Sample> p0[3], const std::vector<Sample> p1[3],
              const std::vector<WeightEntry>& w, std::mt19937& rng, int bd, const std::string& what) {
  const int n = c.n, count = c.patches, area = n * n;
  const std::vector<int32_t> coef = random_blend(count, c.frac, c.gfrac, c.saturate, rng);
  std::vector<Sample> want[3];
  for (auto& p : want) p.resize(area);
  const Sample* a[3] = {p0[0].data(), p0[1].data(), p0[2].data()};
  const Sample* b[3] = {p1[0].data(), p1[1].data(), p1[2].data()};
  Sample* o[3] = {want[0].data(), want[1].data(), want[2].data()};
  const BlendParams bp{coef.data(), count, c.frac, c.gfrac};
  blend(a, b, o, n, bd, bp, w.data());

  std::vector<CoefWord> words;
  for (int p = 0; p < count; ++p)
    for (int k = 0; k < 9; ++k)
      words.push_back({p, k / 3, k % 3, k % 3 == 2 ? blend_bias(bp, p, k / 3) : int64_t{coef[p * 9 + k]}});
  std::vector<PatchBeat<2>> beats(static_cast<size_t>(area) * 3);
  for (size_t k = 0; k < beats.size(); ++k) {
    const int ch = static_cast<int>(k / area), i = static_cast<int>(k % area);
    PatchBeat<2>& bt = beats[k];
    bt.chan = ch;
    bt.x[0] = p0[ch][i];
    bt.x[1] = p1[ch][i];
    pack_entries(&w[static_cast<size_t>(i) * 4], &bt.patch, &bt.weight);
  }
  BlendBench& bb = bench();
  std::vector<Sample> hy, ry;
  uint64_t ch = 0, cr = 0;
  run_job(bb.job, [&] { bb.run(c.frac, bd, count == 1, words, beats, c.ready, rng, hy, ry, ch, cr); },
          100ull * beats.size() + 100000);
  if (!compare_planes("blend", what, n, want, hy, ry)) return;
  std::printf("blend %s B=%d n=%d patches=%d Fb=%d%s ready=%.2f: %zu samples; HLS %.3f, RTL %.3f samples/clock\n",
              what.c_str(), bd, n, count, c.frac, c.saturate ? " saturating" : "", c.ready, beats.size(),
              double(beats.size()) / ch, double(beats.size()) / cr);
  if (c.ready == 1.0) EXPECT_GE(double(beats.size()) / ch, 0.99) << "HLS blend must take a beat every clock";
}

void random_case(const Case& c, uint32_t seed, int bd = 16) {
  GV_SEEDED(seeded, seed);
  std::mt19937 rng(seeded);
  const int area = c.n * c.n;
  std::vector<Sample> p0[3], p1[3];
  for (int ch = 0; ch < 3; ++ch) {
    p0[ch].resize(area);
    p1[ch].resize(area);
    for (int i = 0; i < area; ++i) {
      p0[ch][i] = static_cast<Sample>(static_cast<int>(rng() % (1u << bd)) - (1 << (bd - 1)));
      p1[ch][i] = static_cast<Sample>(static_cast<int>(rng() % (1u << bd)) - (1 << (bd - 1)));
    }
  }
  run_case(c, p0, p1, random_weights(area, c.patches, rng), rng, bd, "random");
}

TEST(BlendHls, GlobalAndLocalMatchTheModel) {
  random_case({33, 1, 12, 2, false, 1.0}, 1);
  random_case({33, 16, 12, 2, false, 1.0}, 2);
  random_case({65, 16, 14, 6, false, 1.0}, 3);
}

TEST(BlendHls, SaturationAndExtremes) {
  random_case({33, 16, 16, 0, true, 1.0}, 4);
  random_case({33, 4, 6, 6, true, 1.0}, 5);
}

TEST(BlendHls, ReducedBitDepthSaturatesToB) {
  random_case({33, 16, 16, 0, true, 1.0}, 8, 10);
  random_case({33, 4, 8, 3, true, 0.7}, 9, 12);
}

TEST(BlendHls, RandomBackPressure) {
  random_case({33, 16, 12, 2, false, 0.5}, 6);
  random_case({17, 1, 10, 3, true, 0.2}, 7);
}

TEST(BlendHls, RealCowheavyFrames) {
  const RealSequence* s = cowheavy65();
  if (!s) GTEST_SKIP() << "../shared/data not present (a fresh clone has no shared data)";
  GV_SEEDED(seeded, 10);
  std::mt19937 rng(seeded);
  const std::vector<Sample> p0[3] = {s->frames[0].c[0], s->frames[0].c[1], s->frames[0].c[2]};
  const std::vector<Sample> p1[3] = {s->frames[1].c[0], s->frames[1].c[1], s->frames[1].c[2]};
  run_case({65, 16, 14, 6, false, 1.0}, p0, p1, s->weights, rng, 16, "cowheavy");
  run_case({65, 16, 16, 0, true, 1.0}, p0, p1, s->weights, rng, 16, "cowheavy saturating");
}

}  // namespace
}  // namespace gv::test
