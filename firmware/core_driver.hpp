// gv firmware: the driver of the decoder core (rtl/gv_core.sv, register map docs/registers.md).
// It does the branchy, sequential part of decoding a frame with the model's own code (parsing,
// side information, entropy decoding, the reference-buffer rules of docs/bitstream.md §13), lays
// the frame's buffers out in the memory it shares with the core, programs the registers and
// waits for the core. No heap, no exceptions: it builds with the model's freestanding flags.
#pragma once

#include "firmware/core_regs.hpp"
#include "model/common.hpp"
#include "model/affine.hpp"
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
};

// The core's cycle counters of the last frame.
struct CoreCycles {
  uint32_t total = 0, prediction = 0, idwt = 0, stitch = 0;
};

class CoreDriver {
 public:
  // Shared memory needed for sequences with header `h` at level of detail `lod`.
  static size_t memory_bytes(const SequenceHeader& h, int lod);
  // Starts a sequence: checks the core's ID, derives the stitch member list and the packed
  // weights into shared memory. `h`'s stitch view must be valid during this call only.
  Status start(const SequenceHeader& h, int lod, const CoreBus& bus);
  // Decodes one frame packet payload through the core. On error the references are unchanged.
  // kHardwareFault: the core reported an error or did not finish (core_error() says which).
  Status decode_frame(const uint8_t* payload, size_t len, DecodedFrame* out);
  void reset_references() { refs_.reset(); }
  const CoreCycles& cycles() const { return cycles_; }
  // Plane c of the last P/B-frame's prediction, as the core left it in shared memory.
  const Sample* prediction(int c) const { return plane_ptr(pred_from_, c); }
  uint32_t core_error() const { return error_; }
  bool started() const { return started_; }
  int lod() const { return lod_; }

 private:
  uint32_t frame_addr(int store) const { return frames_ + static_cast<uint32_t>(store) * 3u * plane_; }
  const Sample* plane_ptr(uint32_t addr, int c) const;
  void write_affine_table(uint32_t at, const AffineParams& ap);
  CoreBus bus_{};
  SequenceHeader h_{};
  int lod_ = 0, m_ = 0;
  bool started_ = false;
  uint32_t plane_ = 0, cplane_ = 0;
  uint32_t frames_ = 0, coef_ = 0, weights_ = 0, aff_[2] = {}, blend_ = 0, list_ = 0, list_count_ = 0;
  uint8_t* ework_ = nullptr;
  size_t ework_len_ = 0;
  int32_t affine_[2][kMaxPatchGrid * kMaxPatchGrid * kAffineCoefs] = {};
  int32_t blendc_[kMaxPatchGrid * kMaxPatchGrid * kBlendCoefs] = {};
  int32_t centers_[2][kMaxPatchGrid * kMaxPatchGrid * kChannels] = {};
  RefBuffer refs_;
  CoreCycles cycles_{};
  uint32_t pred_from_ = 0;
  uint32_t error_ = 0;
};

}  // namespace gv::fw
