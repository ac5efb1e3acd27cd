// Frame and stream decoding through the model with streams from the closed-loop encoder:
// lossless exactness against the source, no drift, determinism, truncation, corruption and
// resynchronisation, B-frame dropping, reduced level of detail (docs/bitstream.md §12-§13).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

#include "host/encoder.hpp"
#include "host/export.hpp"
#include "host/synth.hpp"
#include "model/decoder.hpp"

namespace gv {
namespace {

using Decoded = StreamFrames;

Decoded decode(const std::vector<uint8_t>& s, int lod = 0) { return decode_frames("stream", s, lod); }

std::vector<uint32_t> order(const Decoded& d) {
  std::vector<uint32_t> o;
  for (const auto& [disp, md5] : d.md5) o.push_back(disp);
  return o;
}

EncodeConfig config(int n, int gop, int bframes, bool lossless) {
  EncodeConfig c;
  c.n = n;
  c.gop = gop;
  c.bframes = bframes;
  c.patches = 2;
  c.lossless = lossless;
  c.bpv = 1.5;
  return c;
}

TEST(Decoder, LosslessStreamsReproduceTheSourceExactly) {
  for (const char* name : {"ball", "torus", "tube"})
    for (TransformMode m : {TransformMode::kIdentity, TransformMode::kGlobal, TransformMode::kLocal}) {
      const GeometryVideo v = synth::by_name(name, 33, 7);
      EncodeConfig c = config(33, 7, 1, true);
      c.pmode = m;
      const EncodeResult r = encode_video(v, c);
      const Decoded d = decode(r.stream);
      ASSERT_EQ(d.frames.size(), 7u) << name;
      for (int t = 0; t < 7; ++t) {
        const Frame src = quantize(v.frames[t], r.q);
        // Lossless coding reproduces the samples, except that stitching averages seam pairs; the
        // synthetic seams are exact, so only their rounding differs (at most 1).
        for (int ch = 0; ch < 3; ++ch)
          for (size_t i = 0; i < src.c[ch].size(); ++i)
            ASSERT_LE(std::abs(src.c[ch][i] - d.frames.at(t).c[ch][i]), 1)
                << name << " frame " << t << " channel " << ch << " sample " << i;
      }
    }
}

TEST(Decoder, NoDriftOverALongLossyGop) {
  const GeometryVideo v = synth::tube(17, 60);
  EncodeConfig c = config(17, 60, 2, false);
  const EncodeResult r = encode_video(v, c);
  const Decoded d = decode(r.stream);
  ASSERT_EQ(d.frames.size(), 60u);
  EXPECT_TRUE(d.errors.empty());
  for (auto& [t, f] : d.frames) ASSERT_EQ(f.c, r.recon.at(t).c) << "frame " << t << " drifted";
}

TEST(Decoder, IsDeterministic) {
  const EncodeResult r = encode_video(synth::torus(33, 8), config(33, 4, 1, false));
  const Decoded a = decode(r.stream), b = decode(r.stream);
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (auto& [t, f] : a.frames) EXPECT_EQ(f.c, b.frames.at(t).c);
  EXPECT_EQ(order(a), order(b));
}

TEST(Decoder, EveryPayloadCutDecodes) {
  const GeometryVideo v = synth::ball(17, 1);
  EncodeConfig c = config(17, 1, 0, true);
  const EncodeResult full = encode_video(v, c);
  uint64_t prev_err = UINT64_MAX;
  for (double bpv : {0.05, 0.2, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 64.0}) {
    c.lossless = false;
    c.bpv = bpv;
    const EncodeResult r = encode_video(v, c);
    const Decoded d = decode(r.stream);
    ASSERT_EQ(d.frames.size(), 1u) << bpv;
    EXPECT_EQ(d.frames.at(0).c, r.recon.at(0).c);
    uint64_t err = 0;
    for (int ch = 0; ch < 3; ++ch)
      for (size_t i = 0; i < d.frames.at(0).c[ch].size(); ++i) {
        const int64_t e = d.frames.at(0).c[ch][i] - full.recon.at(0).c[ch][i];
        err += static_cast<uint64_t>(e * e);
      }
    EXPECT_LE(err, prev_err) << "more bits, more error at " << bpv << " bpv";
    prev_err = err;
  }
}

TEST(Decoder, AffineMotionCostsAlmostNothingAfterTheIFrame) {
  // The ball's frames are affine images of each other. After a lossless I-frame, P-frames with
  // one global transform and no residual bytes at all stay within quantization noise.
  const GeometryVideo v = synth::ball(65, 6);
  const Quantizer q = Quantizer::fit(v, 16);
  SequenceParams sp;
  sp.n = 65;
  sp.levels = default_levels(65);
  sp.patch_grid = 1;
  sp.overlap = 0;
  sp.stitch = v.stitch;
  StreamEncoder enc(sp);
  for (uint32_t t = 0; t < 6; ++t) {
    FramePlan p;
    p.display = t;
    if (t > 0) {
      p.type = FrameType::kP;
      p.ref[0] = t - 1;
      p.tmode[0] = TransformMode::kGlobal;
      p.budget_bytes = 0;
    }
    const Frame src = quantize(v.frames[t], q);
    enc.add(p, src);
    double se = 0;
    for (int c = 0; c < 3; ++c)
      for (size_t i = 0; i < src.c[c].size(); ++i) {
        const double e = src.c[c][i] - enc.last_reconstruction().c[c][i];
        se += e * e;
      }
    const double rms = std::sqrt(se / (3.0 * src.c[0].size()));
    EXPECT_LT(rms, t == 0 ? 0.5 : 1.5 * t) << "frame " << t << " (in 16-bit sample units)";
    if (t > 0) { EXPECT_EQ(enc.frames().back().payload_bytes, 0u); }
  }
}

// Removes every packet for which `drop` is true (and the index, which would point past them).
std::vector<uint8_t> filter_packets(const std::vector<uint8_t>& s, bool (*drop)(const Packet&)) {
  std::vector<uint8_t> out;
  size_t pos = 0;
  while (pos < s.size()) {
    Packet p;
    if (parse_packet(s.data() + pos, s.size() - pos, &p) != Status::kOk) break;
    if (!drop(p) && p.type != PacketType::kIndex) out.insert(out.end(), s.begin() + pos, s.begin() + pos + p.total_len);
    pos += p.total_len;
  }
  return out;
}

TEST(Decoder, DroppingBFramesLeavesEveryOtherFrameUnchanged) {
  const EncodeResult r = encode_video(synth::tube(33, 13), config(33, 13, 2, false));
  const Decoded all = decode(r.stream);
  const std::vector<uint8_t> nob = filter_packets(r.stream, [](const Packet& p) {
    return p.type == PacketType::kFrame && p.payload[0] == static_cast<uint8_t>(FrameType::kB);
  });
  const Decoded refs = decode(nob);
  EXPECT_TRUE(refs.errors.empty());
  EXPECT_LT(refs.frames.size(), all.frames.size());
  for (auto& [t, f] : refs.frames) EXPECT_EQ(f.c, all.frames.at(t).c) << "frame " << t;
}

TEST(Decoder, CorruptPacketIsReportedAndDecodingResumesAtTheNextIFrame) {
  const EncodeResult r = encode_video(synth::torus(17, 12), config(17, 6, 0, false));
  const Decoded clean = decode(r.stream);
  ASSERT_EQ(clean.frames.size(), 12u);
  // Damage the payload of display frame 2 (a P-frame of the first GOP).
  const EncodedFrameInfo* victim = nullptr;
  for (const auto& i : r.info)
    if (i.display == 2) victim = &i;
  ASSERT_NE(victim, nullptr);
  std::vector<uint8_t> bad = r.stream;
  bad[victim->offset + victim->bytes / 2] ^= 0x55;
  const Decoded d = decode(bad);
  ASSERT_FALSE(d.errors.empty());
  EXPECT_EQ(d.errors[0].offset, victim->offset);
  EXPECT_EQ(d.errors[0].status, Status::kBadCrc);
  for (uint32_t t : {0u, 1u}) EXPECT_EQ(d.frames.at(t).c, clean.frames.at(t).c);
  for (uint32_t t = 2; t < 6; ++t) EXPECT_EQ(d.frames.count(t), 0u) << "frame " << t << " depends on the lost frame";
  for (uint32_t t = 6; t < 12; ++t) EXPECT_EQ(d.frames.at(t).c, clean.frames.at(t).c) << "frame " << t;
}

TEST(Decoder, TruncatedStreamDecodesWhatIsThere) {
  const EncodeResult r = encode_video(synth::ball(17, 6), config(17, 3, 0, false));
  for (size_t cut = 0; cut < r.stream.size(); cut += 97) {
    std::vector<uint8_t> s(r.stream.begin(), r.stream.begin() + cut);
    SequenceHeader h;
    if (peek_sequence_header(s.data(), s.size(), &h) != Status::kOk) continue;
    const Decoded d = decode(s);
    for (auto& [t, f] : d.frames) EXPECT_EQ(f.c, r.recon.at(t).c) << "cut " << cut;
  }
}

TEST(Decoder, ReducedLevelOfDetail) {
  const EncodeResult r = encode_video(synth::torus(65, 5), config(65, 5, 1, false));
  for (int lod = 1; lod <= 3; ++lod) {
    const Decoded d = decode(r.stream, lod);
    ASSERT_EQ(d.frames.size(), 5u);
    const int m = lod_size(65, lod);
    for (auto& [t, f] : d.frames) {
      ASSERT_EQ(f.n, m);
      // Close to the full decode, decimated: the low band of a smooth image.
      const Frame& full = r.recon.at(t);
      double se = 0;
      for (int ch = 0; ch < 3; ++ch)
        for (int y = 0; y < m; ++y)
          for (int x = 0; x < m; ++x) {
            const double e = f.c[ch][y * m + x] - full.c[ch][(y << lod) * 65 + (x << lod)];
            se += e * e;
          }
      EXPECT_LT(std::sqrt(se / (3.0 * m * m)), 600.0) << "lod " << lod << " frame " << t;
    }
  }
}

}  // namespace
}  // namespace gv
