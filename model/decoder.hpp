// gv reference model: frame reconstruction, the reference buffer and the stream decoder
// (docs/bitstream.md §12-§13). Allocation-free: the caller provides one workspace buffer.
#pragma once

#include "common.hpp"
#include "entropy.hpp"
#include "kernels.hpp"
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

// The intermediate results of decode_frame an observer may see, for diagnosis (the RTL lockstep
// names the kernel whose output differs first): each reference's `affine` output, and the
// reconstruction before `stitch`. Decoding needs none of it.
enum class Stage { kAffine0, kAffine1, kReconstruction };
struct StageObserver {
  void* ctx = nullptr;
  void (*seen)(void* ctx, Stage s, const Sample* const* planes, int m) = nullptr;
};

struct DecodedFrame {
  uint32_t display;
  FrameType type;
  int n;                                // grid side at the decoded level of detail
  const Sample* plane[kChannels];       // valid until the next decode_frame call
  ChannelStats stats[kChannels];
};

// The work of Decoder::start for header `h`, the patch-weight derivation of §8: each of the P^2
// patches visits its block and the band O samples around it, P^2 * min(N, ceil(N/P) + 2 O)^2
// samples. An application bounds it before it accepts a sequence (§13.1).
uint64_t setup_work(const SequenceHeader& h);

class Decoder {
 public:
  // Decodes with the kernel table `k` (nullptr: the model's reference_kernels()); the table must
  // outlive the decoder.
  explicit Decoder(const Kernels* k = nullptr);
  // Workspace for decoding sequences with header `h` at level of detail `lod` (0 = full) with
  // `lanes` channels at once (Kernels::lanes).
  static size_t workspace_bytes(const SequenceHeader& h, int lod, int lanes = 1);
  // The same for this decoder's kernel table.
  size_t workspace_needed(const SequenceHeader& h, int lod) const;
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
  // Calls `o` at each Stage of every later frame (the planes are valid during the call only).
  void observe(const StageObserver& o) { observer_ = o; }
  // Ends the sequence: frames are refused until the next start().
  void stop() { started_ = false; }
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
  // Channel c's residual: entropy decoding and idwt into lane `lane`'s coefficient buffer.
  Status residual(const FrameHeader& fh, int c, int lane, ChannelStats* stats);
  const Kernels* k_;
  Coef* coef_[kChannels] = {};
  Coef* line_[kChannels] = {};
  uint8_t* ework_[kChannels] = {};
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
  StageObserver observer_{};
};

// Receives the stream decoder's output, in decode order.
struct StreamSink {
  void* ctx = nullptr;
  // A sequence header at byte `offset` that parsed and validated: the application provides a
  // workspace of at least `bytes` for it in *ws (the model allocates nothing), or refuses the
  // sequence by returning a status other than kOk (kLimitExceeded, say). Required.
  Status (*sequence)(void* ctx, const SequenceHeader& h, size_t offset, size_t bytes, uint8_t** ws) = nullptr;
  void (*frame)(void* ctx, const DecodedFrame& f, size_t offset) = nullptr;  // offset of its packet
  // A packet that failed (offset of its first byte), or a frame skipped while waiting for the
  // next I-frame (skipped = true).
  void (*error)(void* ctx, size_t offset, Status s, bool skipped) = nullptr;
  // A packet of the original-connectivity layer (§17: a mesh header or a vertex packet), in stream
  // order after the frame it belongs to. Optional: without it they are passed over.
  void (*layer)(void* ctx, const Packet& p, size_t offset) = nullptr;
};

struct StreamSummary {
  uint32_t frames = 0, errors = 0, skipped = 0, sequences = 0;
  bool footer = false;
};

// Finds and parses the first sequence header of a stream (for sizing the workspace).
Status peek_sequence_header(const uint8_t* data, size_t len, SequenceHeader* h);

// The packet framing of §3 and §13: valid packets, corrupt ones (after which it resynchronizes
// at the next sync bytes), and the footer. Fed incrementally: the caller keeps the stream's bytes
// from offset() on and passes them to next(); bytes before offset() may be dropped.
struct PacketEvent {
  enum Kind : uint8_t { kNeedMore, kPacket, kCorrupt, kEnd } kind;
  size_t at;      // stream offset of the packet (kPacket, kCorrupt)
  Packet packet;  // kPacket: points into the bytes passed to next()
  Status status;  // kCorrupt: why
};
class PacketReader {
 public:
  // max_packet: a packet longer than this (header, payload and CRC) is corrupt with
  // kLimitExceeded, which bounds what the caller must buffer (default: §3.1's bound).
  explicit PacketReader(size_t max_packet = kMaxPacketPayload + kPacketOverhead) : max_packet_(max_packet) {}
  // data[0..len) are the stream's bytes from offset() on; eof: nothing follows them.
  PacketEvent next(const uint8_t* data, size_t len, bool eof);
  size_t offset() const { return offset_; }
  // After kNeedMore: the bytes from offset() on it must see (or eof) before it can go on.
  size_t need() const { return need_; }
  bool footer() const { return footer_; }

 private:
  size_t max_packet_;
  size_t offset_ = 0, need_ = 1;
  bool scanning_ = false, ended_ = false, footer_ = false;
};

