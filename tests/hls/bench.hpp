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
#include <functional>
#include <memory>
#include <random>
#include <vector>

#include <systemc.h>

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

// Runs `job` on a bench whose thread polls it (see Bench below), until it is done or `limit`
// clocks pass. Returns false on a stall.
inline bool run_job(Job& job, std::function<void()> body, uint64_t limit) {
  job.body = std::move(body);
  job.done = false;
  for (uint64_t t = 0; !job.done && t < limit; t += 1000) sc_start(1000 * kClockNs, SC_NS);
  if (!job.done) ADD_FAILURE() << "the job stalled for " << limit << " clocks";
  return job.done;
}

}  // namespace gv::test

// Each test binary's entry point: SystemC calls sc_main, which runs GoogleTest. The bench is
// elaborated by the first test that needs it (GoogleTest's listing elaborates nothing).
int sc_main(int argc, char* argv[]) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
