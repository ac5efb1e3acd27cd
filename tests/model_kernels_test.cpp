// Kernels affine, blend and stitch and the patch weights, each against an independent
// double-precision or brute-force computation, within the bounds of docs/bitstream.md §8-§11.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "model/affine.hpp"
#include "model/blend.hpp"
#include "model/stitch.hpp"
#include "model/syntax_enc.hpp"
#include "model/weights.hpp"

namespace gv {
namespace {

struct Planes {
  int n;
  std::vector<Sample> c[3];
  explicit Planes(int n_) : n(n_) {
    for (auto& p : c) p.assign(static_cast<size_t>(n) * n, 0);
  }
  Sample* const* ptr() { p_[0] = c[0].data(); p_[1] = c[1].data(); p_[2] = c[2].data(); return p_; }
  Sample* p_[3];
};

SequenceHeader header_for(const SequenceParams& sp, std::vector<uint8_t>& keep) {
  keep = write_sequence_payload(sp);
  SequenceHeader h;
  EXPECT_EQ(parse_sequence_header(keep.data(), keep.size(), &h), Status::kOk);
  return h;
}

SequenceParams torus_params(int n, int P, int O) {
  SequenceParams sp;
  sp.n = n;
  sp.levels = 2;
  sp.patch_grid = P;
  sp.overlap = O;
  const int e = n - 1;
  sp.stitch.groups.push_back({0, static_cast<uint16_t>(e), static_cast<uint16_t>(2 * e), static_cast<uint16_t>(3 * e)});
  sp.stitch.runs.push_back({1, static_cast<uint16_t>(3 * e - 1), static_cast<uint16_t>(e - 1), 0});
  sp.stitch.runs.push_back({static_cast<uint16_t>(e + 1), static_cast<uint16_t>(4 * e - 1), static_cast<uint16_t>(e - 1), 0});
  return sp;
}

struct Weights {
  std::vector<WeightEntry> w;
  StitchPlan plan;
  std::vector<uint32_t> start, member;
};
Weights derive(const SequenceHeader& h) {
  Weights r;
  r.start.resize(stitch_plan_words(h.n));
  r.member.resize(stitch_plan_words(h.n));
  r.plan = build_stitch_plan(h, 0, r.start.data(), r.member.data());
  r.w.resize(weight_entries(h.n));
  std::vector<uint8_t> scratch(weights_scratch_bytes(h.n));
  EXPECT_EQ(derive_weights(h, r.plan, r.w.data(), scratch.data(), scratch.size()), Status::kOk);
  return r;
}

// Brute-force distances: relax d(v) = min(d(u) + 1) over 8-neighbours and d(v) = d(partner)
// until nothing changes. Independent of the model's breadth-first search.
std::vector<int> brute_distance(const SequenceHeader& h, const StitchPlan& plan, int patch) {
  const int n = h.n, P = h.patch_grid;
  std::vector<int> d(static_cast<size_t>(n) * n, 1 << 20);
  const int pr = patch / P, pc = patch % P;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c)
      if (r * P / n == pr && c * P / n == pc) d[r * n + c] = 0;
  bool changed = true;
  while (changed) {
    changed = false;
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c)
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) {
            const int rr = r + dr, cc = c + dc;
            if (rr < 0 || cc < 0 || rr >= n || cc >= n) continue;
            if (d[rr * n + cc] + 1 < d[r * n + c]) { d[r * n + c] = d[rr * n + cc] + 1; changed = true; }
          }
    for (uint32_t g = 0; g < plan.groups; ++g) {
      int best = 1 << 20;
      for (uint32_t k = plan.start[g]; k < plan.start[g + 1]; ++k) best = std::min(best, d[plan.member[k]]);
      for (uint32_t k = plan.start[g]; k < plan.start[g + 1]; ++k)
        if (d[plan.member[k]] > best) { d[plan.member[k]] = best; changed = true; }
    }
  }
  return d;
}

TEST(Weights, MatchBruteForceDistanceSelectionAndNormalisation) {
  std::vector<uint8_t> keep;
  const SequenceHeader h = header_for(torus_params(17, 3, 5), keep);
  const Weights W = derive(h);
  const int n = h.n, np = h.patch_grid * h.patch_grid;
  std::vector<std::vector<int>> dist;
  for (int p = 0; p < np; ++p) dist.push_back(brute_distance(h, W.plan, p));
  for (int i = 0; i < n * n; ++i) {
    // Candidates (raw weight, patch), strongest first, ties to the lower patch; keep 4.
    std::vector<std::pair<int, int>> cand;
    for (int p = 0; p < np; ++p) {
      const int d = dist[p][i];
      if (d > h.overlap) continue;
      cand.push_back({d == 0 ? 256 : h.weight_table[d - 1], p});
    }
    std::stable_sort(cand.begin(), cand.end(), [](auto a, auto b) { return a.first > b.first; });
    if (cand.size() > 4) cand.resize(4);
    int sum = 0;
    for (auto& c : cand) sum += c.first;
    int total = 0;
    for (int k = 0; k < 4; ++k) total += W.w[i * 4 + k].weight;
    ASSERT_EQ(total, 256) << "sample " << i;
    for (size_t k = 0; k < cand.size(); ++k) {
      ASSERT_EQ(W.w[i * 4 + k].patch, cand[k].second) << "sample " << i << " entry " << k;
      if (k > 0) { ASSERT_EQ(W.w[i * 4 + k].weight, cand[k].first * 256 / sum) << "sample " << i; }
    }
  }
}

