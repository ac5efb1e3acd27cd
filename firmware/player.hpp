// The device program's decoding side: a stream's bytes, as they arrive, through the core. The
// model's stream decoder (model/decoder.hpp: packet framing, resynchronization after a corrupt
// packet, frames resuming at the next I-frame, §13) runs with the core's driver as its frame
// decoder, so the device reacts to a damaged stream frame for frame as the model does. Per
// frame the device keeps what it reports: the frame's MD5, its type and the core's cycles.
#pragma once

#include "firmware/core_driver.hpp"
#include "firmware/md5.hpp"

namespace gv::fw {

// CoreDriver in the frame-decoder shape BasicStreamDecoder takes. The "workspace" a sequence
// asks the application for is the core's memory: the sink's sequence callback grants it by
// returning the attached bus's memory, or refuses the sequence (kWorkspaceTooSmall) when the
// core's memory is too small for it.
class CoreFrames {
 public:
  void attach(const CoreBus& bus) { bus_ = bus; }
  // How frames are laid out and started (core_driver.hpp); from the next sequence on.
  void set_plan(CorePlan p) { plan_ = p; }
  const CoreBus& bus() const { return bus_; }
  static size_t workspace_bytes(const SequenceHeader& h, int lod) { return CoreDriver::memory_bytes(h, lod); }
  size_t workspace_needed(const SequenceHeader& h, int lod) const { return workspace_bytes(h, lod); }
  Status start(const SequenceHeader& h, int lod, uint8_t* ws, size_t len) {
    started_ = false;
    if (ws != bus_.mem || len > bus_.mem_len) return Status::kWorkspaceTooSmall;
    const Status s = drv_.start(h, lod, bus_, plan_);
    started_ = s == Status::kOk;
    return s;
  }
  void stop() { started_ = false; }
  bool started() const { return started_; }
  Status decode_frame(const uint8_t* payload, size_t len, DecodedFrame* out) {
    return drv_.decode_frame(payload, len, out);
  }
  void reset_references() { drv_.reset_references(); }
  const CoreDriver& driver() const { return drv_; }

 private:
  CoreBus bus_{};
  CoreDriver drv_;
  CorePlan plan_ = CorePlan::kAuto;
  bool started_ = false;
};

using Player = BasicStreamDecoder<CoreFrames>;

}  // namespace gv::fw
