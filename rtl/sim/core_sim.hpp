// The decoder core (rtl/gv_core.sv) under Verilator with a model of its memory: the read port
// answers in request order after a fixed latency, both ports stall at random when asked to,
// and every access is bounds-checked. Gives the firmware (firmware/core_driver.hpp) its bus.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "firmware/core_driver.hpp"
#include "firmware/core_timing.hpp"
#include "host/io.hpp"

class VerilatedContext;
class Vgv_core;

namespace gv::sim {

struct MemoryOptions {
  int latency = 4;           // clocks from an accepted read request to its response (>= 1)
  double read_ready = 1.0;   // probability that the read port takes a request in a clock
  double write_ready = 1.0;  // likewise for the write port
  uint32_t seed = 1;
  uint64_t frame_limit = 50'000'000;  // clocks before wait() gives up on a frame
};

class CoreSim {
 public:
  CoreSim(size_t mem_bytes, const MemoryOptions& opt = {});
  ~CoreSim();
  CoreSim(const CoreSim&) = delete;
  CoreSim& operator=(const CoreSim&) = delete;

  uint8_t* mem() { return reinterpret_cast<uint8_t*>(mem_.data()); }
  size_t mem_len() const { return mem_len_; }
  void write_reg(uint32_t addr, uint32_t value);
  uint32_t read_reg(uint32_t addr);
  // The value last written to a register (the firmware's own record of it; the low-area core's
  // configuration registers do not read back).
  uint32_t written(uint32_t addr) const { return written_[(addr >> 2) % 64]; }
  // Clocks until STATUS.BUSY clears; false after `frame_limit` clocks. Calls the step observer
  // (if any) each time STATUS.STEP changes, before the step's first clock: the memory then
  // holds everything the steps before it wrote.
  bool wait_idle();
  void on_step(std::function<void(fw::Step)> f) { on_step_ = std::move(f); }
  void tick();
  uint64_t cycles() const { return cycles_; }
  // The first fault ("" if none): an out-of-bounds access (address and port) or a failed RTL
  // assertion (Verilator prints which). wait_idle() stops at it.
  const std::string& fault() const { return fault_; }
  fw::CoreBus bus();

 private:
  struct Pending {
    uint64_t due;
    uint64_t data;
  };
  void drive();
  std::unique_ptr<VerilatedContext> ctx_;
  std::unique_ptr<Vgv_core> dut_;
  std::vector<uint64_t> mem_;
  size_t mem_len_;
  MemoryOptions opt_;
  std::mt19937 rng_;
  std::bernoulli_distribution rd_rdy_, wr_rdy_;
  std::vector<Pending> queue_;  // responses in order
  size_t queue_head_ = 0;
  uint64_t cycles_ = 0;
  std::string fault_;
  std::function<void(fw::Step)> on_step_;
  uint32_t step_ = 0;
  uint32_t written_[64] = {};
  uint32_t beat_ = 8;  // bytes per beat of the memory port (CAPS.BEAT)
};

// One frame decoded through the core beside the model.
struct FrameStats {
  uint32_t display;
  FrameType type;
  fw::CoreCycles cycles;  // the core's own counters
  uint64_t ideal;         // the kernels' ideal: one sample per clock per kernel (see below)
  // Each START of the frame (one, or up to six channel by channel): what it asked
  // (firmware/core_timing.hpp, for the timed model) and the core's counters for it.
  struct Start {
    fw::CoreWork work;
    fw::CoreCycles cycles;
  };
  std::vector<Start> starts;
};
// The timed model's clocks for a frame: the sum over its STARTs.
uint64_t timed_clocks(const FrameStats& f, const fw::CoreCosts& c);

// A stream decoded through the core and through the model in lockstep (frame by frame, from
// the same packets). Every frame's samples are compared; the first mismatch stops the run and
// is described in `mismatch`: the kernel it points to, the frame, the channel and sample, and
// both values. The kernel is found by comparing the prediction first (affine, or blend for
// B-frames), then the reconstruction: a stitch member points to stitch, any other sample to idwt.
// Corrupt packets and frames that fail in the model are recovered from as §13 says.
//
// ideal = 3 m^2 per affine pass + 3 m^2 per blend pass + 3 x (the idwt's line samples:
// 2 g^2 per level grid g) + 3 x (stitch members): the cycles the kernels need at one sample per
// clock each, run one after another.
struct Lockstep {
  std::vector<FrameStats> frames;
  // Corrupt packets, failed and skipped frames, as "byte N: what", in stream order. The core
  // recovers by the rules of §13 (resume at the next sync, frames at the next I-frame); the
  // decoded frames and these events are checked against the model's own stream decoder, and a
  // difference is a mismatch.
  std::vector<std::string> events;
  std::vector<std::pair<uint32_t, std::string>> md5;  // display and frame MD5 of the core's output
  std::string mismatch;                               // "" if every frame matched
  std::string error;                                  // a stream or core error ("" if none)
  uint64_t sim_cycles = 0;
  double sim_seconds = 0;
};
// Cycles per frame type (I, P, B) and in all, against the ideal.
struct CycleSummary {
  uint64_t cycles[3] = {}, ideal[3] = {}, frames[3] = {}, total = 0, total_ideal = 0;
  double ratio() const { return total_ideal ? static_cast<double>(total) / static_cast<double>(total_ideal) : 0; }
};
CycleSummary summarize(const Lockstep& r);
// "I 37236 cycles/frame (ideal 35016, 1.063x), P ...": the per-type part of a report line.
std::string describe(const CycleSummary& s);

// `plan`: how the firmware lays frames out and starts them (firmware/core_driver.hpp).
Lockstep run_lockstep(const std::vector<uint8_t>& stream, int lod, const MemoryOptions& opt = {},
                      Progress* progress = nullptr, fw::CorePlan plan = fw::CorePlan::kAuto);

}  // namespace gv::sim