// The stream decoder of §13, fed incrementally: the application hands it the stream's bytes as
// they arrive and keeps only what it has not consumed yet, so memory does not grow with the
// stream. Fed the whole stream at once (eof = true) it is decode_stream.
//
// D decodes the frames: the model's Decoder (StreamDecoder, below), or the firmware's driver of
// the core (firmware/player.hpp). It provides, as Decoder does: static workspace_bytes(h, lod),
// start(h, lod, ws, len), stop(), started(), decode_frame(payload, len, out) and
// reset_references(), and workspace_needed(h, lod), the workspace its start() takes.
template <class D>
class BasicStreamDecoder {
 public:
  BasicStreamDecoder(int lod, const StreamSink& sink, size_t max_packet = kMaxPacketPayload + kPacketOverhead)
      : reader_(max_packet), max_packet_(max_packet), lod_(lod), sink_(sink) {}
  // The same with a decoder constructed from `d`'s arguments (Decoder: its kernel table).
  template <class Arg>
  BasicStreamDecoder(int lod, const StreamSink& sink, Arg&& d, size_t max_packet = kMaxPacketPayload + kPacketOverhead)
      : reader_(max_packet), max_packet_(max_packet), dec_(static_cast<Arg&&>(d)), lod_(lod), sink_(sink) {}
  // data[0..len) are the stream's bytes from offset() on; eof: nothing follows them. Decodes
  // every packet it can (at most max_packets of them, corrupt ones included) and returns how
  // many of the bytes it consumed; the caller drops those and calls again with at least need()
  // bytes (or eof) once it has them.
  size_t feed(const uint8_t* data, size_t len, bool eof, size_t max_packets = SIZE_MAX);
  // The level of detail of the sequences whose header comes next.
  void set_lod(int lod) { lod_ = lod; }
  // Forgets the stream: the next byte fed is a new stream's first.
  void reset() {
    reader_ = PacketReader(max_packet_);
    dec_.stop();
    dec_.reset_references();
    sum_ = StreamSummary{};
    need_i_ = true;
    ended_ = false;
  }
  size_t offset() const { return reader_.offset(); }
  // Bytes from offset() on it must see before it can go on (0 once the stream has ended).
  size_t need() const { return ended_ ? 0 : reader_.need(); }
  bool ended() const { return ended_; }
  const StreamSummary& summary() const { return sum_; }
  D& decoder() { return dec_; }

 private:
  void fail(size_t at, Status s, bool skipped);
  void packet(const Packet& pk, size_t at);
  PacketReader reader_;
  size_t max_packet_;
  D dec_;
  int lod_;
  StreamSink sink_;
  StreamSummary sum_{};
  bool need_i_ = true, ended_ = false;
};

template <class D>
void BasicStreamDecoder<D>::fail(size_t at, Status s, bool skipped) {
  if (skipped) ++sum_.skipped; else ++sum_.errors;
  if (sink_.error) sink_.error(sink_.ctx, at, s, skipped);
}

template <class D>
void BasicStreamDecoder<D>::packet(const Packet& pk, size_t at) {
  if (pk.type == PacketType::kSequence) {
    SequenceHeader h;
    Status hs = parse_sequence_header(pk.payload, pk.payload_len, &h);
    dec_.stop();  // the frames that follow belong to this header, valid or not (§13)
    uint8_t* ws = nullptr;
    if (hs == Status::kOk && (lod_ < 0 || lod_ > h.levels)) hs = Status::kBadGrid;
    const size_t bytes = hs == Status::kOk ? dec_.workspace_needed(h, lod_) : 0;
    if (hs == Status::kOk) hs = sink_.sequence ? sink_.sequence(sink_.ctx, h, at, bytes, &ws) : Status::kWorkspaceTooSmall;
    if (hs == Status::kOk) hs = dec_.start(h, lod_, ws, bytes);
    if (hs != Status::kOk) fail(at, hs, false); else ++sum_.sequences;
    need_i_ = true;
  } else if (pk.type == PacketType::kFrame) {
    if (!dec_.started()) {
      fail(at, Status::kNoSequenceHeader, false);
    } else if (need_i_ && (pk.payload_len < 1 || pk.payload[0] != 0)) {
      fail(at, Status::kBadReference, true);
    } else {
      DecodedFrame f;
      const Status fs = dec_.decode_frame(pk.payload, pk.payload_len, &f);
      if (fs != Status::kOk) {
        fail(at, fs, false);
        need_i_ = true;
        dec_.reset_references();
      } else {
        need_i_ = false;
        ++sum_.frames;
        if (sink_.frame) sink_.frame(sink_.ctx, f, at);
      }
    }
  } else if (pk.type == PacketType::kIndex) {
    uint32_t count;
    const Status is = parse_index_count(pk.payload, pk.payload_len, &count);
    if (is != Status::kOk) fail(at, is, false);
  } else if (sink_.layer) {
    sink_.layer(sink_.ctx, pk, at);
  }
}

template <class D>
size_t BasicStreamDecoder<D>::feed(const uint8_t* data, size_t len, bool eof, size_t max_packets) {
  const size_t base = reader_.offset();
  for (size_t n = 0; !ended_ && n < max_packets; ++n) {
    const size_t off = reader_.offset() - base;
    const PacketEvent e = reader_.next(data + off, len - off, eof);
    if (e.kind == PacketEvent::kNeedMore) break;
    if (e.kind == PacketEvent::kEnd) {
      ended_ = true;
      sum_.footer = reader_.footer();
    } else if (e.kind == PacketEvent::kCorrupt) {
      fail(e.at, e.status, false);
      need_i_ = true;
      dec_.reset_references();
    } else {
      packet(e.packet, e.at);
    }
  }
  return reader_.offset() - base;
}

// The model's stream decoder.
using StreamDecoder = BasicStreamDecoder<Decoder>;

// Decodes a whole stream held in memory. Corrupt packets are reported and skipped; decoding
// resumes at the next packet with a valid CRC, and frames resume at the next I-frame.
Status decode_stream(const uint8_t* data, size_t len, int lod, const StreamSink& sink, StreamSummary* summary);

}  // namespace gv
