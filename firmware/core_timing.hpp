// gv firmware: the decoder core's clocks per frame, estimated from what one START asks of it
// (docs/registers.md, "What one START does") without running it. The software core reports the
// estimate in its cycle registers, the platform model (platform/) times the core with it, and
// `gv rtl` prints it beside the RTL's own counters. Integer arithmetic only (the firmware's
// freestanding build has no floating point).
//
// The estimate is linear in the work: costs per unit of work for one configuration of the core
// and its memory, calibrated by least squares against the verilated core
// (bench/core_timing_fit.cpp) and checked against it within 5% per frame type on every stream
// the core co-simulation decodes (tests/cosim/core_cosim_test.cpp).
#pragma once

#include <stddef.h>
#include <stdint.h>

namespace gv::fw {

// The work of one START, from the registers as the firmware wrote them and the tables the core
// will read (the weights, the member list). Each count is over the START's channels (three, or
// one with OPS.ONE_CHAN; "3" below); a PRED_ONLY START has no idwt or stitch work.
struct CoreWork {
  uint32_t m = 0, levels = 0;
  uint64_t samples = 0;       // 3 m^2: the coefficients loaded, the samples reconstructed
  uint64_t table_words = 0;   // affine and blend table words loaded (64-bit)
  uint64_t affine = 0;        // channel-samples through affine: 3 m^2 per pass
  uint64_t blend = 0;         // through blend: 3 m^2
  uint64_t affine_terms = 0;  // the serial engine's issue clocks: 4 per weight entry used, 4 for a global beat
  uint64_t blend_terms = 0;   // 3 per weight entry used, 3 for a global beat
  uint64_t line_samples = 0;  // idwt: 3 x the sum over the level grids g of 2 g^2 (LEVELS 0: 3 m^2, one read)
  uint64_t lines = 0;         // idwt lines: 3 x the sum of 2 g
  uint64_t passes = 0;        // idwt passes: 3 x 2 LEVELS
  uint64_t members = 0;       // stitch members: 3 x STITCH_COUNT
  uint64_t larger = 0;        // stitch groups of more than two members (divided, not halved): 3 x their count
};

// reg[k]: the value written to the register at offset 4k (kNumRegs entries); caps: the core's
// CAPS (its weight word format). A table or list beyond mem[0..mem_len) counts as empty.
CoreWork core_work(const uint32_t* reg, const uint8_t* mem, size_t mem_len, uint32_t caps);

// Clocks per unit of work in Q16 (65536 = one clock), for one configuration and memory, by the
// core's own counters: CYC_PRED (prediction: table loads, affine, blend), CYC_IDWT, CYC_STITCH,
// and the clocks of a frame outside them.
struct CoreCosts {
  const char* name;
  int64_t pred, table_word, affine, affine_term, blend, blend_term;  // CYC_PRED: per START, per unit
  int64_t idwt, line_sample, line, pass;          // CYC_IDWT
  int64_t stitch, member, larger;                // CYC_STITCH (its per-frame cost only with members)
  int64_t other;                                 // the rest of CYCLES
};
// The estimate of each counter: CYCLES, CYC_PRED, CYC_IDWT, CYC_STITCH.
struct CoreEstimate {
  uint64_t total = 0, pred = 0, idwt = 0, stitch = 0;
};
CoreEstimate core_estimate(const CoreWork& w, const CoreCosts& c);
inline uint64_t core_cycles(const CoreWork& w, const CoreCosts& c) { return core_estimate(w, c).total; }

// The two configurations, each at the memory it was calibrated on (rtl/sim/core_sim.hpp): the
// fast core (64-bit port, read latency 4) and the low-area one of the UP5K (16-bit port, read
// latency 2, as rtl/spram_ctrl.sv), both ports always ready.
extern const CoreCosts kFastCoreCosts;
extern const CoreCosts kLowAreaCoreCosts;

}  // namespace gv::fw
