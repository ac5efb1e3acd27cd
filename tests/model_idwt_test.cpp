// Kernel idwt: exact inversion by fdwt on random images of every supported size, agreement with
// an independent double-precision filter bank within the bound of docs/bitstream.md §5.6, and
// reduced level of detail (§5.5).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "model/idwt.hpp"

namespace gv {
namespace {

constexpr Filter kAll[] = {Filter::kLeGall53, Filter::kDD97, Filter::kDD137};

TEST(Idwt, ForwardThenInverseIsExactOnEverySupportedSize) {
  std::mt19937 rng(10);
  for (Filter f : kAll)
    for (int c = 1; c <= 5; ++c)
      for (int levels = 0; levels <= 8; ++levels) {
        const int n = (c << levels) + 1;
        if (n > 300 || n < kMinGrid) continue;
        ASSERT_TRUE(grid_ok(n, levels));
        std::vector<Coef> img(static_cast<size_t>(n) * n), tmp(static_cast<size_t>(n) * n);
        for (Coef& v : img) v = static_cast<Coef>(rng() % 65536) - 32768;
        const std::vector<Coef> src = img;
        ASSERT_EQ(fdwt(img.data(), n, levels, f, 16, tmp.data()), Status::kOk) << n;
        idwt(img.data(), n, levels, f, 16, tmp.data());
        ASSERT_EQ(img, src) << "filter " << int(f) << " n " << n << " levels " << levels;
      }
}

TEST(Idwt, GridRule) {
  EXPECT_TRUE(grid_ok(257, 8));
  EXPECT_TRUE(grid_ok(257, 1));
  EXPECT_FALSE(grid_ok(257, 9));
  EXPECT_FALSE(grid_ok(256, 1));
  EXPECT_TRUE(grid_ok(193, 6));  // c = 3
  EXPECT_FALSE(grid_ok(2, 0));
  EXPECT_FALSE(grid_ok(4098, 1));
}

// Independent reference: the same lifting factorization in double precision with no rounding,
// applied to the whole-sample symmetric extension of each line (the signal is extended, not
// the lifting indices).
struct RealFilter {
  std::vector<std::pair<int, double>> predict, update;  // (offset in samples, weight)
};
RealFilter real_filter(Filter f) {
  const std::vector<std::pair<int, double>> p2 = {{-1, 0.5}, {1, 0.5}};
  const std::vector<std::pair<int, double>> p4 = {{-3, -1 / 16.0}, {-1, 9 / 16.0}, {1, 9 / 16.0}, {3, -1 / 16.0}};
  const std::vector<std::pair<int, double>> u2 = {{-1, 0.25}, {1, 0.25}};
  const std::vector<std::pair<int, double>> u4 = {{-3, -1 / 32.0}, {-1, 9 / 32.0}, {1, 9 / 32.0}, {3, -1 / 32.0}};
  if (f == Filter::kLeGall53) return {p2, u2};
  if (f == Filter::kDD97) return {p4, u2};
  return {p4, u4};
}

void real_synth_line(std::vector<double>& x, const RealFilter& rf) {
  const int len = static_cast<int>(x.size());  // 2M + 1
  const int m2 = len - 1;
  auto at = [&](int i) {
    const int p = 2 * m2;
    i %= p;
    if (i < 0) i += p;
    return x[i > m2 ? p - i : i];
  };
  std::vector<double> y = x;
  for (int i = 0; i < len; i += 2) {  // undo update on even samples
    double a = 0;
    for (auto [o, w] : rf.update) a += w * at(i + o);
    y[i] = x[i] - a;
  }
  x = y;
  for (int i = 1; i < len; i += 2) {  // undo predict on odd samples
    double a = 0;
    for (auto [o, w] : rf.predict) a += w * at(i + o);
    y[i] = x[i] + a;
  }
  x = y;
}

void real_idwt(std::vector<double>& img, int n, int levels, Filter f) {
  const RealFilter rf = real_filter(f);
  for (int l = levels; l >= 1; --l) {
    const int st = 1 << (l - 1), g = ((n - 1) >> (l - 1)) + 1;
    for (int x = 0; x < g; ++x) {
      std::vector<double> line(g);
      for (int y = 0; y < g; ++y) line[y] = img[static_cast<size_t>(y * st) * n + x * st];
      real_synth_line(line, rf);
      for (int y = 0; y < g; ++y) img[static_cast<size_t>(y * st) * n + x * st] = line[y];
    }
    for (int y = 0; y < g; ++y) {
      std::vector<double> line(g);
      for (int x = 0; x < g; ++x) line[x] = img[static_cast<size_t>(y * st) * n + x * st];
      real_synth_line(line, rf);
      for (int x = 0; x < g; ++x) img[static_cast<size_t>(y * st) * n + x * st] = line[x];
    }
  }
}

// The integer lifting differs from the exact filter bank only by the floor in each step; the
// spec bounds the accumulated difference by 2 * levels samples (§5.6).
TEST(Idwt, MatchesDoublePrecisionFilterBankWithinTheSpecBound) {
  std::mt19937 rng(11);
  for (Filter f : kAll)
    for (int n : {9, 17, 33, 65, 129, 257}) {
      int levels = 0;
      while (grid_ok(n, levels + 1) && ((n - 1) >> (levels + 1)) >= 1) ++levels;
      std::vector<Coef> c(static_cast<size_t>(n) * n), tmp(static_cast<size_t>(n) * n);
      std::normal_distribution<double> nd(0, 3000);
      for (Coef& v : c) v = static_cast<Coef>(std::lround(nd(rng)));
      std::vector<double> r(c.begin(), c.end());
      idwt(c.data(), n, levels, f, 16, tmp.data());
      real_idwt(r, n, levels, f);
      double worst = 0;
      for (size_t i = 0; i < c.size(); ++i) worst = std::max(worst, std::fabs(c[i] - r[i]));
      EXPECT_LE(worst, 2.0 * levels) << "filter " << int(f) << " n " << n;
      if (getenv("GV_VERBOSE")) printf("filter %d n %d levels %d worst %.3f\n", int(f), n, levels, worst);
    }
}

TEST(Idwt, DatapathClampMakesHostileInputSafe) {
  const int n = 33, levels = 5;
  std::vector<Coef> c(static_cast<size_t>(n) * n), tmp(static_cast<size_t>(n) * n);
  const Coef lim = 1 << (16 + kDatapathHeadroom);
  for (size_t i = 0; i < c.size(); ++i) c[i] = (i % 2) ? lim - 1 : -lim;
  idwt(c.data(), n, levels, Filter::kDD137, 16, tmp.data());  // UBSan would flag an overflow
  for (Coef v : c) {
    EXPECT_GE(v, -lim);
    EXPECT_LT(v, lim);
  }
}

TEST(Idwt, ForwardReportsDatapathOverflow) {
  const int n = 9;
  std::vector<Coef> c(static_cast<size_t>(n) * n, 0), tmp(static_cast<size_t>(n) * n);
  for (size_t i = 0; i < c.size(); ++i) c[i] = (i % 2) ? 120 : -120;
  EXPECT_EQ(fdwt(c.data(), n, 3, Filter::kDD137, 8, tmp.data()), Status::kOk);
  for (size_t i = 0; i < c.size(); ++i) c[i] = (i % 2) ? (1 << 15) - 1 : -(1 << 15);
  EXPECT_EQ(fdwt(c.data(), n, 3, Filter::kDD137, 8, tmp.data()), Status::kRangeOverflow);
}

// Reduced level of detail: after one forward level, the even samples hold the low band; the
// remaining levels act on them alone. So inverting all but the finest level of the compacted
// coefficients must give exactly that low band.
TEST(Idwt, ReducedLevelOfDetailGivesTheLowBand) {
  std::mt19937 rng(12);
  for (Filter f : kAll) {
    const int n = 65, levels = 6;
    std::vector<Coef> img(static_cast<size_t>(n) * n), tmp(static_cast<size_t>(n) * n);
    for (Coef& v : img) v = static_cast<Coef>(rng() % 20000) - 10000;
    for (int lod = 1; lod <= 3; ++lod) {
      std::vector<Coef> band = img;
      ASSERT_EQ(fdwt(band.data(), n, lod, f, 16, tmp.data()), Status::kOk);
      lod_select(band.data(), n, lod);
      std::vector<Coef> all = img;
      ASSERT_EQ(fdwt(all.data(), n, levels, f, 16, tmp.data()), Status::kOk);
      lod_select(all.data(), n, lod);
      const int m = lod_size(n, lod);
      idwt(all.data(), m, levels - lod, f, 16, tmp.data());
      for (int i = 0; i < m * m; ++i) ASSERT_EQ(all[i], band[i]) << "lod " << lod << " sample " << i;
    }
  }
}

}  // namespace
}  // namespace gv
