// Calibrates the timed model of the decoder core (firmware/core_timing.hpp) against the
// verilated core, and compares the two. Built twice: core_timing_fit (the fast core, read
// latency 4) and core_timing_fit_lowarea (the UP5K's low-area core, read latency 2).
//
//   core_timing_fit [--data DIR] [--csv FILE]
//
// 1. Training: synthetic sequences (gv's ball) at every grid the core takes, global and local
//    transforms and blends, 1 to 16 patches, I P and B frames, through the verilated core; the
//    costs per unit of work are the least-squares fit of its clocks per frame (Eigen), printed
//    in Q16 as firmware/core_timing.cpp holds them.
// 2. Check: the conformance vectors (tests/vectors) and, with --data, cowheavy's first 6 frames
//    at 65, 129 and 257 (the low-area core: 65 only): the verilated clocks per frame and those of
//    the costs in firmware/core_timing.cpp, per stream and frame type, and their ratio.
#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "firmware/core_timing.hpp"
#include "host/encoder.hpp"
#include "host/io.hpp"
#include "host/mesh.hpp"
#include "host/prepare.hpp"
#include "host/synth.hpp"
#include "rtl/sim/core_sim.hpp"

namespace fs = std::filesystem;
using namespace gv;

namespace {

#ifdef GV_LOWAREA
constexpr bool kLowArea = true;
const fw::CoreCosts& kCosts = fw::kLowAreaCoreCosts;
constexpr int kLatency = 2;
const int kGrids[] = {17, 33, 65};
#else
constexpr bool kLowArea = false;
const fw::CoreCosts& kCosts = fw::kFastCoreCosts;
constexpr int kLatency = 4;
const int kGrids[] = {17, 33, 65, 129, 257};
#endif

// One counter's least-squares fit, weighted by 1/clocks (relative error), features with a
// negative cost dropped and the rest refitted (costs are clocks: never negative).
std::vector<double> fit(const std::vector<std::vector<double>>& x, const std::vector<double>& y) {
  const size_t k = x.empty() ? 0 : x[0].size();
  std::vector<bool> on(k, true);
  std::vector<double> c(k, 0.0);
  for (size_t round = 0; round < k; ++round) {
    std::vector<size_t> cols;
    for (size_t j = 0; j < k; ++j)
      if (on[j]) cols.push_back(j);
    Eigen::MatrixXd a(static_cast<long>(x.size()), static_cast<long>(cols.size()));
    Eigen::VectorXd b(static_cast<long>(y.size()));
    for (size_t i = 0; i < x.size(); ++i) {
      const double w = 1.0 / std::max(1.0, y[i]);
      for (size_t j = 0; j < cols.size(); ++j) a(static_cast<long>(i), static_cast<long>(j)) = w * x[i][cols[j]];
      b(static_cast<long>(i)) = w * y[i];
    }
    const Eigen::VectorXd s = a.colPivHouseholderQr().solve(b);
    std::fill(c.begin(), c.end(), 0.0);
    bool negative = false;
    for (size_t j = 0; j < cols.size(); ++j) {
      c[cols[j]] = s(static_cast<long>(j));
      if (c[cols[j]] < 0) {
        on[cols[j]] = false;
        negative = true;
      }
    }
    if (!negative) break;
    for (size_t j = 0; j < k; ++j)
      if (!on[j]) c[j] = 0;
  }
  return c;
}

sim::Lockstep run(const std::vector<uint8_t>& s, const std::string& name) {
  sim::MemoryOptions mo;
  mo.latency = kLatency;
  sim::Lockstep r = sim::run_lockstep(s, 0, mo);
  if (!r.mismatch.empty() || !r.error.empty()) {
    std::fprintf(stderr, "core_timing_fit: %s: %s%s\n", name.c_str(), r.mismatch.c_str(), r.error.c_str());
    std::exit(1);
  }
  return r;
}

std::vector<uint8_t> ball(int n, int patches, TransformMode p, BlendMode b, int frames) {
  EncodeConfig c;
  c.n = n;
  c.frames = frames;
  c.gop = frames;
  c.bframes = 1;
  c.patches = patches;
  c.pmode = p;
  c.bmode = b;
  c.bpv = 4;
  return encode_video(synth::ball(n, frames), c).stream;
}

}  // namespace

