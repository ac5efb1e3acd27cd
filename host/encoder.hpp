// gv host: the closed-loop stream encoder (docs/bitstream.md; thesis sections 5.4, 6.1).
//
// Every prediction is computed by the model's own Decoder::predict on the model's reconstruction
// of the references, and every packet is decoded by the model as soon as it is written, so the
// encoder's reconstruction is by construction the decoder's.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "host/frame.hpp"
#include "model/decoder.hpp"
#include "model/syntax_enc.hpp"

namespace gv {

// One frame's coding decision, in decode order.
struct FramePlan {
  FrameType type = FrameType::kI;
  uint32_t display = 0;
  uint32_t ref[2] = {0, 0};
  TransformMode tmode[2] = {TransformMode::kIdentity, TransformMode::kIdentity};
  BlendMode bmode = BlendMode::kGlobal;
  uint64_t budget_bytes = UINT64_MAX;  // the whole frame packet; UINT64_MAX = lossless
  int affine_frac = 16, translation_frac = 2;  // precision of the transforms (bitstream.md §6.2)
  // B: blend the two predictions half and half, (1/2, 1/2, 0) on every channel (the side
  // information's own predictor, §6.3: nine one-bit codes), instead of the least-squares fit.
  bool even_blend = false;
  // B: a repeat of reference 0 (a looped animation plays a frame again), its prediction alone:
  // identity transforms, blend (1, 0, 0), no share of the budget (plan_gop's repeat_of).
  bool repeat = false;
  // P, B with a budget: cut the payload where the sample error falls by less than `lambda`
  // (squared steps) a byte, at most at budget_bytes (constant slope; 0: at budget_bytes).
  double lambda = 0;
  uint64_t payload_cap = UINT64_MAX;  // with lambda: at most this many coefficient bytes
  bool measure_slope = false;  // cut at budget_bytes and report the slope there (Trial::slope)
};

// I P P ... with `bframes` B-frames between references, every `gop` frames an I-frame.
// Returned in decode order (each B after the reference that follows it in display order).
// repeat_of (empty, or one entry a frame): -1, or the earlier frame of the same GOP that the frame
// repeats, itself no repeat. A repeat is left out of the GOP's pattern and comes right after the
// frame it repeats, which is made a reference (the pattern's next reference comes no later): a
// B-frame that copies it (FramePlan::repeat).
std::vector<FramePlan> plan_gop(int frames, int gop, int bframes, TransformMode pmode,
                                BlendMode bmode, const std::vector<int>& repeat_of = {});

// The frames of `v` that repeat an earlier frame of their GOP (`gop` frames from frame 0) up to
// rounding: an RMS difference of at most half a quantization step of `q` over every sample. For
// each frame -1 or the first such earlier frame that is no repeat itself: plan_gop's repeat_of.
std::vector<int> find_repeats(const GeometryVideo& v, const Quantizer& q, int gop);

struct EncodedFrameInfo {
  uint32_t display;
  FrameType type;
  uint64_t offset;        // packet offset in the stream
  uint64_t bytes;         // packet bytes
  uint64_t side_bytes;    // coefficient side information
  uint64_t payload_bytes; // wavelet payload bytes after the cut
};

// One way of coding one frame, evaluated through the model without changing the encoder's state.
struct Trial {
  FramePlan plan;
  std::vector<uint8_t> payload;  // the frame packet's payload
  Frame recon;                   // the model's decode of it
  double sse = 0;                // sum of squared sample errors against the target
  uint64_t side_bytes = 0, payload_bytes = 0;
  // Before any coding: the residual's coded magnitude (the sum of its shifted wavelet
  // magnitudes, as the bit-plane coder sees them), scaled up by the share of the budget the side
  // information takes. Less is better; it ranks plans without coding them.
  double estimate = 0;
  // With FramePlan::measure_slope: the sample error the last bytes before the cut took off, a
  // byte (the slope of the frame's rate-distortion curve there, squared steps a byte).
  double slope = 0;
  bool coded = true;  // false: not coded (StreamEncoder::trials, not a close call)
};

class StreamEncoder {
 public:
  explicit StreamEncoder(const SequenceParams& seq);
  ~StreamEncoder();
  // Codes `target` (three n*n planes) as `plan` says, without committing. Transforms and blend
  // coefficients are least-squares fits (Eigen) of the reconstructed references onto the target.
  // With `cut_for_sse` > 0 the payload is cut to the fewest bytes whose decode reaches that SSE
  // (constant quality) instead of to plan.budget_bytes.
  Trial trial(const FramePlan& plan, const Frame& target, double cut_for_sse = 0) {
    return trial_on(0, plan, target, cut_for_sse);
  }
  // trial() of each plan, on the thread pool (each on a decoder of its own): the same trials as
  // one after another. With close > 0 only the plans whose estimate (Trial::estimate) is within
  // a factor 1 + close of the least are coded; the others come back with coded = false.
  std::vector<Trial> trials(const std::vector<FramePlan>& plans, const Frame& target, double cut_for_sse = 0,
                            double close = 0);
  // Appends the trial's packet and decodes it into the reference buffer.
  void commit(const Trial& t);
  void add(const FramePlan& plan, const Frame& target) { commit(trial(plan, target)); }
  // Appends the index and the footer and returns the whole stream.
  std::vector<uint8_t> finish();
  // The stream's bytes so far (the sequence packet and the committed frames' packets), and the
  // bytes finish() will add for `frames` frames: what a rate target has to leave room for.
  uint64_t bytes() const { return stream_.size(); }
  static uint64_t index_bytes(size_t frames);
  // The packet of a repeat (FramePlan::repeat) at a rate: header and blend, no payload.
  static uint64_t repeat_bytes();
  // The model's reconstruction of the last frame added.
  const Frame& last_reconstruction() const { return last_; }
  const std::vector<EncodedFrameInfo>& frames() const { return info_; }
  const SequenceHeader& header() const { return header_; }

