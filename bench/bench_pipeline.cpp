// bench_pipeline: the host pipeline's figures, each beside its baseline in the same run.
//   bench_pipeline prepare SEQ   per stage seconds of gv prepare (load, validate, cut,
//                                parametrize, rasterize, total) on 1 thread and on all
//   bench_pipeline encode DIR    frames/s of gv encode from a prepared folder per predictor
//                                choice: identity, global, local, auto, and auto coding every
//                                predictor (--close-call 0, the exhaustive baseline)
// Each figure is the least of --repeat runs. Nothing is written to disk.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "fast/kernels.hpp"
#include "host/encoder.hpp"
#include "host/mesh.hpp"
#include "host/prepare.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::vector<int> thread_counts(const std::string& list) {
  std::vector<int> out;
  std::stringstream ss(list);
  for (std::string part; std::getline(ss, part, ',');) {
    const int n = part == "all" ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency())) : std::stoi(part);
    if (n < 1 || n > 1024) throw std::runtime_error("--threads: " + part + " is not 1..1024 or all");
    out.push_back(n);
  }
  return out;
}

int bench_prepare(const std::string& seq, int size, int cut_frames, int repeat, const std::vector<int>& threads) {
  std::printf("prepare %s at %dx%d, least of %d runs (s)\n", seq.c_str(), size, size, repeat);
  std::printf("%8s %7s %8s %7s %11s %9s %7s %9s %9s\n", "threads", "load", "validate", "cut", "parametrize", "rasterize",
              "total", "stretch", "speedup");
  double base = 0;
  for (int t : threads) {
    gv::fast::set_threads(t);
    gv::PrepareTimes best;
    best.load = best.validate = best.cut = best.parametrize = best.rasterize = std::numeric_limits<double>::infinity();
    double stretch = 0;
    for (int r = 0; r < repeat; ++r) {
      auto t0 = Clock::now();
      gv::MeshAnimation m = gv::load_animation(seq);
      const double load = since(t0);
      t0 = Clock::now();
      gv::validate(m);
      const double val = since(t0);
      gv::PrepareOptions opt;
      opt.gim.n = size;
      opt.cut.frames = cut_frames;
      const gv::Prepared p = gv::prepare(m, opt);
      best.load = std::min(best.load, load);
      best.validate = std::min(best.validate, val);
      best.cut = std::min(best.cut, p.times.cut);
      best.parametrize = std::min(best.parametrize, p.times.parametrize);
      best.rasterize = std::min(best.rasterize, p.times.rasterize);
      stretch = p.param.stretch.final;
    }
    const double total = best.load + best.validate + best.cut + best.parametrize + best.rasterize;
    if (base == 0) base = total;
    std::printf("%8d %7.3f %8.3f %7.3f %11.3f %9.3f %7.3f %9.4f %8.2fx\n", t, best.load, best.validate, best.cut,
                best.parametrize, best.rasterize, total, stretch, base / total);
  }
  return 0;
}