TEST(Weights, CrossTheCutThroughTheStitchTable) {
  // On the torus, the top-left patch reaches the bottom rows through the top/bottom seam.
  std::vector<uint8_t> keep;
  const SequenceHeader h = header_for(torus_params(33, 4, 6), keep);
  const Weights W = derive(h);
  const int n = h.n;
  const int sample = (n - 2) * n + 3;  // row n-2 (bottom), column 3: across the seam from patch 0
  bool found = false;
  for (int k = 0; k < 4; ++k) found |= W.w[sample * 4 + k].patch == 0 && W.w[sample * 4 + k].weight > 0;
  EXPECT_TRUE(found);
  SequenceParams open = torus_params(33, 4, 6);
  open.stitch = {};
  std::vector<uint8_t> keep2;
  const Weights W2 = derive(header_for(open, keep2));
  bool found2 = false;
  for (int k = 0; k < 4; ++k) found2 |= W2.w[sample * 4 + k].patch == 0 && W2.w[sample * 4 + k].weight > 0;
  EXPECT_FALSE(found2) << "without a stitch table the seam is a boundary";
}

TEST(Affine, MatchesDoublePrecisionWithinOneSample) {
  std::mt19937 rng(20);
  std::vector<uint8_t> keep;
  const SequenceHeader h = header_for(torus_params(33, 4, 8), keep);
  const Weights W = derive(h);
  const int n = h.n, np = 16, B = 16, F = 18, Ft = 6;
  for (int trial = 0; trial < 6; ++trial) {
    Planes ref(n), out(n);
    for (auto& p : ref.c)
      for (auto& v : p) v = static_cast<Sample>(static_cast<int>(rng() % 65536) - 32768);
    std::vector<int32_t> coef(np * 12);
    std::normal_distribution<double> nd(0, trial < 3 ? 0.2 : 2.0);  // later trials saturate
    for (int p = 0; p < np; ++p)
      for (int k = 0; k < 12; ++k) {
        const bool tr = k % 4 == 3;
        const double v = tr ? nd(rng) * 3000 : (k / 4 == k % 4 ? 1.0 : 0.0) + nd(rng);
        coef[p * 12 + k] = static_cast<int32_t>(std::lround(std::ldexp(v, tr ? Ft : F)));
      }
    for (int count : {1, np}) {
      const Sample* src[3] = {ref.c[0].data(), ref.c[1].data(), ref.c[2].data()};
      // Centres: independently, the reference at each block's middle (the grid middle if global).
      std::vector<int32_t> ctr(count * 3);
      for (int p = 0; p < count; ++p) {
        int r = 16, cc = 16;  // (33 - 1) / 2
        if (count > 1) {
          const int pr = p / 4, pc = p % 4;
          auto first = [&](int b) { int x = 0; while (x * 4 / n < b) ++x; return x; };  // first row of block b
          r = (first(pr) + first(pr + 1) - 1) / 2;
          cc = (first(pc) + first(pc + 1) - 1) / 2;
        }
        for (int ch = 0; ch < 3; ++ch) ctr[p * 3 + ch] = ref.c[ch][r * n + cc];
      }
      std::vector<int32_t> model_ctr(count * 3);
      affine_centers(src, n, 0, 4, count, model_ctr.data());
      ASSERT_EQ(model_ctr, ctr);
      const AffineParams ap{coef.data(), ctr.data(), count, F, Ft};
      affine(src, out.ptr(), n, B, ap, W.w.data());
      for (int i = 0; i < n * n; ++i)
        for (int c = 0; c < 3; ++c) {
          auto patch_value = [&](int p) {
            const int32_t* a = &coef[p * 12 + 4 * c];
            const int32_t* k = &ctr[p * 3];
            double y = std::ldexp(a[0], -F) * (ref.c[0][i] - k[0]) + std::ldexp(a[1], -F) * (ref.c[1][i] - k[1]) +
                       std::ldexp(a[2], -F) * (ref.c[2][i] - k[2]) + k[c] + std::ldexp(a[3], -Ft);
            return std::clamp(y, -32768.0, 32767.0);
          };
          double expect = 0;
          if (count == 1) expect = patch_value(0);
          else
            for (int k = 0; k < 4; ++k) expect += W.w[i * 4 + k].weight / 256.0 * patch_value(W.w[i * 4 + k].patch);
          ASSERT_LE(std::fabs(out.c[c][i] - expect), 1.0) << "trial " << trial << " sample " << i;
        }
    }
  }
}

