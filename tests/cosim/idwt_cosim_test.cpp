// Co-simulation of rtl/idwt.sv (the line engine) under Verilator against gv::idwt, and of its
// low-area form rtl/idwt_serial.sv (built as variant `serial`, GV_SERIAL): the harness
// streams every column, then every row, of every level through the RTL as the decoder core
// will, and the whole 2-D result must equal the model's, word for word; cycles per sample are
// reported against the ideal of one per clock. Random coefficients (with the
// datapath clamp exercised), every filter, several grid sizes, and real cowheavy frames.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>
#include <vector>

#include "tests/cosim/seed.hpp"
#include "Vidwt.h"
#include "host/prepare.hpp"
#include "host/frame.hpp"
#include "host/mesh.hpp"
#include "model/idwt.hpp"
#include "tests/cosim/harness.hpp"
#include "verilated.h"

namespace gv {
namespace {

#ifdef GV_SERIAL
constexpr double kMinRate = 0.5;
#else
constexpr double kMinRate = 0.9;
#endif

struct Rtl {
  Harness<Vidwt> h{[](Vidwt& v) {
    v.in_valid_i = 0;
    v.out_ready_i = 0;
  }};
  Vidwt* d = h.dut.get();
  uint64_t& cycles = h.cycles;
  void tick() { h.tick(); }
  // Streams a batch of lines back to back through the engine (they overlap inside it), with
  // random output back-pressure with probability 1 - ready; results replace the inputs in order.
  void lines(std::vector<std::vector<Coef>>& batch, std::mt19937& rng, double ready) {
    size_t line_in = 0, pos_in = 0, line_out = 0, pos_out = 0, total = 0;
    for (const auto& l : batch) total += l.size();
    std::vector<std::vector<Coef>> out(batch.size());
    std::bernoulli_distribution rdy(ready);
    const uint64_t limit = cycles + 10 * total + 1000;
    while (line_out < batch.size()) {
      ASSERT_LT(cycles, limit) << "idwt: stalled";
      d->in_valid_i = line_in < batch.size();
      if (line_in < batch.size()) {
        d->len_i = static_cast<uint16_t>(batch[line_in].size());
        d->in_data_i = static_cast<uint32_t>(batch[line_in][pos_in]) & 0xFFFFFFu;
      }
      d->out_ready_i = rdy(rng);
      d->eval();
      const bool give = d->in_valid_i && d->in_ready_o, take = d->out_valid_o && d->out_ready_i;
      const int32_t y = static_cast<int32_t>(d->out_data_o << 8) >> 8;  // sign-extend 24 bits
      tick();
      if (give && ++pos_in == batch[line_in].size()) { ++line_in; pos_in = 0; }
      if (take) {
        out[line_out].push_back(y);
        if (++pos_out == batch[line_out].size()) { ++line_out; pos_out = 0; }
      }
    }
    d->in_valid_i = 0;
    batch.swap(out);
  }
};

// The 2-D synthesis of §5.4 driven line by line through the RTL engine.
void rtl_idwt(Rtl& r, std::vector<Coef>& data, int n, int levels, std::mt19937& rng, double ready) {
  for (int l = levels; l >= 1; --l) {
    const int st = 1 << (l - 1), g = ((n - 1) >> (l - 1)) + 1;
    auto at = [&](int y, int x) -> Coef& { return data[static_cast<size_t>(y * st) * n + x * st]; };
    std::vector<std::vector<Coef>> batch(g, std::vector<Coef>(g));
    for (int x = 0; x < g; ++x)  // every column of the level grid, then every row
      for (int y = 0; y < g; ++y) batch[x][y] = at(y, x);
    r.lines(batch, rng, ready);
    for (int x = 0; x < g; ++x)
      for (int y = 0; y < g; ++y) at(y, x) = batch[x][y];
    for (int y = 0; y < g; ++y)
      for (int x = 0; x < g; ++x) batch[y][x] = at(y, x);
    r.lines(batch, rng, ready);
    for (int y = 0; y < g; ++y)
      for (int x = 0; x < g; ++x) at(y, x) = batch[y][x];
  }
}

void compare(const std::vector<Coef>& coefs, int n, int levels, Filter f, int bit_depth, double ready, uint32_t seed,
             const char* what) {
  GV_SEEDED(seeded, seed);
  std::mt19937 rng(seeded);
  std::vector<Coef> model = coefs, rtl = coefs, tmp(static_cast<size_t>(n) * n);
  idwt(model.data(), n, levels, f, bit_depth, tmp.data());
  Rtl r;
  r.d->filter_i = static_cast<uint8_t>(f);
  r.d->bit_depth_i = static_cast<uint8_t>(bit_depth);
  const auto t0 = std::chrono::steady_clock::now();
  const uint64_t c0 = r.cycles;
  rtl_idwt(r, rtl, n, levels, rng, ready);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (size_t i = 0; i < model.size(); ++i)
    ASSERT_EQ(rtl[i], model[i]) << "kernel idwt (" << what << ", filter " << int(f) << ", n " << n << "): sample " << i
                                << " (row " << i / n << ", col " << i % n << "): expected " << model[i] << ", RTL " << rtl[i];
  // Samples through the engine: every level grid twice (columns, then rows).
  uint64_t samples = 0;
  for (int l = levels; l >= 1; --l) {
    const uint64_t g = ((n - 1) >> (l - 1)) + 1;
    samples += 2 * g * g;
  }
  const uint64_t cyc = r.cycles - c0;
  const double spc = static_cast<double>(samples) / cyc;
  std::printf("idwt %s filter %d n=%d L=%d ready=%.1f: %llu cycles for %llu line samples, %.3f samples/clock, %.2f M cycles/s simulated\n",
              what, int(f), n, levels, ready, static_cast<unsigned long long>(cyc), static_cast<unsigned long long>(samples), spc,
              cyc / secs / 1e6);
  // The fast form sustains nearly one sample per clock; the low-area one (GV_SERIAL,
  // rtl/idwt_serial.sv) must keep up with the low-area core's memory port, one read and one
  // write per sample: half a sample per clock.
  if (ready == 1.0 && n >= 65) { EXPECT_GE(spc, kMinRate) << "idwt must sustain " << kMinRate << " samples per clock"; }
}

TEST(IdwtCosim, RandomCoefficientsEveryFilterAndSize) {
  GV_SEEDED(seeded, 1);
  std::mt19937 rng(seeded);
  for (Filter f : {Filter::kLeGall53, Filter::kDD97, Filter::kDD137})
    for (auto [n, levels] : {std::pair{9, 3}, std::pair{33, 5}, std::pair{65, 6}, std::pair{49, 4}}) {
      std::vector<Coef> c(static_cast<size_t>(n) * n);
      std::normal_distribution<double> nd(0, 3000);
      for (Coef& v : c) v = static_cast<Coef>(std::lround(nd(rng)));
      compare(c, n, levels, f, 16, 1.0, 2, "random");
    }
}

TEST(IdwtCosim, FullSizeGrids) {
  GV_SEEDED(seeded, 9);
  std::mt19937 rng(seeded);
  for (auto [n, levels] : {std::pair{129, 7}, std::pair{257, 8}}) {
    std::vector<Coef> c(static_cast<size_t>(n) * n);
    std::normal_distribution<double> nd(0, 2000);
    for (Coef& v : c) v = static_cast<Coef>(std::lround(nd(rng)));
    compare(c, n, levels, Filter::kDD137, 16, 1.0, 10, "random");
  }
}

TEST(IdwtCosim, DatapathClampAndBackPressure) {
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

TEST(IdwtCosim, RealCowheavyFrames) {
  const std::filesystem::path d = std::filesystem::path(GV_SOURCE_DIR) / ".." / "shared" / "data" / "cowheavy";
  if (!std::filesystem::exists(d)) GTEST_SKIP() << "../shared/data not present (a fresh clone has no shared data)";
  std::vector<std::string> files = frame_files(d.string());
  files.resize(2);
  MeshAnimation m = load_frames(files, "cowheavy");
  PrepareOptions opt;
  opt.gim.n = 65;
  const Prepared p = prepare(m, opt);
  const Quantizer q = Quantizer::fit(p.video, 16);
  for (int t = 0; t < 2; ++t) {
    const Frame f = quantize(p.video.frames[t], q);
    for (int c = 0; c < 3; ++c) {
      // Real coefficients: the forward transform of a real geometry-image channel.
      std::vector<Coef> coefs(f.c[c].begin(), f.c[c].end()), tmp(coefs.size());
      ASSERT_EQ(fdwt(coefs.data(), 65, 6, Filter::kDD137, 16, tmp.data()), Status::kOk);
      compare(coefs, 65, 6, Filter::kDD137, 16, 1.0, 6 + c, "cowheavy");
    }
  }
}

}  // namespace
}  // namespace gv
