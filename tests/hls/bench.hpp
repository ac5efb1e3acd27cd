// Shared plumbing of the SystemC co-simulations in tests/hls: each test binary elaborates one
// bench (an hls/ kernel and the Verilated RTL kernel it mirrors, side by side on one clock),
// then GoogleTest's tests hand it jobs one at a time and run the simulation until the job is
// done. A job streams one stimulus into both kernels, each with its own handshake, under one
// random output back-pressure, and collects what each gave; the test compares both with the
// model.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <systemc.h>

#include "host/frame.hpp"
#include "host/mesh.hpp"
#include "host/prepare.hpp"
#include "model/stitch.hpp"
#include "model/syntax.hpp"
#include "model/syntax_enc.hpp"
#include "model/weights.hpp"

namespace gv::test {

inline constexpr double kClockNs = 10;

// One kernel's side of a streamed job, as the testbench sees it at each clock edge.
struct Lane {
  size_t sent = 0, got = 0;
  bool valid = false;      // in_valid as driven for the period that ends at this edge
  uint64_t first = 0, last = 0;  // clocks of the first input and the last output beat
  // At an edge: `ready` and `out_valid` are the kernel's outputs in the period before it.
  void edge(bool ready, bool out_valid, bool out_ready, uint64_t clock, const std::function<void(size_t)>& take) {
    if (valid && ready) {
      if (sent == 0) first = clock;
      ++sent;
    }
    if (out_valid && out_ready) {
      take(got++);
      last = clock;
    }
  }
  uint64_t cycles() const { return last - first + 1; }
};

// The bench's side of a job: a body that runs inside the testbench's clocked thread.
struct Job {
  std::function<void()> body;
  bool done = true;
};

// A bench's clock, reset and job loop: its thread idles (the kernels' inputs quiet, idle()) until
// a job comes, runs its body, and idles again. A bench adds its kernels and their signals.
struct BenchBase : sc_module {
  sc_clock clock{"clock", kClockNs, SC_NS};
  sc_in<bool> clk{"clk"};
  sc_signal<bool> rst_n{"rst_n"}, out_ready{"out_ready"};
  Job job;
  uint64_t now = 0;  // clocks since the start

  SC_HAS_PROCESS(BenchBase);
  explicit BenchBase(sc_module_name name) : sc_module(name) {
    clk(clock);
    SC_CTHREAD(thread, clk.pos());
  }
  virtual void idle() = 0;
  void tick() {
    wait();
    ++now;
  }
  // Both kernels held in reset for three clocks (their configuration inputs set before).
  void reset() {
    rst_n = false;
    for (int i = 0; i < 3; ++i) tick();
    rst_n = true;
    tick();
  }
  void thread() {
    rst_n = false;
    out_ready = false;
    idle();
    tick();
    while (true) {
      while (job.done) tick();
      job.body();
      job.done = true;
    }
  }
};

// Runs `job` on a bench whose thread polls it (BenchBase), until it is done or `limit`
// clocks pass. Returns false on a stall.
inline bool run_job(Job& job, std::function<void()> body, uint64_t limit) {
  job.body = std::move(body);
  job.done = false;
  for (uint64_t t = 0; !job.done && t < limit; t += 1000) sc_start(1000 * kClockNs, SC_NS);
  if (!job.done) ADD_FAILURE() << "the job stalled for " << limit << " clocks";
  return job.done;
}

// Real inputs: cowheavy's first two frames prepared at 65x65 and quantized to 16 bits, with the
// sequence's own stitch plan and patch weights (4x4 patches), as the encoder would write them.
// nullptr when ../shared/data is absent (a fresh clone has none).
struct RealSequence {
  std::vector<Frame> frames;
  std::vector<uint8_t> header_bytes;
  SequenceHeader header{};
  std::vector<uint32_t> start, member;
  StitchPlan plan;
  std::vector<WeightEntry> weights;
};
inline const RealSequence* cowheavy65() {
  static std::unique_ptr<RealSequence> r;
  static bool tried = false;
  if (tried) return r.get();
  tried = true;
  const std::filesystem::path d = std::filesystem::path(GV_SOURCE_DIR) / ".." / "shared" / "data" / "cowheavy";
  if (!std::filesystem::exists(d)) return nullptr;
  std::vector<std::string> files = frame_files(d.string());
  files.resize(2);
  MeshAnimation m = load_frames(files, "cowheavy");
  PrepareOptions opt;
  opt.gim.n = 65;
  const Prepared p = prepare(m, opt);
  auto s = std::make_unique<RealSequence>();
  const Quantizer q = Quantizer::fit(p.video, 16);
  for (const auto& f : p.video.frames) s->frames.push_back(quantize(f, q));
  SequenceParams sp;
  sp.n = 65;
  sp.levels = 6;
  sp.patch_grid = 4;
  sp.overlap = 64 / 4;
  sp.stitch = p.video.stitch;
  s->header_bytes = write_sequence_payload(sp);
  EXPECT_EQ(parse_sequence_header(s->header_bytes.data(), s->header_bytes.size(), &s->header), Status::kOk);
  s->start.resize(stitch_plan_words(65));
  s->member.resize(stitch_plan_words(65));
  s->plan = build_stitch_plan(s->header, 0, s->start.data(), s->member.data());
  s->weights.resize(weight_entries(65));
  std::vector<uint8_t> scratch(weights_scratch_bytes(65));
  EXPECT_EQ(derive_weights(s->header, s->plan, s->weights.data(), scratch.data(), scratch.size()), Status::kOk);
  r = std::move(s);
  return r.get();
}

}  // namespace gv::test

// Each test binary's entry point: SystemC calls sc_main, which runs GoogleTest. The bench is
// elaborated by the first test that needs it (GoogleTest's listing elaborates nothing).
int sc_main(int argc, char* argv[]) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