TEST(Blend, MatchesDoublePrecisionWithinOneSample) {
  std::mt19937 rng(21);
  std::vector<uint8_t> keep;
  const SequenceHeader h = header_for(torus_params(33, 4, 8), keep);
  const Weights W = derive(h);
  const int n = h.n, np = 16, Fb = 12, Fg = 5;
  Planes a(n), b(n), out(n);
  for (auto* pl : {&a, &b})
    for (auto& p : pl->c)
      for (auto& v : p) v = static_cast<Sample>(static_cast<int>(rng() % 65536) - 32768);
  std::vector<int32_t> coef(np * 9);
  std::normal_distribution<double> nd(0.5, 0.4);
  for (int p = 0; p < np; ++p)
    for (int k = 0; k < 9; ++k)
      coef[p * 9 + k] = k % 3 == 2 ? static_cast<int32_t>(std::lround(nd(rng) * 2000 * 32))
                                   : static_cast<int32_t>(std::lround(std::ldexp(nd(rng), Fb)));
  for (int count : {1, np}) {
    const BlendParams bp{coef.data(), count, Fb, Fg};
    const Sample* pa[3] = {a.c[0].data(), a.c[1].data(), a.c[2].data()};
    const Sample* pb[3] = {b.c[0].data(), b.c[1].data(), b.c[2].data()};
    blend(pa, pb, out.ptr(), n, 16, bp, W.w.data());
    for (int i = 0; i < n * n; ++i)
      for (int c = 0; c < 3; ++c) {
        auto value = [&](int p) {
          const int32_t* k = &coef[p * 9 + 3 * c];
          const double y = std::ldexp(k[0], -Fb) * a.c[c][i] + std::ldexp(k[1], -Fb) * b.c[c][i] + std::ldexp(k[2], -Fg);
          return std::clamp(y, -32768.0, 32767.0);
        };
        double expect = 0;
        if (count == 1) expect = value(0);
        else
          for (int k = 0; k < 4; ++k) expect += W.w[i * 4 + k].weight / 256.0 * value(W.w[i * 4 + k].patch);
        ASSERT_LE(std::fabs(out.c[c][i] - expect), 1.0) << "sample " << i;
      }
  }
}

TEST(Stitch, GroupsTakeTheirRoundedMean) {
  std::mt19937 rng(22);
  std::vector<uint8_t> keep;
  const SequenceHeader h = header_for(torus_params(17, 2, 2), keep);
  std::vector<uint32_t> start(stitch_plan_words(17)), member(stitch_plan_words(17));
  const StitchPlan plan = build_stitch_plan(h, 0, start.data(), member.data());
  EXPECT_EQ(plan.groups, 1u + 2u * 15u);  // the corner group and 15 + 15 pairs
  Planes f(17);
  for (auto& p : f.c)
    for (auto& v : p) v = static_cast<Sample>(static_cast<int>(rng() % 65536) - 32768);
  const Planes before = f;
  stitch(f.ptr(), plan);
  for (uint32_t g = 0; g < plan.groups; ++g)
    for (int c = 0; c < 3; ++c) {
      double mean = 0;
      const int cnt = static_cast<int>(plan.start[g + 1] - plan.start[g]);
      for (uint32_t k = plan.start[g]; k < plan.start[g + 1]; ++k) mean += before.c[c][plan.member[k]];
      mean /= cnt;
      for (uint32_t k = plan.start[g]; k < plan.start[g + 1]; ++k) {
        const double v = f.c[c][plan.member[k]];
        ASSERT_LE(std::fabs(v - mean), 0.5) << "group " << g;
        ASSERT_EQ(v, std::floor(mean + 0.5)) << "round half up, group " << g;
      }
    }
  // Samples off the perimeter are untouched.
  for (int r = 1; r < 16; ++r)
    for (int c = 1; c < 16; ++c) ASSERT_EQ(f.c[0][r * 17 + c], before.c[0][r * 17 + c]);
}

TEST(Stitch, LevelOfDetailKeepsOnlyCoarsePositions) {
  std::vector<uint8_t> keep;
  const SequenceHeader h = header_for(torus_params(17, 2, 2), keep);
  std::vector<uint32_t> start(stitch_plan_words(17)), member(stitch_plan_words(17));
  const StitchPlan plan = build_stitch_plan(h, 2, start.data(), member.data());
  // 5x5 grid: corners (one group) and 3 + 3 pairs.
  EXPECT_EQ(plan.groups, 1u + 6u);
  for (uint32_t k = 0; k < plan.start[plan.groups]; ++k) EXPECT_LT(plan.member[k], 25u);
}

}  // namespace
}  // namespace gv
