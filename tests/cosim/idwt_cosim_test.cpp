// Co-simulation of rtl/idwt.sv (the line engine) under Verilator against gv::idwt: the harness
// drives every column and row of every level through the RTL as the decoder core will, and the
// whole 2-D result must equal the model's, word for word. Random coefficients (with the
// datapath clamp exercised), every filter, several grid sizes, and real cowheavy frames.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>
#include <vector>

#include "Vidwt.h"
#include "host/prepare.hpp"
#include "host/frame.hpp"
#include "host/mesh.hpp"
#include "model/idwt.hpp"
#include "verilated.h"

namespace gv {
namespace {

struct Rtl {
  std::unique_ptr<VerilatedContext> ctx;
  std::unique_ptr<Vidwt> d;
  uint64_t cycles = 0;
  Rtl() : ctx(new VerilatedContext) {
    ctx->randReset(2);
    d.reset(new Vidwt(ctx.get()));
    d->in_valid_i = 0;
    d->out_ready_i = 0;
    d->clk_i = 0;
    d->rst_ni = 0;
    d->eval();
    for (int i = 0; i < 4; ++i) tick();
    d->rst_ni = 1;
    tick();
  }
  ~Rtl() { d->final(); }
  void tick() {
    d->clk_i = 1;
    d->eval();
    d->clk_i = 0;
    d->eval();
    ++cycles;
  }
  // Synthesises one line through the engine; random output back-pressure with `ready`.
  void line(std::vector<Coef>& x, std::mt19937& rng, double ready) {
    d->len_i = static_cast<uint16_t>(x.size());
    size_t sent = 0, got = 0;
    std::bernoulli_distribution rdy(ready);
    const uint64_t limit = cycles + 10 * x.size() + 100;
    while (got < x.size()) {
      ASSERT_LT(cycles, limit) << "idwt: line stalled";
      d->in_valid_i = sent < x.size();
      if (sent < x.size()) d->in_data_i = static_cast<uint32_t>(x[sent]) & 0xFFFFFFu;
      d->out_ready_i = rdy(rng);
      d->eval();
      const bool give = d->in_valid_i && d->in_ready_o, take = d->out_valid_o && d->out_ready_i;
      const int32_t y = static_cast<int32_t>(d->out_data_o << 8) >> 8;  // sign-extend 24 bits
      tick();
      if (give) ++sent;
      if (take) x[got++] = y;
    }
    d->in_valid_i = 0;
  }
};

// The 2-D synthesis of §5.4 driven line by line through the RTL engine.
void rtl_idwt(Rtl& r, std::vector<Coef>& data, int n, int levels, std::mt19937& rng, double ready) {
  for (int l = levels; l >= 1; --l) {
    const int st = 1 << (l - 1), g = ((n - 1) >> (l - 1)) + 1;
    std::vector<Coef> line(g);
    for (int x = 0; x < g; ++x) {  // columns
      for (int y = 0; y < g; ++y) line[y] = data[static_cast<size_t>(y * st) * n + x * st];
      r.line(line, rng, ready);
      for (int y = 0; y < g; ++y) data[static_cast<size_t>(y * st) * n + x * st] = line[y];
    }
    for (int y = 0; y < g; ++y) {  // rows
      for (int x = 0; x < g; ++x) line[x] = data[static_cast<size_t>(y * st) * n + x * st];
      r.line(line, rng, ready);
      for (int x = 0; x < g; ++x) data[static_cast<size_t>(y * st) * n + x * st] = line[x];
    }
  }
}

void compare(const std::vector<Coef>& coefs, int n, int levels, Filter f, int bit_depth, double ready, uint32_t seed,
             const char* what) {
  std::mt19937 rng(seed);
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
  std::printf("idwt %s filter %d n=%d L=%d ready=%.1f: %llu cycles, %.3f samples/clock, %.2f M cycles/s simulated\n", what,
              int(f), n, levels, ready, static_cast<unsigned long long>(cyc), static_cast<double>(samples) / cyc,
              cyc / secs / 1e6);
}

TEST(IdwtCosim, RandomCoefficientsEveryFilterAndSize) {
  std::mt19937 rng(1);
  for (Filter f : {Filter::kLeGall53, Filter::kDD97, Filter::kDD137})
    for (auto [n, levels] : {std::pair{9, 3}, std::pair{33, 5}, std::pair{65, 6}, std::pair{49, 4}}) {
      std::vector<Coef> c(static_cast<size_t>(n) * n);
      std::normal_distribution<double> nd(0, 3000);
      for (Coef& v : c) v = static_cast<Coef>(std::lround(nd(rng)));
      compare(c, n, levels, f, 16, 1.0, 2, "random");
    }
}

TEST(IdwtCosim, DatapathClampAndBackPressure) {
  std::mt19937 rng(3);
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
