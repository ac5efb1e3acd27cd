// SystemC co-simulation of kernel `affine`: hls/affine.hpp and rtl/affine.sv (verilated with
// --sc) side by side, fed the same coefficient words and sample beats, both compared with
// gv::affine word for word. Inputs as in tests/cosim/affine_cosim_test.cpp (random and
// saturating transforms, global and local, reduced bit depth, back-pressure) and real cowheavy
// geometry images with the sequence's own patch weights. Samples per clock of each are printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "Vaffine.h"
#include "hls/affine.hpp"
#include "model/affine.hpp"
#include "tests/cosim/harness.hpp"
#include "tests/cosim/seed.hpp"
#include "tests/hls/patch_bench.hpp"

namespace gv::test {

using AffineBench = PatchBench<hls::Affine<8>, Vaffine, 3>;
void bind_samples(AffineBench& b) {
  b.hls.in_x0(b.h_in[0]);
  b.hls.in_x1(b.h_in[1]);
  b.hls.in_x2(b.h_in[2]);
  b.rtl.in_x0_i(b.r_in[0]);
  b.rtl.in_x1_i(b.r_in[1]);
  b.rtl.in_x2_i(b.r_in[2]);
}

namespace {

AffineBench& bench() {
  static AffineBench* b = new AffineBench("affine_bench");  // SystemC owns modules for the whole run
  return *b;
}

struct Case {
  int n, patches, frac, tfrac;
  double spread;  // deviation of the linear part from the identity
  double ready;
};

// x: three n x n planes; w: their weight entries (ignored for one patch).
void run_case(const Case& c, const std::vector<Sample> x[3], const std::vector<WeightEntry>& w, std::mt19937& rng,
              int bd, const std::string& what) {
  const int n = c.n, count = c.patches, area = n * n;
  const std::vector<int32_t> coef = random_affine(count, c.frac, c.tfrac, c.spread, rng);
  std::vector<Sample> want[3];
  for (auto& p : want) p.resize(area);
  const Sample* ref[3] = {x[0].data(), x[1].data(), x[2].data()};
  Sample* o[3] = {want[0].data(), want[1].data(), want[2].data()};
  std::vector<int32_t> centers(static_cast<size_t>(count) * 3);
  affine_centers(ref, n, 0, count == 16 ? 4 : (count == 4 ? 2 : 1), count, centers.data());
  const AffineParams ap{coef.data(), centers.data(), count, c.frac, c.tfrac};
  affine(ref, o, n, bd, ap, w.data());

  std::vector<CoefWord> words;
  for (int p = 0; p < count; ++p)
    for (int ch = 0; ch < 3; ++ch)
      for (int sel = 0; sel < 4; ++sel)
        words.push_back({p, ch, sel, sel == 3 ? affine_bias(ap, p, ch) : int64_t{coef[p * 12 + 4 * ch + sel]}});
  std::vector<PatchBeat<3>> beats(static_cast<size_t>(area) * 3);
  for (size_t k = 0; k < beats.size(); ++k) {
    const int ch = static_cast<int>(k / area), i = static_cast<int>(k % area);
    PatchBeat<3>& b = beats[k];
    b.chan = ch;
    for (int j = 0; j < 3; ++j) b.x[j] = x[j][i];
    pack_entries(&w[static_cast<size_t>(i) * 4], &b.patch, &b.weight);
  }
  AffineBench& bb = bench();
  std::vector<Sample> hy, ry;
  uint64_t ch = 0, cr = 0;
  run_job(bb.job, [&] { bb.run(c.frac, bd, count == 1, words, beats, c.ready, rng, hy, ry, ch, cr); },
          100ull * beats.size() + 100000);
  if (!compare_planes("affine", what, n, want, hy, ry)) return;
  std::printf("affine %s B=%d n=%d patches=%d F=%d spread=%.2f ready=%.2f: %zu samples; HLS %.3f, RTL %.3f samples/clock\n",
              what.c_str(), bd, n, count, c.frac, c.spread, c.ready, beats.size(), double(beats.size()) / ch,
              double(beats.size()) / cr);
  if (c.ready == 1.0) EXPECT_GE(double(beats.size()) / ch, 0.99) << "HLS affine must take a beat every clock";
}

void random_case(const Case& c, uint32_t seed, int bd = 16) {
  GV_SEEDED(seeded, seed);
  std::mt19937 rng(seeded);
  const int area = c.n * c.n;
  std::vector<Sample> x[3];
  for (auto& p : x) {
    p.resize(area);
    for (Sample& v : p) v = static_cast<Sample>(static_cast<int>(rng() % (1u << bd)) - (1 << (bd - 1)));
  }
  run_case(c, x, random_weights(area, c.patches, rng), rng, bd, "random");
}

TEST(AffineHls, GlobalAndLocalMatchTheModel) {
  random_case({33, 1, 14, 0, 0.05, 1.0}, 1);
  random_case({33, 16, 10, 0, 0.05, 1.0}, 2);
  random_case({65, 16, 20, 4, 0.02, 1.0}, 3);
}

TEST(AffineHls, SaturationAndExtremeCoefficients) {
  random_case({33, 16, 24, 8, 4.0, 1.0}, 4);
  random_case({33, 4, 8, 0, 3.0, 1.0}, 5);
}

TEST(AffineHls, ReducedBitDepthSaturatesToB) {
  random_case({33, 16, 16, 0, 3.0, 1.0}, 8, 10);
  random_case({33, 4, 12, 2, 1.0, 0.7}, 9, 12);
}

TEST(AffineHls, RandomBackPressure) {
  random_case({33, 16, 16, 2, 0.1, 0.5}, 6);
  random_case({17, 1, 12, 1, 1.0, 0.3}, 7);
}

TEST(AffineHls, RealCowheavyFrames) {
  const RealSequence* s = cowheavy65();
  if (!s) GTEST_SKIP() << "../shared/data not present (a fresh clone has no shared data)";
  GV_SEEDED(seeded, 10);
  std::mt19937 rng(seeded);
  for (const Frame& f : s->frames) {
    const std::vector<Sample> x[3] = {f.c[0], f.c[1], f.c[2]};
    run_case({65, 16, 16, 4, 0.02, 1.0}, x, s->weights, rng, 16, "cowheavy");
  }
}

}  // namespace
}  // namespace gv::test
