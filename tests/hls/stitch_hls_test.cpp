// SystemC co-simulation of kernel `stitch`: hls/stitch.hpp and rtl/stitch.sv (verilated with
// --sc) side by side, fed the same member beats under the same output back-pressure, both
// compared with gv::stitch group by group. Inputs as in tests/cosim/stitch_cosim_test.cpp
// (pairs and cut-node groups of every size 2..16, extreme values, back-pressure) and cowheavy's
// own stitch plan at 65x65 over its real geometry images. Members per clock of each are printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "Vstitch.h"
#include "hls/stitch.hpp"
#include "model/stitch.hpp"
#include "tests/cosim/harness.hpp"
#include "tests/cosim/seed.hpp"
#include "tests/hls/bench.hpp"

namespace gv::test {
namespace {

struct StitchBench : BenchBase {
  sc_signal<bool> h_in_valid, h_in_ready, h_in_last, h_out_valid;
  sc_signal<sc_int<hls::kSampleBits>> h_in_data, h_out_data;
  sc_signal<sc_uint<hls::kCountBits>> h_in_count, h_out_count;
  sc_signal<bool> r_in_valid, r_in_ready, r_in_last, r_out_valid;
  sc_signal<uint32_t> r_in_data, r_out_data, r_in_count, r_out_count;
  hls::Stitch hls{"hls"};
  Vstitch rtl{"rtl"};

  explicit StitchBench(sc_module_name name) : BenchBase(name) {
    hls.clk(clock);
    hls.rst_n(rst_n);
    hls.in_valid(h_in_valid);
    hls.in_ready(h_in_ready);
    hls.in_data(h_in_data);
    hls.in_last(h_in_last);
    hls.in_count(h_in_count);
    hls.out_valid(h_out_valid);
    hls.out_ready(out_ready);
    hls.out_data(h_out_data);
    hls.out_count(h_out_count);
    rtl.clk_i(clock);
    rtl.rst_ni(rst_n);
    rtl.in_valid_i(r_in_valid);
    rtl.in_ready_o(r_in_ready);
    rtl.in_data_i(r_in_data);
    rtl.in_last_i(r_in_last);
    rtl.in_count_i(r_in_count);
    rtl.out_valid_o(r_out_valid);
    rtl.out_ready_i(out_ready);
    rtl.out_data_o(r_out_data);
    rtl.out_count_o(r_out_count);
  }
  void idle() override {
    h_in_valid = false;
    r_in_valid = false;
  }

