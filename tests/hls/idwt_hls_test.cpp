// SystemC co-simulation of kernel `idwt`: hls/idwt.hpp and rtl/idwt.sv (Verilated with --sc)
// side by side on one clock, fed the same lines under the same output back-pressure, both
// compared with gv::idwt word for word. The 2-D synthesis of §5.4 is driven line by line as the
// decoder core drives it: every column of each level grid, then every row. Inputs as in
// tests/cosim/idwt_cosim_test.cpp: random coefficients for every filter and size, the datapath
// clamp, reduced bit depth with back-pressure, and real cowheavy frames. Cycles per sample of
// each are printed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "Vidwt.h"
#include "hls/idwt.hpp"
#include "model/idwt.hpp"
#include "tests/cosim/seed.hpp"
#include "tests/hls/bench.hpp"

namespace gv {
namespace {

using test::Job;
using test::Lane;

constexpr int kMaxGrid = 257;
using HlsIdwt = hls::Idwt<kMaxGrid>;
using Lines = std::vector<std::vector<Coef>>;

struct IdwtBench : test::BenchBase {
  // The HLS kernel's signals.
  sc_signal<sc_uint<2>> h_filter{"h_filter"};
  sc_signal<sc_uint<5>> h_bit_depth{"h_bit_depth"};
  sc_signal<sc_uint<HlsIdwt::kLenBits>> h_len{"h_len"};
  sc_signal<bool> h_in_valid{"h_in_valid"}, h_in_ready{"h_in_ready"}, h_out_valid{"h_out_valid"};
  sc_signal<sc_int<hls::kCoefBits>> h_in_data{"h_in_data"}, h_out_data{"h_out_data"};
  // The RTL kernel's (Verilator's port types).
  sc_signal<uint32_t> r_filter{"r_filter"}, r_bit_depth{"r_bit_depth"}, r_len{"r_len"};
  sc_signal<bool> r_in_valid{"r_in_valid"}, r_in_ready{"r_in_ready"}, r_out_valid{"r_out_valid"};
  sc_signal<uint32_t> r_in_data{"r_in_data"}, r_out_data{"r_out_data"};
  HlsIdwt hls{"hls"};
  Vidwt rtl{"rtl"};

  explicit IdwtBench(sc_module_name name) : BenchBase(name) {
    hls.clk(clock);
    hls.rst_n(rst_n);
    hls.filter(h_filter);
    hls.bit_depth(h_bit_depth);
    hls.len(h_len);
    hls.in_valid(h_in_valid);
    hls.in_ready(h_in_ready);
    hls.in_data(h_in_data);
    hls.out_valid(h_out_valid);
    hls.out_ready(out_ready);
    hls.out_data(h_out_data);
    rtl.clk_i(clock);
    rtl.rst_ni(rst_n);
    rtl.filter_i(r_filter);
    rtl.bit_depth_i(r_bit_depth);
    rtl.len_i(r_len);
    rtl.in_valid_i(r_in_valid);
    rtl.in_ready_o(r_in_ready);
    rtl.in_data_i(r_in_data);
    rtl.out_valid_o(r_out_valid);
    rtl.out_ready_i(out_ready);
    rtl.out_data_o(r_out_data);
  }
  void idle() override {
    h_in_valid = false;
    r_in_valid = false;
  }
  void configure(int filter, int bit_depth) {
    h_filter = filter;
    r_filter = filter;
    h_bit_depth = bit_depth;
    r_bit_depth = bit_depth;
    reset();
  }