int main(int argc, char** argv) {
  std::string data, csv;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--data" && i + 1 < argc) data = argv[++i];
    else if (a == "--csv" && i + 1 < argc) csv = argv[++i];
    else {
      std::printf("usage: %s [--data DIR] [--csv FILE]\n(see the comment at the top of bench/core_timing_fit.cpp)\n", argv[0]);
      return a == "-h" || a == "--help" ? 0 : 2;
    }
  }
  std::printf("core timing: %s core, read latency %d\n", kLowArea ? "low-area" : "fast", kLatency);
  // 1. Training: each counter against its own work.
  std::vector<std::vector<double>> xp, xi, xs;
  std::vector<double> yp, yi, ys, yo;
  std::ofstream out;
  if (!csv.empty()) {
    out.open(csv);
    out << "stream,type,m,levels,samples,table_words,affine,blend,affine_terms,blend_terms,line_samples,lines,passes,members,"
           "larger,cycles,cyc_pred,cyc_idwt,cyc_stitch\n";
  }
  for (int n : kGrids)
    for (int patches : {1, 2, 4})  // the patch grid P: P^2 patches
      for (bool identity : {false, true}) {
        if (identity && patches > 1) continue;
        const TransformMode pm = identity ? TransformMode::kIdentity : patches == 1 ? TransformMode::kGlobal : TransformMode::kLocal;
        const BlendMode bm = patches == 1 ? BlendMode::kGlobal : BlendMode::kLocal;
        const std::string name = "ball " + std::to_string(n) + " patches " + std::to_string(patches * patches) +
                                 (identity ? " identity" : "");
        const std::vector<uint8_t> s = ball(n, patches, pm, bm, 4);
        for (int lod = 0; lod <= (n >= 65 ? 1 : 0); ++lod) {
          sim::MemoryOptions mo;
          mo.latency = kLatency;
          const sim::Lockstep r = sim::run_lockstep(s, lod, mo);
          if (!r.mismatch.empty() || !r.error.empty()) {
            std::fprintf(stderr, "core_timing_fit: %s: %s%s\n", name.c_str(), r.mismatch.c_str(), r.error.c_str());
            return 1;
          }
          for (const sim::FrameStats& fs : r.frames)
          for (const sim::FrameStats::Start& f : fs.starts) {  // a START is a row of the fit
            const fw::CoreWork& w = f.work;
            const fw::CoreCycles& y = f.cycles;
            // The fast kernels take a beat a clock; the serial engine a term a clock.
            if (kLowArea)
              xp.push_back({1.0, double(w.table_words), double(w.affine), double(w.affine_terms), double(w.blend),
                            double(w.blend_terms)});
            else
              xp.push_back({1.0, double(w.table_words), double(w.affine), 0.0, double(w.blend), 0.0});
            yp.push_back(y.prediction);
            if (w.samples) {  // a PRED_ONLY START has no idwt
              xi.push_back({1.0, double(w.line_samples), double(w.lines), double(w.passes)});
              yi.push_back(y.idwt);
            }
            if (w.members) {
              xs.push_back({1.0, double(w.members), double(w.larger)});
              ys.push_back(y.stitch);
            }
            yo.push_back(double(y.total) - y.prediction - y.idwt - y.stitch);
            if (out)
              out << name << " lod " << lod << "," << "IPB"[static_cast<int>(fs.type)] << "," << w.m << "," << w.levels << ","
                  << w.samples << "," << w.table_words << "," << w.affine << "," << w.blend << "," << w.affine_terms << ","
                  << w.blend_terms << "," << w.line_samples << "," << w.lines << "," << w.passes << "," << w.members << ","
                  << w.larger << "," << y.total << "," << y.prediction << "," << y.idwt << "," << y.stitch << "\n";
          }
        }
      }
  const std::vector<double> cp = fit(xp, yp), ci = fit(xi, yi), cs = fit(xs, ys);
  double other = 0;
  for (double v : yo) other += v;
  other /= std::max<size_t>(1, yo.size());
  auto q = [](double v) { return static_cast<long long>(std::llround(v * 65536)); };
  std::printf("fit over %zu training STARTs; firmware/core_timing.cpp:\n", yp.size());
  std::printf("  {\"%s\", %lld, %lld, %lld, %lld, %lld, %lld, %lld, %lld, %lld, %lld, %lld, %lld, %lld, %lld}\n",
              kCosts.name, q(cp[0]), q(cp[1]), q(cp[2]), q(cp[3]), q(cp[4]), q(cp[5]), q(ci[0]), q(ci[1]), q(ci[2]),
              q(ci[3]), q(cs[0]), q(cs[1]), q(cs[2]), q(other));
  std::printf("  clocks: prediction %.1f + %.3f/table word + %.4f/affine beat + %.4f/affine term + %.4f/blend beat + "
              "%.4f/blend term; idwt %.1f + %.4f/line sample + %.3f/line + %.2f/pass; stitch %.1f + %.4f/member + "
              "%.2f/larger group; other %.1f\n",
              cp[0], cp[1], cp[2], cp[3], cp[4], cp[5], ci[0], ci[1], ci[2], ci[3], cs[0], cs[1], cs[2], other);

  // 2. Check, with the costs the firmware holds.
  std::vector<std::pair<std::string, std::vector<uint8_t>>> check;
  const fs::path vec = fs::path(GV_SOURCE_DIR) / "tests" / "vectors";
  for (const auto& e : fs::directory_iterator(vec))
    if (e.path().extension() == ".gv") check.push_back({e.path().stem().string(), read_file(e.path().string())});
  for (int n : kGrids)
    if (n >= 65) check.push_back({"ball " + std::to_string(n) + "x" + std::to_string(n), ball(n, 4, TransformMode::kLocal, BlendMode::kLocal, 5)});
  if (!data.empty()) {
    std::vector<std::string> files = frame_files((fs::path(data) / "cowheavy").string());
    files.resize(6);
    const MeshAnimation m = load_frames(files, "cowheavy");
    for (int n : kGrids) {
      if (n < 65) continue;
      PrepareOptions opt;
      opt.gim.n = n;
      const Prepared p = prepare(m, opt);
      EncodeConfig ec;
      ec.n = n;
      ec.frames = 6;
      ec.gop = 6;
      ec.bframes = 1;
      ec.patches = 4;
      ec.bpv = 4;
      ec.vertices = 2904;
      check.push_back({"cowheavy " + std::to_string(n) + "x" + std::to_string(n), encode_video(p.video, ec).stream});
    }
  }
  std::sort(check.begin(), check.end());
  double worst_check = 0;
  std::printf("\n| stream | type | frames | verilated clocks/frame | timed model | ratio |\n|---|---|---|---|---|---|\n");
  for (const auto& [name, s] : check) {
    const sim::Lockstep r = run(s, name);
    for (int t = 0; t < 3; ++t) {
      uint64_t got = 0, est = 0, frames = 0;
      for (const sim::FrameStats& f : r.frames)
        if (static_cast<int>(f.type) == t) {
          got += f.cycles.total;
          est += sim::timed_clocks(f, kCosts);
          ++frames;
        }
      if (!frames) continue;
      const double ratio = double(est) / double(got);
      worst_check = std::max(worst_check, std::fabs(ratio - 1));
      std::printf("| %s | %c | %llu | %llu | %llu | %.3f |\n", name.c_str(), "IPB"[t], static_cast<unsigned long long>(frames),
                  static_cast<unsigned long long>(got / frames), static_cast<unsigned long long>(est / frames), ratio);
    }
  }
  std::printf("\nworst stream and frame type off by %.1f%%\n", 100 * worst_check);
  return 0;
}
