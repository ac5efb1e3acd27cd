// The encoder: closed loop, predictor choice, scene changes, constant quality, B-frames, and the
// exporters read back (issue: the geometry video encoder).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "fast/kernels.hpp"
#include "host/encoder.hpp"
#include "host/export.hpp"
#include "host/gltf.hpp"
#include "host/mesh.hpp"
#include "host/synth.hpp"
#include "model/decoder.hpp"

namespace gv {
namespace {

namespace fs = std::filesystem;

std::map<uint32_t, Frame> decode(const std::vector<uint8_t>& s, SequenceHeader* hdr = nullptr) {
  StreamFrames d = decode_frames("stream", s);
  EXPECT_EQ(d.summary.errors, 0u);
  if (hdr) *hdr = d.header;
  return std::move(d.frames);
}

double rms(const Frame& a, const Frame& b) {
  double se = 0;
  for (int c = 0; c < 3; ++c)
    for (size_t i = 0; i < a.c[c].size(); ++i) se += std::pow(a.c[c][i] - b.c[c][i], 2);
  return std::sqrt(se / (3.0 * a.c[0].size()));
}

// The predictor chosen per frame (gv encode's --predict auto) at a GOP, B-frames, patch grid and rate.
EncodeConfig chosen(int gop, int bframes, int patches, double bpv) {
  EncodeConfig c;
  c.gop = gop;
  c.bframes = bframes;
  c.patches = patches;
  c.bpv = bpv;
  c.choose = true;
  return c;
}

// A StreamEncoder's sequence for v's grid and stitch, with a patch grid and overlap.
SequenceParams sequence_of(const GeometryVideo& v, int patch_grid = SequenceParams{}.patch_grid,
                           int overlap = SequenceParams{}.overlap) {
  SequenceParams sp;
  sp.n = v.n;
  sp.levels = default_levels(v.n);
  sp.patch_grid = patch_grid;
  sp.overlap = overlap;
  sp.stitch = v.stitch;
  return sp;
}

TEST(Encoder, EveryModeDecodesToTheEncodersReconstruction) {
  const GeometryVideo v = synth::tube(33, 12);
  for (bool choose : {false, true})
    for (int bframes : {0, 2}) {
      EncodeConfig c;
      c.gop = 6;
      c.bframes = bframes;
      c.patches = 2;
      c.bpv = 1.0;
      c.choose = choose;
      const EncodeResult r = encode_video(v, c);
      const auto d = decode(r.stream);
      ASSERT_EQ(d.size(), 12u);
      for (auto& [t, f] : d) EXPECT_EQ(f.c, r.recon.at(t).c) << "frame " << t;
    }
}

TEST(Encoder, AutoChoosesIdentityForAStillAndIntraAtASceneChange) {
  // Six still frames of the torus, then six of the ball: identity prediction for the stills, and
  // an I-frame where the content changes (the ball is not predictable from the torus).
  GeometryVideo torus = synth::torus(33, 6), ball = synth::ball(33, 6);
  GeometryVideo v = torus;
  for (int t = 1; t < 6; ++t) v.frames[t] = torus.frames[0];
  for (int t = 0; t < 6; ++t) v.frames.push_back(ball.frames[t]);
  EncodeConfig c;
  c.gop = 12;
  c.bframes = 0;
  c.patches = 2;
  c.bpv = 2.0;
  c.choose = true;
  c.repeats = false;  // the stills would be copies of frame 0 (RepeatsOfAFrameAreCopiesOfIt)
  const EncodeResult r = encode_video(v, c);
  int intra_after_change = 0;
  for (const EncodedFrameInfo& i : r.info) {
    if (i.display >= 1 && i.display < 6) { EXPECT_EQ(i.type, FrameType::kP) << i.display; }
    if (i.display == 6) intra_after_change = i.type == FrameType::kI;
  }
  EXPECT_EQ(intra_after_change, 1) << "the scene change is coded as an I-frame";
  SequenceHeader h;
  decode(r.stream, &h);
  // A still frame is predicted by the identity, or by a global transform that is the identity
  // to within a few coefficient steps (the choice is by measured error: a lossy reference can
  // be corrected a little): 8 bytes at most, where 4x4 local transforms take more than 24.
  for (const EncodedFrameInfo& i : r.info)
    if (i.display >= 2 && i.display < 6) { EXPECT_LE(i.side_bytes, 8u) << i.display; }
}

TEST(Encoder, KeepingNoReconstructionChangesNoByte) {
  // gv encode and libgv encode with keep_recon false (host/encoder.hpp): only memory may change.
  const GeometryVideo v = synth::torus(33, 7);
  EncodeConfig c = chosen(7, 1, 4, 3.0);
  const EncodeResult kept = encode_video(v, c);
  c.keep_recon = false;
  const EncodeResult lean = encode_video(v, c);
  EXPECT_EQ(lean.stream, kept.stream);
  EXPECT_EQ(kept.recon.size(), v.frames.size());
  EXPECT_TRUE(lean.recon.empty());
}

// The output does not depend on the thread count (--threads): the stream, the decoded frames,
// and with the exhaustive search (close_call 0) as with the default. The pool is set to 1, then
// to 2 and 3 threads (more than this machine may have: TBB still runs that many tasks at once).
TEST(Encoder, TheThreadCountChangesNoByte) {
  const GeometryVideo v = synth::torus(65, 7);
  for (double close : {0.0, EncodeConfig{}.close_call}) {
    EncodeConfig c = chosen(7, 1, 4, 3.0);
    c.close_call = close;
    std::vector<std::vector<uint8_t>> streams;
    std::vector<StreamFrames> frames;
    for (int t : {1, 2, 3}) {
      fast::set_threads(t);
      streams.push_back(encode_video(v, c).stream);
      frames.push_back(decode_frames("torus", streams.back(), 0));
    }
    fast::set_threads(0);
    for (size_t k = 1; k < streams.size(); ++k) {
      EXPECT_EQ(streams[k], streams[0]) << "close_call " << close << ", " << k + 1 << " threads";
      ASSERT_EQ(frames[k].frames.size(), frames[0].frames.size());
      for (const auto& [d, f] : frames[0].frames) EXPECT_EQ(frames[k].frames.at(d).c, f.c) << "frame " << d;
    }
  }
}

// Constant rate: the whole file, sequence packet and index included, is the rate asked for,
// with a partial GOP at the end and the encoder choosing P-frames as I-frames where it likes.
TEST(Encoder, TheFileLandsOnItsRate) {
  const GeometryVideo v = synth::ball(33, 23);  // GOP 10: two whole GOPs and three frames
  for (double bpv : {1.0, 2.0, 4.0, 8.0}) {
    EncodeConfig c;
    c.gop = 10;
    c.bframes = 1;
    c.patches = 2;
    c.bpv = bpv;
    c.choose = true;
    const EncodeResult r = encode_video(v, c);
    const double actual = 8.0 * static_cast<double>(r.stream.size()) / (33.0 * 33.0 * 23);
    EXPECT_NEAR(actual / bpv, 1.0, 0.03) << "asked " << bpv << " bpv, the file has " << actual;
  }
}

// --pbits auto: of the shares tried, the stream kept is the one whose decoded frames are nearest
// their quantized targets, measured here again from the decoded stream, and it is byte for byte
// the stream encode_video writes at that share.
TEST(Encoder, TheShareSearchKeepsTheStreamNearestItsTargets) {
  const GeometryVideo v = synth::ball(33, 13);
  EncodeConfig c = chosen(13, 1, 2, 1);
  const std::vector<double> shares = {0.1, 0.3, 0.9};
  auto sse_of = [&](const EncodeResult& r) {
    const std::map<uint32_t, Frame> d = decode(r.stream);
    double se = 0;
    for (const auto& [k, f] : d) {
      const Frame t = quantize(v.frames[k], r.q);
      for (int ch = 0; ch < 3; ++ch)
        for (size_t i = 0; i < f.c[ch].size(); ++i) se += std::pow(static_cast<double>(f.c[ch][i]) - t.c[ch][i], 2);
    }
    return se;
  };
  std::vector<double> sse;
  for (double s : shares) {
    c.p_share = s;
    const EncodeResult r = encode_video(v, c);
    sse.push_back(sse_of(r));
    EXPECT_NEAR(r.sse, sse.back(), 1e-6 * sse.back()) << "EncodeResult::sse at share " << s;
  }
  ASSERT_NE(sse[0], sse[2]) << "the shares make no difference here: the search is not tested";
  double chosen = 0;
  const EncodeResult best = encode_video_best_share(v, c, shares, &chosen);
  const size_t k = static_cast<size_t>(std::min_element(sse.begin(), sse.end()) - sse.begin());
  EXPECT_EQ(chosen, shares[k]);
  c.p_share = shares[k];
  EXPECT_EQ(best.stream, encode_video(v, c).stream);
}

// Constant slope (EncodeConfig::slope): slope_pass places lambda where the shares pass's P- and
// B-frame payloads b, each moved along its rate model b (lambda / s)^(-1/3) from the slope s it had
// at its cut (a B-frame's s over 3, kBSlope), sum to what they were. By hand: s 8, 3/3 and 1 at
// 100 bytes each give lambda^(1/3) = (2 + 1 + 1) / 3, and 150, 75 and 75 bytes.
TEST(Encoder, TheSlopePassSpendsWhatItsSharesPassSpent) {
  EncodeResult r;
  r.info = {{0, FrameType::kI, 0, 520, 0, 500},  {2, FrameType::kP, 0, 130, 0, 100}, {1, FrameType::kB, 0, 130, 0, 100},
            {4, FrameType::kP, 0, 130, 0, 100}, {3, FrameType::kB, 0, 130, 0, 100}};
  r.slopes = {{0, 5.0}, {2, 8.0}, {1, 3.0}, {4, 1.0}};  // frame 0 an I-frame, frame 3 not measured
  const SlopePass sp = slope_pass(r);
  EXPECT_NEAR(sp.lambda, std::pow(4.0 / 3, 3), 1e-12);
  ASSERT_EQ(sp.planned.size(), 3u) << "only the P- and B-frames with a slope are planned";
  EXPECT_NEAR(sp.planned.at(2), 150, 1e-9);
  EXPECT_NEAR(sp.planned.at(1), 75, 1e-9);
  EXPECT_NEAR(sp.planned.at(4), 75, 1e-9);
  EXPECT_NEAR(sp.planned_pb, 300, 1e-9);
  r.slopes.clear();
  EXPECT_EQ(slope_pass(r).lambda, 0) << "no slope measured, no slope pass";
}

// gv encode's default: the slope pass is kept where it lands within 1% of the shares pass's bytes
// with less sample error, and then decodes to what it measured; else the shares pass's stream is.
// On these two it is kept (ball 65x65: sse 40% and 68% lower).
TEST(Encoder, ConstantSlopeKeepsTheRateWithLessError) {
  const GeometryVideo v = synth::ball(65, 24);
  for (double bpv : {2.0, 4.0}) {
    EncodeConfig c = chosen(24, 1, 2, bpv);
    c.slope = false;
    const EncodeResult shares = encode_prepared(v, c, 0, true);
    EXPECT_EQ(shares.lambda, 0);
    EXPECT_TRUE(shares.slopes.empty()) << "slopes measured without the slope pass";
    c.slope = true;
    const EncodeResult slope = encode_prepared(v, c, 0, true);
    ASSERT_GT(slope.lambda, 0) << bpv << " bpv: the slope pass was not kept";
    EXPECT_NEAR(static_cast<double>(slope.stream.size()) / static_cast<double>(shares.stream.size()), 1, 0.01) << bpv << " bpv";
    EXPECT_LT(slope.sse, shares.sse) << bpv << " bpv";
    const std::map<uint32_t, Frame> d = decode(slope.stream);
    ASSERT_EQ(d.size(), slope.recon.size());
    double se = 0;
    for (const auto& [k, f] : d) {
      EXPECT_EQ(f.c, slope.recon.at(k).c) << "frame " << k;
      const Frame t = quantize(v.frames[k], slope.q);
      for (int ch = 0; ch < 3; ++ch)
        for (size_t i = 0; i < f.c[ch].size(); ++i) se += std::pow(static_cast<double>(f.c[ch][i]) - t.c[ch][i], 2);
    }
    EXPECT_NEAR(slope.sse, se, 1e-6 * se) << "EncodeResult::sse of the slope pass";
  }
}

// Where the slope pass misses the rate (torus 33x33 at 4 bpv: 7% short, measured), the shares
// pass's stream is the one written.
TEST(Encoder, ASlopePassOffItsRateIsNotKept) {
  const GeometryVideo v = synth::torus(33, 24);
  EncodeConfig c = chosen(24, 1, 2, 4);
  c.slope = false;
  const EncodeResult shares = encode_prepared(v, c, 0, true);
  c.slope = true;
  const EncodeResult slope = encode_prepared(v, c, 0, true);
  EXPECT_EQ(slope.lambda, 0);
  EXPECT_EQ(slope.stream, shares.stream);
}

TEST(Encoder, ConstantQualityMeetsItsTarget) {
  const GeometryVideo v = synth::torus(33, 8);
  EncodeConfig c;
  c.gop = 8;
  c.bframes = 0;
  c.patches = 2;
  c.quality = 20;  // RMS sample error, in quantization steps
  const EncodeResult r = encode_video(v, c);
  const Quantizer q = Quantizer::fit(v, 16);
  for (auto& [t, f] : r.recon) EXPECT_LE(rms(f, quantize(v.frames[t], q)), 20.0 + 1e-9) << "frame " << t;
}

// A budget is spent, all but the few bytes a pass can't split, and never exceeded; more budget,
// less error. For an I-frame (split by lossless sizes) and a P-frame (split at one bit-plane
// pass, each channel coded only as far as the budget reaches).
TEST(Encoder, AFrameSpendsItsBudgetAndNoMore) {
  const GeometryVideo v = synth::torus(65, 5);
  const Quantizer q = Quantizer::fit(v, 16);
  StreamEncoder enc(sequence_of(v));
  FramePlan i;
  FramePlan p;
  p.type = FrameType::kP;
  p.display = 4;
  p.tmode[0] = TransformMode::kIdentity;
  for (const FramePlan& plan : {i, p}) {
    const Frame target = quantize(v.frames[plan.display], q);
    FramePlan f = plan;
    f.budget_bytes = UINT64_MAX;
    const Trial lossless = enc.trial(f, target);
    EXPECT_EQ(lossless.sse, 0.0);
    double prev = 1e300;
    for (uint64_t budget : {uint64_t{100}, uint64_t{300}, uint64_t{900}, uint64_t{2500}}) {
      f.budget_bytes = budget;
      const Trial t = enc.trial(f, target);
      const uint64_t packet = t.payload.size() + kPacketOverhead;
      const int type = static_cast<int>(plan.type);
      ASSERT_LT(budget, lossless.payload.size()) << "the budgets must be below the lossless size";
      EXPECT_LE(packet, budget) << "type " << type;
      EXPECT_GE(packet + 3, budget) << "type " << type << ", budget " << budget << " left unspent";
      EXPECT_LT(t.sse, prev) << "type " << type << ", budget " << budget;
      prev = t.sse;
    }
    if (plan.type == FrameType::kI) {
      f.budget_bytes = 4000;
      enc.add(f, target);  // the P-frame's reference
    }
  }
}

TEST(Encoder, BFramesBlendTheirReferences) {
  // On the ball (affine motion), a B-frame between two references predicts almost exactly.
  const GeometryVideo v = synth::ball(65, 3);
  const Quantizer q = Quantizer::fit(v, 16);
  StreamEncoder enc(sequence_of(v, 2, 32));
  FramePlan i;
  enc.add(i, quantize(v.frames[0], q));
  FramePlan p;
  p.type = FrameType::kP;
  p.display = 2;
  p.tmode[0] = TransformMode::kGlobal;
  enc.add(p, quantize(v.frames[2], q));
  FramePlan b;
  b.type = FrameType::kB;
  b.display = 1;
  b.ref[0] = 0;
  b.ref[1] = 2;
  b.tmode[0] = b.tmode[1] = TransformMode::kLocal;
  b.bmode = BlendMode::kLocal;
  b.budget_bytes = 0;  // prediction only
  const Trial t = enc.trial(b, quantize(v.frames[1], q));
  EXPECT_LT(std::sqrt(t.sse / (3.0 * 65 * 65)), 3.0);
}

TEST(Encoder, BFramesMidwayPredictFromTheirReferencesBlendAlone) {
  // The torus gliding at a constant velocity: the mean of the two references is the frame between
  // them, so transforms could only add side information, and the predictor chosen by measured
  // error is the blend alone.
  GeometryVideo v = synth::torus(33, 1);
  for (int t = 1; t < 13; ++t) {
    GeometryImage f = v.frames[0];
    for (int c = 0; c < 3; ++c)
      for (float& x : f.c[c]) x += static_cast<float>(0.02 * t * (c + 1));
    v.frames.push_back(std::move(f));
  }
  const EncodeResult r = encode_video(v, chosen(13, 1, 4, 2.0));
  int b_frames = 0;
  for (const EncodedFrameInfo& i : r.info) {
    if (i.type != FrameType::kB) continue;
    ++b_frames;
    // A global transform of each reference and a blend are 33 coefficients, more than 8 bytes
    // (the identity of every coefficient alone is 33 bits); identity transforms leave 9.
    EXPECT_LE(i.side_bytes, 8u) << "B-frame " << i.display;
  }
  EXPECT_EQ(b_frames, 6);
}

TEST(Encoder, AnEvenBlendIsNineBitsAndTheMeanOfTheReferences) {
  const GeometryVideo v = synth::torus(33, 3);
  const Quantizer q = Quantizer::fit(v, 16);
  StreamEncoder enc(sequence_of(v, 2, 16));
  enc.add(FramePlan{}, quantize(v.frames[0], q));
  const Frame r0 = enc.last_reconstruction();
  FramePlan p;
  p.type = FrameType::kP;
  p.display = 2;
  enc.add(p, quantize(v.frames[2], q));
  const Frame r1 = enc.last_reconstruction();
  FramePlan b;
  b.type = FrameType::kB;
  b.display = 1;
  b.ref[0] = 0;
  b.ref[1] = 2;
  b.even_blend = true;
  b.budget_bytes = 0;  // prediction only: the reconstruction is the prediction
  const Trial t = enc.trial(b, quantize(v.frames[1], q));
  EXPECT_EQ(t.side_bytes, 2u);  // nine se(0), one bit each (bitstream.md §6.3)
  // §11 with alpha = beta = 2^(Fb - 1) and gamma = 0: (P0 + P1) / 2, rounded half up.
  for (int c = 0; c < 3; ++c)
    for (size_t i = 0; i < r0.c[c].size(); ++i)
      ASSERT_EQ(t.recon.c[c][i], (r0.c[c][i] + r1.c[c][i] + 1) >> 1) << "channel " << c << " sample " << i;
}

// The fits of each patch (encoder.cpp: one pass of exact sums over the cells that the patches'
// rectangles cut the grid into): a frame whose two halves move apart is predicted far better by
// local transforms than by the global one, and a frame whose halves are each one reference's by
// a local blend than by the global one. Prediction only (budget 0): the reconstruction is it.
TEST(Encoder, LocalFitsFollowEachPatch) {
  const GeometryVideo v = synth::torus(65, 1);
  const Quantizer q = Quantizer::fit(v, 16);
  const Frame f0 = quantize(v.frames[0], q);
  auto sse = [&](const Frame& a, const Frame& b) {
    double e = 0;
    for (int c = 0; c < 3; ++c)
      for (size_t i = 0; i < a.c[c].size(); ++i) e += std::pow(double(a.c[c][i]) - b.c[c][i], 2);
    return e;
  };
  // Frame 2: the left half (columns < 33) 600 steps up in x, the right half 600 down.
  Frame f2 = f0;
  for (size_t i = 0; i < f2.c[0].size(); ++i) f2.c[0][i] = static_cast<Sample>(f2.c[0][i] + (i % 65 < 33 ? 600 : -600));
  StreamEncoder enc(sequence_of(v, 4, 8));
  enc.add(FramePlan{}, f0);
  FramePlan p;
  p.type = FrameType::kP;
  p.display = 2;
  p.budget_bytes = 0;
  p.affine_frac = 14;
  p.translation_frac = 0;
  p.tmode[0] = TransformMode::kGlobal;
  const double global = sse(enc.trial(p, f2).recon, f2);
  p.tmode[0] = TransformMode::kLocal;
  const double local = sse(enc.trial(p, f2).recon, f2);
  EXPECT_LT(local, global) << "local " << local << ", global " << global;
  p.budget_bytes = UINT64_MAX;
  enc.add(p, f2);
  // Frame 1: the left half frame 0's, the right half frame 2's.
  const Frame r0 = f0, r2 = f2;
  Frame f1 = f0;
  for (int c = 0; c < 3; ++c)
    for (size_t i = 0; i < f1.c[c].size(); ++i) f1.c[c][i] = i % 65 < 33 ? r0.c[c][i] : r2.c[c][i];
  FramePlan b;
  b.type = FrameType::kB;
  b.display = 1;
  b.ref[0] = 0;
  b.ref[1] = 2;
  b.budget_bytes = 0;
  b.bmode = BlendMode::kGlobal;
  const double even = sse(enc.trial(b, f1).recon, f1);
  b.bmode = BlendMode::kLocal;
  const double blended = sse(enc.trial(b, f1).recon, f1);
  EXPECT_LT(blended, 0.25 * even) << "local blend " << blended << ", global " << even;
}

// find_repeats: a frame within half a quantization step (RMS) of an earlier one of its GOP.
TEST(Encoder, ARepeatIsAnEarlierFrameOfItsGopToWithinHalfAStep) {
  GeometryVideo v = synth::torus(33, 4);
  const Quantizer q = Quantizer::fit(v, 16);
  auto shifted = [&](int from, double steps) {  // frame `from`, every sample moved by `steps`
    GeometryImage f = v.frames[static_cast<size_t>(from)];
    for (int c = 0; c < 3; ++c)
      for (float& x : f.c[c]) x += static_cast<float>(steps * std::ldexp(q.step[c], -q.exponent));
    return f;
  };
  v.frames.push_back(shifted(1, 0.0));  // 4: frame 1
  v.frames.push_back(shifted(2, 0.4));  // 5: frame 2, 0.4 steps off
  v.frames.push_back(shifted(3, 0.6));  // 6: 0.6 steps off frame 3, no repeat
  v.frames.push_back(shifted(4, 0.0));  // 7: frame 4, a repeat; repeats name the first, frame 1
  v.frames.push_back(shifted(0, 0.0));  // 8: frame 0, in the next GOP (8 frames a GOP)
  const std::vector<int> r = find_repeats(v, q, 8);
  EXPECT_EQ(r, (std::vector<int>{-1, -1, -1, -1, 1, 2, -1, 1, -1}));
  EXPECT_EQ(find_repeats(v, q, 9)[8], 0);
}

// A looped animation: the second loop's frames are copies of the first's, which are references,
// each copy right after its original in decode order, no bigger than a repeat's packet, and
// decoding to it bit for bit; the bits the copies leave go to the first loop.
TEST(Encoder, RepeatsOfAFrameAreCopiesOfIt) {
  GeometryVideo v = synth::torus(33, 5);
  for (int t = 0; t < 5; ++t) v.frames.push_back(v.frames[static_cast<size_t>(t)]);
  EncodeConfig c = chosen(10, 1, 2, 2.0);
  const EncodeResult r = encode_video(v, c);
  EXPECT_EQ(r.repeats, 5);
  const double actual = 8.0 * static_cast<double>(r.stream.size()) / (33.0 * 33.0 * 10);
  EXPECT_NEAR(actual / 2.0, 1.0, 0.03);
  const auto d = decode(r.stream);
  ASSERT_EQ(d.size(), 10u);
  ASSERT_EQ(r.info.size(), 10u);
  for (size_t k = 0; k < r.info.size(); ++k) {
    const EncodedFrameInfo& i = r.info[k];
    if (i.display < 5) {
      EXPECT_NE(i.type, FrameType::kB) << "frame " << i.display << " is repeated: a reference";
      continue;
    }
    ASSERT_GT(k, 0u);
    EXPECT_EQ(r.info[k - 1].display, i.display - 5) << "the copy follows its original";
    EXPECT_EQ(i.type, FrameType::kB);
    EXPECT_EQ(i.bytes, StreamEncoder::repeat_bytes()) << "frame " << i.display;
    EXPECT_EQ(d.at(i.display).c, d.at(i.display - 5).c) << "frame " << i.display;
  }
  c.repeats = false;
  const EncodeResult off = encode_video(v, c);
  EXPECT_EQ(off.repeats, 0);
  EXPECT_LT(r.sse, 0.75 * off.sse) << "the first loop has about twice the bits";
}

// Every frame can be reached by a seek as the web player's (web/decoder.cpp gvw_seek): decoding
// from the I-frame with the greatest display index at or before it passes its packet. A scene
// change between a frame and its copy would break that: it is coded as a P-frame then.
TEST(Encoder, EveryFrameFollowsTheIFrameASeekStartsAt) {
  const GeometryVideo torus = synth::torus(33, 3), ball = synth::ball(33, 3);
  GeometryVideo v = torus;
  for (int t = 0; t < 3; ++t) v.frames.push_back(ball.frames[static_cast<size_t>(t)]);   // 3-5: a scene change
  for (int t = 0; t < 3; ++t) v.frames.push_back(torus.frames[static_cast<size_t>(t)]);  // 6-8: copies of 0-2
  for (bool repeats : {false, true}) {
    EncodeConfig c = chosen(9, 0, 2, 2.0);
    c.repeats = repeats;
    const EncodeResult r = encode_video(v, c);
    EXPECT_EQ(r.repeats, repeats ? 3 : 0);
    int intra = 0;
    for (size_t j = 0; j < r.info.size(); ++j) {
      intra += r.info[j].type == FrameType::kI;
      size_t from = r.info.size();
      for (size_t k = 0; k < r.info.size(); ++k)
        if (r.info[k].type == FrameType::kI && r.info[k].display <= r.info[j].display &&
            (from == r.info.size() || r.info[k].display > r.info[from].display))
          from = k;
      ASSERT_LT(from, r.info.size());
      EXPECT_LE(from, j) << "frame " << r.info[j].display << " comes before the I-frame a seek to it starts at"
                         << (repeats ? ", with repeats" : "");
    }
    if (repeats) {
      EXPECT_EQ(intra, 1) << "a copy lies beyond the scene change";
    } else {
      EXPECT_GE(intra, 2) << "the scene change is an I-frame";
    }
  }
}

TEST(Export, ObjPlyAndGltfReadBack) {
  const GeometryVideo v = synth::torus(17, 3);
  EncodeConfig c;
  c.gop = 3;
  c.patches = 1;
  c.bpv = 4;
  const EncodeResult r = encode_video(v, c);
  SequenceHeader h;
  const auto frames = decode(r.stream, &h);
  DecodedVideo dv;
  dv.n = 17;
  for (auto& [t, f] : frames) {
    dv.display.push_back(t);
    dv.frames.push_back(dequantize(f, h));
  }
  const fs::path d = fs::temp_directory_path() / "gv_export_test";
  fs::remove_all(d);
  fs::create_directories(d);
  for (size_t k = 0; k < dv.frames.size(); ++k)
    for (const char* ext : {".obj", ".ply"})
      write_file_atomic((d / FramePattern(std::string("f_%02d") + ext).name(k + 1)).string(), mesh_file(dv.frames[k], ext, k + 1));
  write_gltf(dv, (d / "anim.glb").string());
  write_gltf(dv, (d / "anim.gltf").string());
  for (int k = 0; k < 3; ++k) {
    char name[16];
    std::snprintf(name, sizeof name, "f_%02d", k + 1);
    const MeshFrame obj = read_obj((d / (std::string(name) + ".obj")).string());
    const MeshFrame ply = read_ply((d / (std::string(name) + ".ply")).string());
    ASSERT_EQ(obj.vertices.size(), 17u * 17u);
    EXPECT_EQ(obj.faces, ply.faces);
    for (size_t i = 0; i < obj.vertices.size(); ++i)
      for (int ch = 0; ch < 3; ++ch) {
        EXPECT_NEAR(obj.vertices[i][ch], dv.frames[k].c[ch][i], 1e-8);
        EXPECT_NEAR(ply.vertices[i][ch], dv.frames[k].c[ch][i], 1e-5);
      }
  }
  for (const char* g : {"anim.glb", "anim.gltf"}) {
    GltfOptions o;
    o.fps = 30;
    const MeshAnimation a = load_gltf((d / g).string(), o);
    ASSERT_EQ(a.frame_count(), 3u) << g;
    // Seam samples coincide after stitching and are welded, so compare through positions.
    for (size_t k = 0; k < 3; ++k) {
      double worst = 0;
      for (const Vec3& p : a.positions[k]) {
        double best = 1e300;
        for (size_t i = 0; i < dv.frames[k].c[0].size(); ++i) {
          double e = 0;
          for (int ch = 0; ch < 3; ++ch) e += std::pow(p[ch] - dv.frames[k].c[ch][i], 2);
          best = std::min(best, e);
        }
        worst = std::max(worst, best);
      }
      EXPECT_LT(std::sqrt(worst), 1e-5) << g << " frame " << k;
    }
  }
}

}  // namespace
}  // namespace gv