  // Streams lines back to back through both kernels (hls: lh, rtl: lr; their results replace
  // them), the output ready with probability `ready`. Adds each one's clocks to ch and cr.
  void lines(Lines& lh, Lines& lr, double ready, std::mt19937& rng, uint64_t& ch, uint64_t& cr) {
    size_t total = 0;
    for (const auto& l : lh) total += l.size();
    Lines oh(lh.size()), orr(lr.size());
    Lane h, r;
    auto place = [](const Lines& in, Lines& out, size_t k, Coef v) {
      size_t line = 0;
      while (k >= in[line].size()) k -= in[line++].size();
      if (out[line].empty()) out[line].reserve(in[line].size());
      out[line].push_back(v);
    };
    auto at = [](const Lines& in, size_t k, size_t* len) {
      size_t line = 0;
      while (k >= in[line].size()) k -= in[line++].size();
      *len = in[line].size();
      return in[line][k];
    };
    std::bernoulli_distribution rdy(ready);
    bool ready_q = false;
    const uint64_t limit = now + 10 * total + 1000;
    while ((h.got < total || r.got < total) && now < limit) {
      h.edge(h_in_ready.read(), h_out_valid.read(), ready_q, now,
             [&](size_t k) { place(lh, oh, k, static_cast<Coef>(h_out_data.read().to_int())); });
      r.edge(r_in_ready.read(), r_out_valid.read(), ready_q, now, [&](size_t k) {
        place(lr, orr, k, static_cast<int32_t>(r_out_data.read() << 8) >> 8);  // sign-extend 24 bits
      });
      ready_q = rdy(rng);
      out_ready = ready_q;
      size_t len = 0;
      h.valid = h.sent < total;
      h_in_valid = h.valid;
      if (h.valid) {
        h_in_data = at(lh, h.sent, &len);
        h_len = static_cast<unsigned>(len);
      }
      r.valid = r.sent < total;
      r_in_valid = r.valid;
      if (r.valid) {
        r_in_data = static_cast<uint32_t>(at(lr, r.sent, &len)) & 0xFFFFFFu;
        r_len = static_cast<uint32_t>(len);
      }
      tick();
    }
    h_in_valid = false;
    r_in_valid = false;
    if (h.got < total || r.got < total)
      ADD_FAILURE() << "idwt stalled: HLS gave " << h.got << ", RTL " << r.got << " of " << total << " samples";
    ch += h.cycles();
    cr += r.cycles();
    lh.swap(oh);
    lr.swap(orr);
  }
};

IdwtBench& bench() {
  static IdwtBench* b = new IdwtBench("idwt_bench");  // SystemC owns modules for the whole run
  return *b;
}

// One pass of the 2-D synthesis (§5.4) over both kernels' grids: every column of the level grid
// (vertical) or every row.
void pass(std::vector<Coef>& dh, std::vector<Coef>& dr, int n, int st, int g, bool columns, double ready,
          std::mt19937& rng, uint64_t& ch, uint64_t& cr) {
  auto idx = [&](int line, int k) {
    const int y = columns ? k : line, x = columns ? line : k;
    return static_cast<size_t>(y * st) * n + static_cast<size_t>(x * st);
  };
  Lines lh(g, std::vector<Coef>(g)), lr(g, std::vector<Coef>(g));
  for (int line = 0; line < g; ++line)
    for (int k = 0; k < g; ++k) {
      lh[line][k] = dh[idx(line, k)];
      lr[line][k] = dr[idx(line, k)];
    }
  IdwtBench& b = bench();
  test::run_job(b.job, [&] { b.lines(lh, lr, ready, rng, ch, cr); }, 20ull * g * g + 10000);
  for (int line = 0; line < g; ++line)
    for (int k = 0; k < g && k < static_cast<int>(lh[line].size()) && k < static_cast<int>(lr[line].size()); ++k) {
      dh[idx(line, k)] = lh[line][k];
      dr[idx(line, k)] = lr[line][k];
    }
}

void compare(const std::vector<Coef>& coefs, int n, int levels, Filter f, int bit_depth, double ready, uint32_t seed,
             const char* what) {
  GV_SEEDED(seeded, seed);
  std::mt19937 rng(seeded);
  std::vector<Coef> model = coefs, dh = coefs, dr = coefs, tmp(static_cast<size_t>(n) * n);
  idwt(model.data(), n, levels, f, bit_depth, tmp.data());
  IdwtBench& b = bench();
  test::run_job(b.job, [&] { b.configure(static_cast<int>(f), bit_depth); }, 100);
  uint64_t ch = 0, cr = 0, samples = 0;
  for (int l = levels; l >= 1; --l) {
    const int st = 1 << (l - 1), g = ((n - 1) >> (l - 1)) + 1;
    pass(dh, dr, n, st, g, true, ready, rng, ch, cr);
    pass(dh, dr, n, st, g, false, ready, rng, ch, cr);
    samples += 2ull * g * g;
  }
  for (size_t i = 0; i < model.size(); ++i)
    if (dh[i] != model[i] || dr[i] != model[i]) {
      ADD_FAILURE() << "kernel idwt (" << what << ", filter " << int(f) << ", n " << n << ", B " << bit_depth
                    << "): sample " << i << " (row " << i / n << ", col " << i % n << "): model " << model[i]
                    << ", HLS " << dh[i] << ", RTL " << dr[i];
      return;
    }
  std::printf("idwt %s filter %d n=%d L=%d ready=%.1f: %llu line samples; HLS %.3f, RTL %.3f samples/clock\n", what,
              int(f), n, levels, ready, static_cast<unsigned long long>(samples), double(samples) / ch,
              double(samples) / cr);
  // Once its first line is in, the HLS form emits one sample a clock while it loads the next.
  if (ready == 1.0 && n >= 65) EXPECT_GE(double(samples) / ch, 0.9) << "HLS idwt must sustain 0.9 samples per clock";
}

TEST(IdwtHls, RandomCoefficientsEveryFilterAndSize) {
  GV_SEEDED(seeded, 1);
  std::mt19937 rng(seeded);
  for (Filter f : {Filter::kLeGall53, Filter::kDD97, Filter::kDD137})
    for (auto [n, levels] : {std::pair{3, 1}, std::pair{5, 2}, std::pair{9, 3}, std::pair{33, 5}, std::pair{65, 6},
                             std::pair{49, 4}}) {
      std::vector<Coef> c(static_cast<size_t>(n) * n);
      std::normal_distribution<double> nd(0, 3000);
      for (Coef& v : c) v = static_cast<Coef>(std::lround(nd(rng)));
      compare(c, n, levels, f, 16, 1.0, 2, "random");
    }
}

TEST(IdwtHls, FullSizeGrid) {
  GV_SEEDED(seeded, 9);
  std::mt19937 rng(seeded);
  const int n = 257;
  std::vector<Coef> c(static_cast<size_t>(n) * n);
  std::normal_distribution<double> nd(0, 2000);
  for (Coef& v : c) v = static_cast<Coef>(std::lround(nd(rng)));
  compare(c, n, 8, Filter::kDD137, 16, 1.0, 10, "random");
}

TEST(IdwtHls, DatapathClampAndBackPressure) {
  GV_SEEDED(seeded, 3);
  std::mt19937 rng(seeded);
  const int n = 33;
  const Coef lim = 1 << 23;
  std::vector<Coef> c(static_cast<size_t>(n) * n);
  for (Coef& v : c) v = (rng() & 1) ? lim - 1 - static_cast<Coef>(rng() % 16) : -lim + static_cast<Coef>(rng() % 16);
  compare(c, n, 5, Filter::kDD137, 16, 0.6, 4, "clamping");
  std::vector<Coef> b(static_cast<size_t>(n) * n);
  for (Coef& v : b) v = static_cast<Coef>(rng() % 512) - 256;
  compare(b, n, 5, Filter::kDD97, 12, 0.3, 5, "8-bit back-pressure");
}

TEST(IdwtHls, RealCowheavyFrames) {
  const test::RealSequence* s = test::cowheavy65();
  if (!s) GTEST_SKIP() << "../shared/data not present (a fresh clone has no shared data)";
  for (const Frame& f : s->frames)
    for (int c = 0; c < 3; ++c) {
      // Real coefficients: the forward transform of a real geometry-image channel.
      std::vector<Coef> coefs(f.c[c].begin(), f.c[c].end()), tmp(coefs.size());
      ASSERT_EQ(fdwt(coefs.data(), 65, 6, Filter::kDD137, 16, tmp.data()), Status::kOk);
      compare(coefs, 65, 6, Filter::kDD137, 16, 1.0, 6 + c, "cowheavy");
    }
}

}  // namespace
}  // namespace gv