  struct Beat {
    Sample v;
    bool last;
    int count;
  };
  struct Result {
    Sample avg;
    int count;
  };
  // Resets both kernels and streams `beats`; results (one per group) into hy and ry.
  void run(const std::vector<Beat>& beats, size_t outs, double ready, std::mt19937& rng, std::vector<Result>& hy,
           std::vector<Result>& ry, uint64_t& ch, uint64_t& cr) {
    reset();
    hy.assign(outs, {});
    ry.assign(outs, {});
    Lane h, r;
    std::bernoulli_distribution rdy(ready);
    bool ready_q = false;
    const uint64_t limit = now + 64 * beats.size() + 1000;
    while ((h.got < outs || r.got < outs) && now < limit) {
      h.edge(h_in_ready.read(), h_out_valid.read(), ready_q, now, [&](size_t k) {
        hy[k] = {static_cast<Sample>(h_out_data.read().to_int()), static_cast<int>(h_out_count.read())};
      });
      r.edge(r_in_ready.read(), r_out_valid.read(), ready_q, now, [&](size_t k) {
        ry[k] = {static_cast<Sample>(r_out_data.read()), static_cast<int>(r_out_count.read())};
      });
      ready_q = rdy(rng);
      out_ready = ready_q;
      h.valid = h.sent < beats.size();
      h_in_valid = h.valid;
      if (h.valid) {
        h_in_data = beats[h.sent].v;
        h_in_last = beats[h.sent].last;
        h_in_count = beats[h.sent].count;
      }
      r.valid = r.sent < beats.size();
      r_in_valid = r.valid;
      if (r.valid) {
        r_in_data = static_cast<uint16_t>(beats[r.sent].v);
        r_in_last = beats[r.sent].last;
        r_in_count = static_cast<uint32_t>(beats[r.sent].count);
      }
      tick();
    }
    h_in_valid = false;
    r_in_valid = false;
    if (h.got < outs || r.got < outs)
      ADD_FAILURE() << "stalled: HLS gave " << h.got << ", RTL " << r.got << " of " << outs << " averages";
    ch = h.cycles();
    cr = r.cycles();
  }
};

StitchBench& bench() {
  static StitchBench* b = new StitchBench("stitch_bench");  // SystemC owns modules for the whole run
  return *b;
}

// Stitches three planes of n x n samples by `plan` in both kernels and in the model.
void run_case(const StitchPlan& plan, const std::vector<Sample> planes[3], double ready, std::mt19937& rng,
              const std::string& what) {
  std::vector<Sample> model[3] = {planes[0], planes[1], planes[2]};
  Sample* mp[3] = {model[0].data(), model[1].data(), model[2].data()};
  stitch(mp, plan);
  std::vector<StitchBench::Beat> beats;
  std::vector<std::pair<int, uint32_t>> groups;  // (channel, group) of each result, in order
  size_t larger = 0;
  for (int ch = 0; ch < 3; ++ch)
    for (uint32_t g = 0; g < plan.groups; ++g) {
      const int count = static_cast<int>(plan.start[g + 1] - plan.start[g]);
      for (uint32_t k = plan.start[g]; k < plan.start[g + 1]; ++k)
        beats.push_back({planes[ch][plan.member[k]], k + 1 == plan.start[g + 1], count});
      groups.push_back({ch, g});
      larger += count > 2;
    }
  StitchBench& b = bench();
  std::vector<StitchBench::Result> hy, ry;
  uint64_t ch = 0, cr = 0;
  run_job(b.job, [&] { b.run(beats, groups.size(), ready, rng, hy, ry, ch, cr); }, 100ull * beats.size() + 10000);
  for (size_t k = 0; k < groups.size(); ++k) {
    const auto [c, g] = groups[k];
    const Sample want = model[c][plan.member[plan.start[g]]];
    const int count = static_cast<int>(plan.start[g + 1] - plan.start[g]);
    if (hy[k].avg != want || ry[k].avg != want || hy[k].count != count || ry[k].count != count) {
      ADD_FAILURE() << "kernel stitch (" << what << "), channel " << c << ", group " << g << " of " << count
                    << " members: model " << want << ", HLS " << hy[k].avg << " (count " << hy[k].count << "), RTL "
                    << ry[k].avg << " (count " << ry[k].count << ")";
      return;
    }
  }
  std::printf("stitch %s: %zu groups (%zu larger than pairs), %zu members, ready %.2f; HLS %.3f, RTL %.3f members/clock\n",
              what.c_str(), groups.size(), larger, beats.size(), ready, double(beats.size()) / ch,
              double(beats.size()) / cr);
  if (ready == 1.0) EXPECT_GE(double(beats.size()) / ch, 0.99) << "HLS stitch must take a member every clock";
}

void random_case(int groups, double nonpair, bool extremes, double ready, uint32_t seed) {
  GV_SEEDED(seeded, seed);
  std::mt19937 rng(seeded);
  const int n = 129, area = n * n;
  std::vector<uint32_t> start, member;
  random_stitch_groups(groups, nonpair, area, rng, start, member);
  const StitchPlan plan{static_cast<uint32_t>(groups), start.data(), member.data()};
  std::vector<Sample> planes[3];
  for (auto& p : planes) {
    p.resize(area);
    for (Sample& v : p) {
      const int r = static_cast<int>(rng() % 65536) - 32768;
      v = static_cast<Sample>(extremes ? (rng() % 2 ? 32767 : -32768) : r);
    }
  }
  run_case(plan, planes, ready, rng, extremes ? "extreme values" : "random");
}

TEST(StitchHls, RealisticTableAtFullRate) { random_case(2000, 0.01, false, 1.0, 1); }
TEST(StitchHls, EveryGroupSizeMatchesTheModel) { random_case(2000, 0.5, false, 1.0, 2); }
TEST(StitchHls, ExtremeValues) { random_case(500, 0.3, true, 1.0, 3); }
TEST(StitchHls, RandomBackPressure) { random_case(500, 0.3, false, 0.4, 4); }

TEST(StitchHls, RealCowheavyPlanAndFrames) {
  const RealSequence* s = cowheavy65();
  if (!s) GTEST_SKIP() << "../shared/data not present (a fresh clone has no shared data)";
  GV_SEEDED(seeded, 5);
  std::mt19937 rng(seeded);
  // The frames as a lossy decode leaves them: seam twins no longer equal (noise of +-64).
  for (const Frame& f : s->frames) {
    std::vector<Sample> planes[3] = {f.c[0], f.c[1], f.c[2]};
    for (auto& p : planes)
      for (Sample& v : p) v = static_cast<Sample>(std::clamp(int(v) + static_cast<int>(rng() % 129) - 64, -32768, 32767));
    run_case(s->plan, planes, 1.0, rng, "cowheavy");
  }
}

}  // namespace
}  // namespace gv::test
