// gv firmware: the driver of the decoder core (rtl/gv_core.sv, register map docs/registers.md).
// It does the branchy, sequential part of decoding a frame with the model's own code (parsing,
// side information, entropy decoding, the reference-buffer rules of docs/bitstream.md §13), lays
// the frame's buffers out in the memory it shares with the core, programs the registers and
// waits for the core. No heap, no exceptions: it builds with the model's freestanding flags.
#pragma once

#include "firmware/core_regs.hpp"
#include "model/common.hpp"
#include "model/affine.hpp"
#include "model/blend.hpp"
#include "model/decoder.hpp"
#include "model/stitch.hpp"
#include "model/syntax.hpp"
#include "model/weights.hpp"

namespace gv::fw {

// The register contract (offsets, fields, ERROR bits, formats) is firmware/core_regs.hpp,
// generated from rtl/gv_core_regs.json by scripts/regtool.py.
// Names of the ERROR bits, for messages: "grid size/levels", ...
const char* core_error_text(uint32_t bit);

// How the firmware reaches the core: its registers, its completion, and the memory both share
// (the core's address 0 is mem[0]).
struct CoreBus {
  void* ctx = nullptr;
  void (*write)(void* ctx, uint32_t reg, uint32_t value) = nullptr;
  uint32_t (*read)(void* ctx, uint32_t reg) = nullptr;
  // Returns when STATUS.BUSY is clear (on a board: sleeps until irq_o). False if the core did
  // not finish within the bus's own limit.
  bool (*wait)(void* ctx) = nullptr;
  uint8_t* mem = nullptr;
  size_t mem_len = 0;
  // A core whose memory is behind a link (the UP5K board's SPI, docs/spi.md) rather than `mem`
  // itself: `mem` is the firmware's copy, put sends mem[at, at + len) to the core's memory and
  // get fetches it back. The driver puts what it wrote (weights, list, tables, coefficients)
  // before the core reads it and gets each frame it decoded, a plane at a time in channel order
  // (in the channel plan each plane while the core predicts the next). nullptr: the memory is
  // shared.
  void (*put)(void* ctx, uint32_t at, size_t len) = nullptr;
  void (*get)(void* ctx, uint32_t at, size_t len) = nullptr;
};

// The core's cycle counters of the last frame.
struct CoreCycles {
  uint32_t total = 0, prediction = 0, idwt = 0, stitch = 0;
};

// How a frame is laid out and started (core_driver.cpp, Layout): in one START over buffers of
// whole frames, or channel by channel (OPS.ONE_CHAN) over one coefficient plane and one
// prediction plane, six STARTs at most, which fits the memory of the UP5K board. kAuto: channel
// by channel on a core that takes nothing else (CAPS.CHAN_ONLY: the low-area one), else by frame.
enum class CorePlan : uint8_t { kAuto, kFrame, kChannel };

// The memory a plan gives the core's buffers (bytes; the firmware's own scratch follows them).
struct CoreMemory {
  size_t frames, coefficients, weights, tables, list, total;
};

class CoreDriver {
 public:
  // The buffers of `plan` (kFrame or kChannel) for header `h` at level of detail `lod`, on a core
  // with a 16-bit port (narrow: WEIGHT48 words) or a 64-bit one.
  static CoreMemory memory_plan(const SequenceHeader& h, int lod, CorePlan plan, bool narrow);
  // Shared memory needed for sequences with header `h` at level of detail `lod` (by either plan).
  static size_t memory_bytes(const SequenceHeader& h, int lod);
  // Starts a sequence: checks the core's ID, derives the stitch member list and the packed
  // weights into shared memory. `h`'s stitch view must be valid during this call only.
  Status start(const SequenceHeader& h, int lod, const CoreBus& bus, CorePlan plan = CorePlan::kAuto);
  // Decodes one frame packet payload through the core. On error the references are unchanged.
  // kHardwareFault: the core reported an error or did not finish (core_error() says which).
  Status decode_frame(const uint8_t* payload, size_t len, DecodedFrame* out);
  void reset_references() { refs_.reset(); }
  const CoreCycles& cycles() const { return cycles_; }
  uint32_t core_error() const { return error_; }
  bool started() const { return started_; }
  int lod() const { return lod_; }

 private:
  uint32_t frame_addr(int store) const { return frames_ + static_cast<uint32_t>(store) * 3u * plane_; }
  const Sample* plane_ptr(uint32_t addr, int c) const;
  // A table of every channel's rows (chan < 0) or of channel chan's.
  void write_affine_table(uint32_t at, const AffineParams& ap, int chan);
  void write_blend_table(const BlendParams& bp, int chan);
  // OPS of the frame for channel chan (< 0: all), PRED_ONLY for its prediction alone.
  uint32_t ops_for(int chan, bool pred_only) const;
  // One START with `ops`: go starts it, finish waits for it and adds its cycle counters to the
  // frame's.
  void go(uint32_t ops);
  Status finish();
  // mem[at, at + len) to the core's memory (CoreBus::put), if it is behind a link.
  void send(uint32_t at, size_t len);
  // The plane at `at` from the core's memory into `mem` (CoreBus::get), if it is behind a link.
  void fetch(uint32_t at);
  CoreBus bus_{};
  SequenceHeader h_{};
  int lod_ = 0, m_ = 0;
  bool started_ = false, per_channel_ = false;
  uint64_t ops_ = 0;
  uint32_t plane_ = 0, cplane_ = 0;
  uint32_t frames_ = 0, coef_ = 0, weights_ = 0, aff_[2] = {}, blend_ = 0, list_ = 0, list_count_ = 0;
  uint8_t* ework_ = nullptr;
  size_t ework_len_ = 0;
  int32_t affine_[2][kMaxPatchGrid * kMaxPatchGrid * kAffineCoefs] = {};
  int32_t blendc_[kMaxPatchGrid * kMaxPatchGrid * kBlendCoefs] = {};
  int32_t centers_[2][kMaxPatchGrid * kMaxPatchGrid * kChannels] = {};
  RefBuffer refs_;
  CoreCycles cycles_{};
  uint32_t error_ = 0;
};

}  // namespace gv::fw
