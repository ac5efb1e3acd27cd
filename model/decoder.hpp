// gv reference model: frame reconstruction, the reference buffer and the stream decoder
// (docs/bitstream.md §12-§13). Allocation-free: the caller provides one workspace buffer.
#pragma once

#include "common.hpp"
#include "entropy.hpp"
#include "stitch.hpp"
#include "syntax.hpp"
#include "weights.hpp"

namespace gv {

// The reference buffer of §13: which of three frame stores hold the older (slot 0) and the newer
// (slot 1) reference, and their display indices. Shared by the model's decoder and the firmware
// that drives the hardware core, so both apply the same rules.
struct RefBuffer {
  int slot[2] = {-1, -1};
  uint32_t display[2] = {};
  // The store holding display index `d` (the newer reference first), or -1.
  int find(uint32_t d) const {
    for (int s = 1; s >= 0; --s)
      if (slot[s] >= 0 && display[s] == d) return slot[s];
    return -1;
  }
  // The store a new frame is decoded into: the first that is not a reference.
  int free_store() const {
    int dst = 0;
    while (dst == slot[0] || dst == slot[1]) ++dst;
    return dst;
  }
  // After an I- or P-frame decoded into `store`: it becomes the newer reference.
  void push(int store, uint32_t d) {
    slot[0] = slot[1];
    display[0] = display[1];
    slot[1] = store;
    display[1] = d;
  }
  void reset() { slot[0] = slot[1] = -1; }
};

struct DecodedFrame {
  uint32_t display;
  FrameType type;
  int n;                                // grid side at the decoded level of detail
  const Sample* plane[kChannels];       // valid until the next decode_frame call
  ChannelStats stats[kChannels];
};

class Decoder {
 public:
  // Workspace for decoding sequences with header `h` at level of detail `lod` (0 = full).
  static size_t workspace_bytes(const SequenceHeader& h, int lod);
  // Starts a sequence: derives the stitch plan and patch weights. `h`'s stitch view must be valid
  // during this call only. lod must be <= h.levels.
  Status start(const SequenceHeader& h, int lod, uint8_t* ws, size_t ws_len);
  // Decodes one frame packet payload. On error the reference buffer is left as it was.
  Status decode_frame(const uint8_t* payload, size_t len, DecodedFrame* out);
  // The prediction of frame `fh` from the current references (nullptr for an I-frame): the first
  // half of decode_frame, exposed so the encoder predicts exactly as every decoder does.
  // Valid until the next predict/decode_frame call.
  Status predict(const FrameHeader& fh, const Sample* const** pred);
  // The prediction of the last predict/decode_frame (nullptr for an I-frame), as the
  // reconstruction used it. Valid until the next predict/decode_frame call.
  const Sample* const* prediction() const { return last_pred_; }
  void reset_references() { refs_.reset(); }
  // The reference buffer's state, to undo a trial decode (encoder rate-distortion search): a
  // decode writes only into the store that is not a reference, so restoring this is exact.
  const RefBuffer& refs() const { return refs_; }
  void set_refs(const RefBuffer& r) { refs_ = r; }
  const SequenceHeader& header() const { return h_; }
  int lod() const { return lod_; }
  bool started() const { return started_; }

 private:
  SequenceHeader h_{};
  int lod_ = 0, m_ = 0;
  bool started_ = false;
  Coef* coef_ = nullptr;
  Coef* line_ = nullptr;
  uint8_t* ework_ = nullptr;
  size_t ework_len_ = 0;
  Sample* store_[3][kChannels] = {};
  Sample* pred_[kChannels] = {};
  Sample* p1_[kChannels] = {};
  const Sample* predp_[2][kChannels] = {};
  WeightEntry* weights_ = nullptr;
  StitchPlan plan_{};
  int32_t* affine_[2] = {};
  int32_t* blend_ = nullptr;
  int32_t centers_[2][kMaxPatchGrid * kMaxPatchGrid * kChannels] = {};
  RefBuffer refs_;
  const Sample* const* last_pred_ = nullptr;
};

// Receives the stream decoder's output, in decode order.
struct StreamSink {
  void* ctx = nullptr;
  void (*frame)(void* ctx, const DecodedFrame& f) = nullptr;
  // A packet that failed (offset of its first byte), or a frame skipped while waiting for the
  // next I-frame (skipped = true).
  void (*error)(void* ctx, size_t offset, Status s, bool skipped) = nullptr;
};

struct StreamSummary {
  uint32_t frames = 0, errors = 0, skipped = 0;
  bool footer = false;
};

// Finds and parses the first sequence header of a stream (for sizing the workspace).
Status peek_sequence_header(const uint8_t* data, size_t len, SequenceHeader* h);

// Decodes a whole stream held in memory. Corrupt packets are reported and skipped; decoding
// resumes at the next packet with a valid CRC, and frames resume at the next I-frame.
Status decode_stream(const uint8_t* data, size_t len, int lod, uint8_t* ws, size_t ws_len,
                     const StreamSink& sink, StreamSummary* summary);

}  // namespace gv