 private:
  SequenceParams seq_;
  SequenceHeader header_{};
  std::vector<uint8_t> seq_payload_;
  std::vector<uint8_t> stream_;
  // Decoders that trials predict and decode with, one per trial run at once; all hold the
  // committed frames as references. Fast kernels: the model's words (fast/kernels.hpp).
  struct Lane {
    std::vector<uint8_t> ws;
    std::unique_ptr<Decoder> dec;
  };
  static constexpr int kLanes = 4;
  // A plan up to its wavelet coefficients: the fitted side information, the residual's
  // coefficients per channel, and the estimate of Trial::estimate.
  struct Setup {
    FramePlan plan;
    FrameParams fp;
    std::vector<Coef> res[kChannels];
    uint64_t side_bytes = 0;
    double estimate = 0;
  };
  Setup setup_on(int lane, const FramePlan& plan, const Frame& target);
  // The fits of the frame being coded, for one target (compared sample for sample as each trial
  // begins; the trials run at once share theirs) until commit():
  // each reference's affine sums, which the global and local candidates share, and each plan's
  // side information, which its trials share (the candidates, then the chosen plan cut again by
  // slope). Fits depend on the prediction fields of a plan alone, not on its budget.
  struct Fits {
    Frame target;
    // By the reference's display index: the normal equations' 22 sums of an affine fit of it onto
    // the target over the whole grid, then over each patch's rectangle (encoder.cpp, affine_sums).
    std::map<uint32_t, std::vector<std::array<int64_t, 22>>> affine;
    std::map<std::vector<int64_t>, FrameParams> side;
  };
  std::mutex fits_mu_;
  Fits fits_;
  Trial code(int lane, Setup& s, const Frame& target, double cut_for_sse);
  Trial trial_on(int lane, const FramePlan& plan, const Frame& target, double cut_for_sse);
  std::vector<Lane> lanes_;
  std::vector<WeightEntry> weights_;
  std::vector<Frame> refs_;          // reconstructions by display index, references only
  std::vector<uint32_t> ref_display_;
  Frame last_;
  std::vector<EncodedFrameInfo> info_;
  std::vector<IndexEntry> index_;
};

// What to encode and how: the knobs of `gv synth` / `gv demo` (and later `gv encode`).
struct EncodeConfig {
  std::string name = "ball";  // synthetic sequence for gv synth / gv demo
  int n = 129, frames = 40, gop = 20, bframes = 1, patches = 4, bit_depth = 16;
  double bpv = 2.0;           // bits per vertex per frame: the whole file's bytes (encode_video)
  double vertices = 0;        // vertices that bpv counts; 0: the grid's N^2
  bool lossless = false;
  Filter filter = Filter::kDD137;
  TransformMode pmode = TransformMode::kLocal;
  BlendMode bmode = BlendMode::kLocal;
  // Per frame, try every predictor (identity, global, local; for B identity with a fitted or an
  // even blend, global, and local with both blends) at the frame's budget and keep the one with
  // the least error; code a P-frame as an I-frame when that is better (a "scene change", thesis
  // section 6.3).
  bool choose = false;
  // With choose: only the predictors whose estimate (Trial::estimate) is within a factor
  // 1 + close_call of the least are coded and compared; 0 codes every one.
  double close_call = 0.05;
  // Constant quality: cut each frame to the fewest bytes reaching this RMS sample error (in
  // quantization steps); 0 = constant rate (bpv).
  double quality = 0;
  double p_share = 0.3, b_share = 0.3;  // Table 6.2: P and B frames get 0.3 of an I-frame's bits
  // Keep the rate: a frame whose local transforms or blends alone overrun its budget is coded
  // with the global ones (EncodeResult::local_fallbacks). false: the predictor as asked, always.
  bool keep_rate = true;
  // Code each frame that repeats an earlier one of its GOP (find_repeats) as a copy of it (the
  // frame repeated made a reference): a looped animation's later loops cost little more than
  // their packet headers. false: every frame in the GOP pattern.
  bool repeats = true;
  // Constant slope (at a rate, with choose): each P- and B-frame's payload is cut where its
  // sample error falls by less than lambda a byte (B-frames at kBSlope lambda), lambda steered
  // so that the file keeps its rate, instead of at the frame's share. I-frames keep their share.
  // false: every frame at its share (thesis Table 6.2).
  bool slope = false;
  // EncodeResult::recon (gv demo's check, the tests); false spares its 6 N^2 bytes a frame (320 MB
  // for cowheavy at 513x513, twice while the P-frame share is searched).
  bool keep_recon = true;
  int fps_num = 30, fps_den = 1;        // the header's informative frame rate, 1..65535 each
};

struct EncodeResult {
  Quantizer q;
  std::vector<uint8_t> stream;
  std::map<uint32_t, Frame> recon;  // the model's reconstruction, by display index (if keep_recon)
  int repeats = 0;                  // frames coded as repeats (EncodeConfig::repeats)
  std::vector<EncodedFrameInfo> info;
  // Frames whose local transforms or blends alone came to more than the frame's budget, coded
  // with the global ones instead so that the file keeps its rate.
  int local_fallbacks = 0;
  double sse = 0;  // squared sample errors of every frame against its quantized target, in steps^2
  // EncodeConfig::slope, the shares pass: each P- and B-frame's slope at its cut (Trial::slope), by
  // display index. The slope pass: its lambda (0: not a slope pass).
  std::map<uint32_t, double> slopes;
  double lambda = 0;
  std::string allocation;  // encode_prepared with slope: which pass was kept and why
};

// A constant-slope pass (EncodeConfig::slope): the P-frames' lambda (B-frames' kBSlope times it) and
// the payload bytes the pass plans for each P- and B-frame at it, by display index, planned_pb
// their sum (slope_pass).
struct SlopePass {
  double lambda = 0;
  std::map<uint32_t, double> planned;
  double planned_pb = 0;
};

// The names of the command line, the library and the JSON outputs: legall53, dd97, dd137; identity,
// global, local. parse_* return false for any other name.
const char* filter_name(Filter f);
bool parse_filter(const std::string& name, Filter* f);
const char* predictor_name(TransformMode m);
bool parse_predictor(const std::string& name, TransformMode* m);

// Wavelet levels for an n-sample grid: as many as leave a coarsest band of >= 3 samples.
int default_levels(int n);

// Encodes a geometry video: quantizes it, plans GOPs, gives I-frames 1 and P/B-frames 0.3 shares
// of the bit budget (thesis Table 6.2), encodes closed loop.
EncodeResult encode_video(const GeometryVideo& v, const EncodeConfig& c, const SlopePass* pass = nullptr);

// The slope pass that spends what a shares pass `r` spent on its P- and B-frames' payloads: by
// the rate model (payload bytes b_f at slope s_f go as (lambda / s_f)^(-1/3)), the lambda at
// which they sum to the same, and each frame's bytes there. lambda 0 when r measured no slopes.
SlopePass slope_pass(const EncodeResult& r);

// Rate allocation by measured distortion: encode_video with each P-frame share of `p_shares` in
// turn (c.p_share is ignored), keeping the stream whose frames are nearest their targets
// (EncodeResult::sse; the rate is the same). The share kept goes to *chosen.
EncodeResult encode_video_best_share(const GeometryVideo& v, EncodeConfig c, const std::vector<double>& p_shares,
                                     double* chosen = nullptr);
// gv encode --pbits auto's shares (measured best: 0.3 on cowheavy at 2 bpvf, L2 14.74 against
// 15.22 at 0.2; 0.2 on horse-gallop at 1 bpvf, 8.08 against 8.63).
inline const std::vector<double> kAutoPShares = {0.2, 0.25, 0.3};
// gv encode's last step, shared with libgv: `c` sized to `v` (grid, frame count, patch grid at
// most N) and to `vertices` original vertices for the rate. With `auto_p_share` at a rate (not
// lossless, no quality target) encode_video_best_share over kAutoPShares, the share kept to
// *p_chosen; else encode_video, and *p_chosen = 0.
EncodeResult encode_prepared(const GeometryVideo& v, EncodeConfig c, double vertices, bool auto_p_share,
                             double* p_chosen = nullptr);

}  // namespace gv
