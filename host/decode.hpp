// gv host: decoding a stream file as an application of the model's StreamDecoder. The file is
// read in bounded chunks and nothing decoded is kept unless the consumer keeps it, so memory does
// not grow with the stream; what a stream may ask for is limited before anything is allocated;
// every sequence is decoded in turn and each frame is bookkept by sequence and display index
// (duplicates refused, missing frames listed). Messages name the file and the byte.
#pragma once

#include <cstdint>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "host/io.hpp"
#include "model/decoder.hpp"
#include "model/vertex.hpp"

namespace gv {

// What a stream may ask of the decoder (docs/formats.md, "Decoding limits"). A sequence header
// past a limit is refused before its workspace is allocated; a frame past one stops decoding.
struct DecodeLimits {
  int max_grid = 1025;                  // grid side N
  int max_patch_grid = kMaxPatchGrid;   // P (P x P patches)
  int max_overlap = kMaxOverlap;        // O
  // Work of a sequence's setup, the patch-weight derivation of §8: each of the P^2 patches visits
  // its block and the band O samples around it, P^2 * min(N, ceil(N/P) + 2 O)^2 samples.
  uint64_t max_setup = 1ull << 24;  // every stream gv encode makes up to 1025^2 needs at most 9.5M
  uint32_t max_frames = 1'000'000;      // frames in the stream; display indices stay below it
  uint64_t max_samples = 1ull << 34;    // decoded samples in the stream, all frames and channels
  size_t max_packet = 64u << 20;        // bytes of one packet (what the reader buffers at most)
  // Not a limit, but how the frames are computed: the decoder's kernel table (model/kernels.hpp).
  // nullptr: the fast kernels' best (fast/kernels.hpp); reference_kernels(): the model's own. The
  // frames are the same words either way.
  const Kernels* kernels = nullptr;
};

// One sequence of the stream, as decoding found it.

struct SequenceInfo {
  uint32_t index = 0;       // 0-based position among the stream's sequences
  size_t offset = 0;        // byte offset of its header packet
  SequenceHeader header{};  // stitch view cleared
  int m = 0;                // grid side at the decoded level of detail
  uint32_t decoded = 0;
  std::vector<uint8_t> seen;  // seen[d]: display index d decoded
  uint32_t max_frames = 0;    // the limit in force: a frame_count past it is not believed
  // The frames the sequence should hold: its header's frame_count (if within the limit), or more
  // if more decoded.
  uint32_t expected() const;
  std::vector<uint32_t> missing() const;
};

struct StreamError {
  size_t offset;     // byte offset of the packet
  Status status;
  bool skipped;      // a frame skipped while waiting for the next I-frame
  std::string text;  // what went wrong, without the file and byte
};

// Receives the decoded frames, in decode order (display order is the consumer's to restore).
class FrameConsumer {
 public:
  virtual ~FrameConsumer() = default;
  virtual void sequence(const SequenceInfo&) {}
  // `f`'s planes are valid during the call only.
  virtual void frame(const SequenceInfo& s, const DecodedFrame& f) = 0;
  // A sequence with the original-connectivity layer (§17): its faces and vertex count, after
  // sequence() and before its frames.
  virtual void mesh(const SequenceInfo&, const MeshHeader&) {}
  // A frame's original vertices (§17), after its frame(); `v.pos` is valid during the call only.
  virtual void vertices(const SequenceInfo&, const VertexFrame&) {}
};

struct DecodeReport {
  std::string path;
  size_t bytes = 0;
  std::vector<SequenceInfo> sequences;
  std::vector<StreamError> errors;  // corrupt packets, failed and skipped frames, in stream order
  StreamSummary summary;
  bool clean() const { return errors.empty(); }
  // "PATH: byte N: text" per error.
  std::vector<std::string> messages() const;
};

// The engine of decode_file and decode_bytes, driven a packet at a time: each step() decodes at
// most one packet of the file (read in chunks; "-" standard input) or of the bytes in memory into
// `out`. The constructor reads and checks the first packet, as decode_file does.
class StreamPump {
 public:
  StreamPump(const std::string& path, int lod, const DecodeLimits& limits, FrameConsumer& out, Progress* progress = nullptr);
  StreamPump(const std::string& name, const uint8_t* data, size_t len, int lod, const DecodeLimits& limits,
             FrameConsumer& out, Progress* progress = nullptr);
  ~StreamPump();
  StreamPump(const StreamPump&) = delete;
  StreamPump& operator=(const StreamPump&) = delete;
  // Decodes the next packet; false once the stream has ended. Throws what decode_file throws.
  bool step();
  // What decoding found so far (the summary once step() has returned false).
  const DecodeReport& report() const;

 private:
  struct State;
  void start(int lod, Progress* progress);
  std::unique_ptr<State> s_;
};

// Decodes the file at `path` (read in chunks) or `len` bytes in memory named `name`. Throws,
// naming the file, if the first packet is not a valid sequence header, lod is out of its range,
// a limit on frames or samples is passed, or the consumer throws.
DecodeReport decode_file(const std::string& path, int lod, const DecodeLimits& limits, FrameConsumer& out,
                         Progress* progress = nullptr);
DecodeReport decode_bytes(const std::string& name, const uint8_t* data, size_t len, int lod,
                          const DecodeLimits& limits, FrameConsumer& out, Progress* progress = nullptr);

}  // namespace gv