int bench_encode(const std::string& dir, double bpv, int frames, int repeat, const std::vector<int>& threads) {
  gv::GeometryVideo video = gv::read_prepared(dir);
  if (frames > 0 && static_cast<size_t>(frames) < video.frames.size()) video.frames.resize(frames);
  const double vertices = static_cast<double>(gv::prepared_vertices(dir));
  struct Mode {
    const char* name;
    bool choose;
    gv::TransformMode pmode;
    double close_call;
  };
  const Mode modes[] = {{"identity", false, gv::TransformMode::kIdentity, 0},
                        {"global", false, gv::TransformMode::kGlobal, 0},
                        {"local", false, gv::TransformMode::kLocal, 0},
                        {"auto", true, gv::TransformMode::kLocal, gv::EncodeConfig{}.close_call},
                        {"auto, exhaustive", true, gv::TransformMode::kLocal, 0}};
  std::printf("encode %s: %zu frames at %dx%d, %.2f bits per vertex per frame, GOP 20, least of %d runs\n", dir.c_str(),
              video.frames.size(), video.n, video.n, bpv, repeat);
  std::printf("%-17s %8s %10s %10s %8s\n", "predict", "threads", "frames/s", "bytes", "bpvf");
  for (const Mode& mode : modes)
    for (int t : threads) {
      gv::fast::set_threads(t);
      gv::EncodeConfig c;
      c.n = video.n;
      c.frames = static_cast<int>(video.frames.size());
      c.vertices = vertices;
      c.bpv = bpv;
      c.bframes = 0;
      c.choose = mode.choose;
      c.pmode = mode.pmode;
      c.close_call = mode.close_call;
      double best = std::numeric_limits<double>::infinity();
      size_t bytes = 0;
      for (int r = 0; r < repeat; ++r) {
        const auto t0 = Clock::now();
        const gv::EncodeResult e = gv::encode_video(video, c);
        best = std::min(best, since(t0));
        bytes = e.stream.size();
      }
      std::printf("%-17s %8d %10.1f %10zu %8.3f\n", mode.name, t, c.frames / best, bytes,
                  8.0 * bytes / (vertices * c.frames));
    }
  // gv encode's defaults (host/gv.cpp cmd_encode): GOP 250, one B-frame at 0.06, the P-frame share
  // searched (--pbits auto), repeats, auto predictors; the slope pass against every frame at its
  // share (--allocate shares), its baseline.
  std::printf("gv encode's defaults (GOP 250, 1 B-frame, --pbits auto), least of %d runs\n", repeat);
  std::printf("%-17s %8s %10s %10s %8s\n", "allocate", "threads", "frames/s", "bytes", "bpvf");
  for (const bool slope : {false, true})
    for (int t : threads) {
      gv::fast::set_threads(t);
      gv::EncodeConfig c;
      c.bpv = bpv;
      c.gop = 250;
      c.bframes = 1;
      c.b_share = 0.06;
      c.choose = true;
      c.slope = slope;
      c.keep_recon = false;
      double best = std::numeric_limits<double>::infinity();
      size_t bytes = 0;
      for (int r = 0; r < repeat; ++r) {
        const auto t0 = Clock::now();
        const gv::EncodeResult e = gv::encode_prepared(video, c, vertices, true);
        best = std::min(best, since(t0));
        bytes = e.stream.size();
      }
      const double n = static_cast<double>(video.frames.size());
      std::printf("%-17s %8d %10.1f %10zu %8.3f\n", slope ? "slope" : "shares", t, n / best, bytes, 8.0 * bytes / (vertices * n));
    }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_pipeline: the host pipeline's figures, each beside its baseline in the same run"};
  app.require_subcommand(1);
  int repeat = 3;
  std::string threads = "1,all";
  app.add_option("--repeat", repeat, "runs of each figure; the least time is printed (default 3)")->check(CLI::Range(1, 100));
  app.add_option("--threads", threads, "thread counts to run, comma-separated, 'all' for every core (default 1,all)");

  auto* prep = app.add_subcommand("prepare", "per stage seconds of gv prepare on a mesh animation");
  std::string seq;
  int size = 257, cut_frames = 0;
  prep->add_option("SEQ", seq, "mesh animation: a folder of OBJ/PLY frames, a glob, or glTF")->required();
  prep->add_option("--size", size, "geometry-image grid (default 257)")->check(CLI::Range(9, 4097));
  prep->add_option("--cut-frames", cut_frames, "frames of the cut's stretch average (default 0: all)")->check(CLI::Range(0, 1000000));

  auto* enc = app.add_subcommand("encode", "frames/s of gv encode per predictor choice on a prepared folder");
  std::string dir;
  double bpv = 4;
  int frames = 0;
  enc->add_option("DIR", dir, "a folder written by gv prepare")->required();
  enc->add_option("--bpv", bpv, "bits per vertex per frame (default 4)")->check(CLI::Range(0.01, 1e6));
  enc->add_option("--frames", frames, "encode only the first N frames (default all)")->check(CLI::Range(0, 1000000));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;  // usage errors exit 2, as gv's do
  }
  try {
    const std::vector<int> t = thread_counts(threads);
    if (*prep) return bench_prepare(seq, size, cut_frames, repeat, t);
    return bench_encode(dir, bpv, frames, repeat, t);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_pipeline: %s\n", e.what());
    return 1;
  }
}
