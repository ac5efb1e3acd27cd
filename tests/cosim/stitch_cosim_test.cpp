// Co-simulation of rtl/stitch.sv under Verilator against gv::stitch (model/stitch.cpp): pairs and
// cut-node groups of every size 2..16, extreme sample values, random back-pressure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <numeric>
#include <random>
#include <vector>

#include "tests/cosim/seed.hpp"
#include "Vstitch.h"
#include "model/stitch.hpp"
#include "tests/cosim/harness.hpp"
#include "verilated.h"

namespace gv {
namespace {

void run_case(int groups, double nonpair, bool extremes, double ready_prob, uint32_t seed) {
  GV_SEEDED(seeded, seed);
  std::mt19937 rng(seeded);
  const int n = 129, area = n * n;
  std::vector<uint32_t> start, member;
  random_stitch_groups(groups, nonpair, area, rng, start, member);
  const StitchPlan plan{static_cast<uint32_t>(groups), start.data(), member.data()};
  std::vector<Sample> plane[3];
  for (auto& p : plane) {
    p.resize(area);
    for (Sample& v : p) {
      const int r = static_cast<int>(rng() % 65536) - 32768;
      v = static_cast<Sample>(extremes ? (rng() % 2 ? 32767 : -32768) : r);
    }
  }
  std::vector<Sample> before[3] = {plane[0], plane[1], plane[2]};
  Sample* planes[3] = {plane[0].data(), plane[1].data(), plane[2].data()};
  stitch(planes, plan);

  Harness<Vstitch> h([](Vstitch& v) {
    v.in_valid_i = 0;
    v.out_ready_i = 1;
  });
  Vstitch* d = h.dut.get();
  uint64_t& cycles = h.cycles;
  auto tick = [&] { h.tick(); };
  // Beats: every member of every group, channel by channel.
  struct Beat { Sample v; bool last; int count; int ch; uint32_t g; };
  std::vector<Beat> beats;
  for (int ch = 0; ch < 3; ++ch)
    for (uint32_t g = 0; g < plan.groups; ++g)
      for (uint32_t k = plan.start[g]; k < plan.start[g + 1]; ++k)
        beats.push_back({before[ch][plan.member[k]], k + 1 == plan.start[g + 1], static_cast<int>(plan.start[g + 1] - plan.start[g]), ch, g});
  std::vector<std::pair<int, uint32_t>> expect;  // (channel, group) per output, in order
  for (const Beat& b : beats)
    if (b.last) expect.push_back({b.ch, b.g});
  size_t sent = 0, got = 0;
  const uint64_t t0 = cycles;
  std::bernoulli_distribution ready(ready_prob);
  while (got < expect.size()) {
    if (cycles - t0 > 20 * beats.size() + 1000) FAIL() << "stitch: stalled";
    d->in_valid_i = sent < beats.size();
    if (sent < beats.size()) {
      d->in_data_i = static_cast<uint16_t>(beats[sent].v);
      d->in_last_i = beats[sent].last;
      d->in_count_i = static_cast<uint8_t>(beats[sent].count);
    }
    d->out_ready_i = ready(rng);
    d->eval();
    const bool take = d->out_valid_o && d->out_ready_i, give = d->in_valid_i && d->in_ready_o;
    const Sample y = static_cast<Sample>(d->out_data_o);
    const int cnt = d->out_count_o;
    tick();
    if (give) ++sent;
    if (take) {
      const auto [ch, g] = expect[got];
      const Sample want = plane[ch][plan.member[plan.start[g]]];
      ASSERT_EQ(y, want) << "kernel stitch, channel " << ch << ", group " << g << " of " << plan.start[g + 1] - plan.start[g]
                         << ": expected " << want << ", RTL " << y;
      ASSERT_EQ(cnt, static_cast<int>(plan.start[g + 1] - plan.start[g]));
      ++got;
    }
  }
  const double mpc = static_cast<double>(beats.size()) / static_cast<double>(cycles - t0);
  std::printf("stitch %d groups (%.0f%% larger than pairs), %zu members, ready %.2f: %.3f members/clock\n", groups,
              100 * nonpair, beats.size(), ready_prob, mpc);
  // Pairs stream at one member per clock; a larger group costs its 26-clock division on top
  // (real tables are nearly all pairs: cowheavy at 257^2 has 7 cut-node groups beside about 700
  // pairs). At full rate the kernel needs no more than that, plus its pipeline's fill.
  if (ready_prob == 1.0) {
    uint64_t larger = 0;
    for (uint32_t g = 0; g < plan.groups; ++g) larger += plan.start[g + 1] - plan.start[g] > 2;
    const uint64_t bound = beats.size() + 3 * 26 * larger + 8;
    EXPECT_LE(cycles - t0, bound) << larger << " groups larger than a pair in each of 3 channels";
  }
}

TEST(StitchCosim, RealisticTableAtFullRate) { run_case(2000, 0.01, false, 1.0, 1); }
TEST(StitchCosim, EveryGroupSizeMatchesTheModel) { run_case(2000, 0.5, false, 1.0, 2); }
TEST(StitchCosim, ExtremeValues) { run_case(500, 0.3, true, 1.0, 3); }
TEST(StitchCosim, RandomBackPressure) { run_case(500, 0.3, false, 0.4, 4); }

}  // namespace
}  // namespace gv
