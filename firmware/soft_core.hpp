// The decoder core's register contract (docs/registers.md) in software, over the model's kernels:
// the stand-in for rtl/gv_core.sv where there is no FPGA beside the processor (the firmware under
// QEMU, firmware/qemu/). A START validates the configuration by the ERROR rules, then runs what
// docs/registers.md "What one START does" lists, reading and writing the buffers in the shared
// memory in their documented formats: the affine and blend tables and the weight words as the
// firmware packed them, the member list entry by entry. It has no clock: its cycle registers
// give the timed model's clocks for the frame (firmware/core_timing.hpp; the fast core's costs
// unless set_timing says otherwise), and STATUS is never BUSY after a START returns.
//
// Everything it reads (registers, tables, weight words, member list) is checked before use: an
// address or extent beyond the memory is RANGE, a malformed list is STITCH, a weight entry naming
// a patch beyond the table's count is COUNT (the RTL would use whatever its table memory holds
// there); nothing is read or written outside `mem`.
#pragma once

#include "firmware/core_driver.hpp"
#include "firmware/core_regs.hpp"
#include "firmware/core_timing.hpp"
#include "model/affine.hpp"
#include "model/blend.hpp"

namespace gv::fw {

class SoftCore {
 public:
  // `mem` (8-byte aligned) is the memory the core and the firmware share; `tmp` is the idwt's
  // scratch: M*M coefficients for the largest grid side M it accepts (CAPS.MAX_GRID).
  SoftCore(uint8_t* mem, size_t mem_len, Coef* tmp, size_t tmp_len)
      : mem_(mem), mem_len_(mem_len), tmp_(tmp), tmp_len_(tmp_len) {}
  // The bus the firmware drives (register port, completion, the shared memory).
  CoreBus bus();
  void write(uint32_t reg, uint32_t value);
  uint32_t read(uint32_t reg) const;
  // The costs its cycle registers estimate with (nullptr: they read 0).
  void set_timing(const CoreCosts* costs) { costs_ = costs; }
  // The work of the last START (valid when it started a frame).
  const CoreWork& work() const { return work_; }
  // The largest grid side this core accepts (CAPS.MAX_GRID).
  static constexpr uint32_t kMaxGrid = kMaxGridDefault;

 private:
  uint32_t cfg(uint32_t reg) const { return reg_[reg / 4]; }
  // OPS.ONE_CHAN's channel, or -1 for all three.
  int chan() const {
    return field::kOpsOneChan.get(cfg(kOps)) ? static_cast<int>(field::kOpsChan.get(cfg(kOps))) : -1;
  }
  uint32_t check() const;   // the ERROR bits START would set
  uint32_t run();           // one frame; returns ERROR bits found while running (STITCH, COUNT)
  bool extent(uint32_t addr, uint64_t bytes) const { return addr <= mem_len_ && bytes <= mem_len_ - addr; }
  uint32_t map_affine(int r);
  uint32_t map_blend();
  uint32_t stitch();
  template <class Run>
  uint32_t chunks(size_t area, bool local, uint32_t count, Run run) const;
  void unpack_weights(uint32_t at, size_t first, size_t n, uint32_t count, WeightEntry* out, bool* bad) const;
  Sample* plane(uint32_t addr, int c) const {
    return reinterpret_cast<Sample*>(mem_ + addr + static_cast<uint32_t>(c) * cfg(kPlane));
  }

  uint8_t* mem_;
  size_t mem_len_;
  Coef* tmp_;
  size_t tmp_len_;
  uint32_t reg_[kNumRegs] = {};
  uint32_t error_ = 0;
  bool done_ = false;
  const CoreCosts* costs_ = &kFastCoreCosts;
  CoreWork work_;
  CoreEstimate est_;
  AffineRow rows_[256 * kChannels] = {};
  BlendRow blend_rows_[256 * kChannels] = {};
};

}  // namespace gv::fw
