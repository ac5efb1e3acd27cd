// The original-connectivity layer (docs/bitstream.md §17): kernel `vertex` against double
// precision, the layer end to end on a mesh animation (original vertex count, order and faces
// back, each vertex within the bound its steps set), LOD decoding, the geometry decoders passing
// over the layer, and damaged layer packets refused with the element named.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "host/decode.hpp"
#include "host/export.hpp"
#include "host/metric.hpp"
#include "host/prepare.hpp"
#include "host/synth.hpp"
#include "host/vertices.hpp"
#include "model/vertex.hpp"
#include "model/vertex_enc.hpp"
#include "model/syntax_enc.hpp"

namespace gv {
namespace {

uint32_t seed() {
  const char* s = std::getenv("GV_SEED");
  return s ? static_cast<uint32_t>(std::strtoul(s, nullptr, 10)) : 20261218u;
}

TEST(VertexKernel, BasisAgainstDoublePrecision) {
  std::mt19937 rng(seed());
  std::uniform_int_distribution<int> sample(-32767, 32767), off(-3000, 3000);
  for (int trial = 0; trial < 2000; ++trial) {
    const int lod = trial % 3, uv_frac = trial % 9, m = 5 + trial % 7;
    std::vector<Sample> pl[3];
    for (auto& p : pl) {
      p.resize(static_cast<size_t>(m) * m);
      const int base = sample(rng) / 2;
      for (Sample& s : p) s = static_cast<Sample>(std::clamp(base + off(rng), -32767, 32767));
    }
    const Sample* planes[3] = {pl[0].data(), pl[1].data(), pl[2].data()};
    const uint32_t top = static_cast<uint32_t>(m - 1) << (uv_frac + lod);
    const uint32_t u = rng() % (top + 1), v = rng() % (top + 1);
    const VertexBasis b = vertex_basis(planes, m, lod, u, v, uv_frac);
    // The bilinear prediction, exactly in double: within half a Q4 unit.
    const double W = std::ldexp(1.0, uv_frac + lod);
    const int c0 = std::min<int>(static_cast<int>(u / W), m - 2), r0 = std::min<int>(static_cast<int>(v / W), m - 2);
    const double fc = u / W - c0, fr = v / W - r0;
    double du[3], dv[3];
    for (int c = 0; c < 3; ++c) {
      auto X = [&](int r, int k) { return static_cast<double>(pl[c][static_cast<size_t>(r0 + r) * m + c0 + k]); };
      const double p = X(0, 0) * (1 - fc) * (1 - fr) + X(0, 1) * fc * (1 - fr) + X(1, 0) * (1 - fc) * fr + X(1, 1) * fc * fr;
      ASSERT_LE(std::fabs(b.p[c] - 16 * p), 0.5) << "trial " << trial << " channel " << c;
      du[c] = X(0, 1) - X(0, 0);
      dv[c] = X(1, 0) - X(0, 0);
    }
    // The frame: unit (2^14) vectors, orthogonal, the normal along du x dv, e1 along du.
    const double n[3] = {du[1] * dv[2] - du[2] * dv[1], du[2] * dv[0] - du[0] * dv[2], du[0] * dv[1] - du[1] * dv[0]};
    const double nl = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), dl = std::sqrt(du[0] * du[0] + du[1] * du[1] + du[2] * du[2]);
    auto dot = [&](const int32_t* a, const int32_t* c) { return double(a[0]) * c[0] + double(a[1]) * c[1] + double(a[2]) * c[2]; };
    for (int i = 0; i < 3; ++i) {
      ASSERT_NEAR(std::sqrt(dot(b.e[i], b.e[i])), 16384.0, 3.0) << "trial " << trial;
      for (int j = 0; j < i; ++j) ASSERT_LE(std::fabs(dot(b.e[i], b.e[j])) / 16384.0, 3.0) << "trial " << trial;
    }
    if (nl > 0) {
      for (int c = 0; c < 3; ++c) {
        ASSERT_NEAR(b.e[2][c], 16384.0 * n[c] / nl, 1.0) << "trial " << trial;
        ASSERT_NEAR(b.e[0][c], 16384.0 * du[c] / dl, 1.0) << "trial " << trial;
      }
    }
    // vertex_apply: p + sum q_j step_j e_j / 2^14, rounded.
    const int32_t q[3] = {static_cast<int32_t>(rng() % 2001) - 1000, static_cast<int32_t>(rng() % 2001) - 1000,
                          static_cast<int32_t>(rng() % 2001) - 1000};
    const uint32_t st = 1 + rng() % 5000, sn = 1 + rng() % 5000;
    int64_t out[3];
    vertex_apply(b, q, st, sn, out);
    for (int c = 0; c < 3; ++c) {
      const double want = b.p[c] + (double(q[0]) * st * b.e[0][c] + double(q[1]) * st * b.e[1][c] + double(q[2]) * sn * b.e[2][c]) / 16384.0;
      ASSERT_LE(std::fabs(out[c] - want), 0.5) << "trial " << trial;
    }
  }
}

TEST(VertexKernel, ADegenerateCellTakesTheAxes) {
  std::vector<Sample> flat(25, 7);
  const Sample* planes[3] = {flat.data(), flat.data(), flat.data()};
  const VertexBasis b = vertex_basis(planes, 5, 0, 17, 33, 4);
  for (int i = 0; i < 3; ++i)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(b.e[i][c], i == c ? 16384 : 0);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(b.p[c], 7 * 16);
}

TEST(VertexCoder, ResidualsRoundTripAndAShortPayloadIsRefused) {
  std::mt19937 rng(seed());
  for (int trial = 0; trial < 50; ++trial) {
    const uint32_t nv = 1 + rng() % 300;
    std::vector<int32_t> pred(3 * nv), d(3 * nv), q(3 * nv);
    const int spread = 1 << (trial % 18);
    for (size_t i = 0; i < d.size(); ++i) {
      pred[i] = static_cast<int32_t>(rng() % 2001) - 1000;
      d[i] = (rng() % 3 == 0) ? 0 : static_cast<int32_t>(rng() % (2 * spread + 1)) - spread;
    }
    VertexPacket vp{};
    vp.display = 3;
    vp.temporal = true;
    vp.ref = 2;
    vp.step_t = vp.step_n = 9;
    const std::vector<uint8_t> pay = write_vertex_payload(vp, d);
    VertexPacket back;
    ASSERT_EQ(parse_vertex_packet(pay.data(), pay.size(), &back), Status::kOk);
    ASSERT_EQ(decode_vertex_residuals(back, nv, pred.data(), q.data()), Status::kOk);
    for (size_t i = 0; i < d.size(); ++i) ASSERT_EQ(q[i], pred[i] + d[i]) << "trial " << trial << " value " << i;
    // A payload cut short: the last values cannot be decoded, and the packet is refused whole.
    back.payload_len = back.payload_len > 6 ? back.payload_len - 6 : 0;
    if (back.payload_len > 0 && d.size() > 40) {
      EXPECT_EQ(decode_vertex_residuals(back, nv, pred.data(), q.data()), Status::kBadVertices);
    }
    // The packet's own length must match.
    EXPECT_EQ(parse_vertex_packet(pay.data(), pay.size() - 1, &back), Status::kTruncated);
  }
}

// A mesh animation encoded in the original-connectivity mode, decoded through the host's stream
// decoder, collecting the layer's output.
struct Collected : FrameConsumer {
  MeshHeader header;
  std::map<uint32_t, std::vector<Vec3>> verts;
  std::map<uint32_t, std::string> gim_md5;
  SequenceHeader seq{};
  void sequence(const SequenceInfo& s) override { seq = s.header; }
  void frame(const SequenceInfo&, const DecodedFrame& f) override { gim_md5[f.display] = frame_md5(f); }
  void mesh(const SequenceInfo&, const MeshHeader& h) override { header = h; }
  void vertices(const SequenceInfo& s, const VertexFrame& v) override { verts[v.display] = vertex_coordinates(v, s.header); }
};

std::vector<std::array<uint32_t, 3>> canonical(std::vector<std::array<uint32_t, 3>> f) {
  for (auto& t : f) std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
  std::sort(f.begin(), f.end());
  return f;
}

class OriginalMode : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    anim_ = new MeshAnimation(synth::torus_mesh(24, 12, 6));
    OriginalConfig c;
    c.gim.gop = 6;
    c.gim.bframes = 0;
    c.gim.choose = true;
    c.bpv = 24;
    c.sizes = {33};
    c.bframes = {0};
    c.shares = {0.65};
    result_ = new OriginalResult(encode_original(*anim_, c));
  }
  static void TearDownTestSuite() {
    delete anim_;
    delete result_;
  }
  static MeshAnimation* anim_;
  static OriginalResult* result_;
};
MeshAnimation* OriginalMode::anim_ = nullptr;
OriginalResult* OriginalMode::result_ = nullptr;

TEST_F(OriginalMode, ReturnsTheOriginalVerticesInOrderAndTheOriginalFaces) {
  const std::vector<uint8_t>& s = result_->stream;
  // The rate: every byte counted, at the target.
  const double bpvf = 8.0 * s.size() / (double(anim_->vertex_count()) * anim_->frame_count());
  EXPECT_NEAR(bpvf, 24, 24 * 0.03);
  Collected got;
  const DecodeReport rep = decode_bytes("torus.gv", s.data(), s.size(), 0, {}, got);
  ASSERT_TRUE(rep.clean()) << (rep.messages().empty() ? "" : rep.messages()[0]);
  ASSERT_EQ(got.header.vertices, anim_->vertex_count());
  std::vector<std::array<uint32_t, 3>> faces;
  for (const Tri& t : anim_->faces) faces.push_back({uint32_t(t[0]), uint32_t(t[1]), uint32_t(t[2])});
  EXPECT_EQ(canonical(got.header.faces), canonical(faces));  // the same triangles, the same orientation
  ASSERT_EQ(got.verts.size(), anim_->frame_count());
  // Each vertex within what its steps allow: a component is rounded to within 0.6 of its step
  // (the dead zone), plus the rounding of the Q14 frame and Q4 positions.
  const double unit = std::ldexp(double(got.seq.step[0]), -(got.seq.exponent + kVertexFrac));  // one Q4 unit
  const double st = result_->layer.step_t * unit, sn = result_->layer.step_n * unit;
  const double bound = std::sqrt(2 * (0.6 * st) * (0.6 * st) + (0.6 * sn) * (0.6 * sn)) * 1.01 + 4 * unit;
  double worst = 0;
  for (const auto& [d, v] : got.verts)
    for (size_t i = 0; i < v.size(); ++i) {
      double e = 0;
      for (int c = 0; c < 3; ++c) e += (v[i][c] - anim_->positions[d][i][c]) * (v[i][c] - anim_->positions[d][i][c]);
      worst = std::max(worst, std::sqrt(e));
    }
  EXPECT_LE(worst, bound) << "steps " << result_->layer.step_t << "/" << result_->layer.step_n;
  EXPECT_GT(worst, 0.0);
}

TEST_F(OriginalMode, GeometryDecodersPassOverTheLayer) {
  // The geometry images of the stream with the layer are those of the stream without it: strip
  // the layer's packets and decode both.
  const std::vector<uint8_t>& s = result_->stream;
  std::vector<uint8_t> bare;
  PacketReader r;
  for (;;) {
    const PacketEvent e = r.next(s.data() + r.offset(), s.size() - r.offset(), true);
    if (e.kind == PacketEvent::kEnd) break;
    ASSERT_EQ(e.kind, PacketEvent::kPacket);
    if (e.packet.type == PacketType::kSequence || e.packet.type == PacketType::kFrame)
      bare.insert(bare.end(), s.begin() + static_cast<std::ptrdiff_t>(e.at), s.begin() + static_cast<std::ptrdiff_t>(e.at + e.packet.total_len));
  }
  Collected with, without;
  ASSERT_TRUE(decode_bytes("with", s.data(), s.size(), 0, {}, with).clean());
  ASSERT_TRUE(decode_bytes("without", bare.data(), bare.size(), 0, {}, without).clean());
  EXPECT_EQ(with.gim_md5, without.gim_md5);
  EXPECT_TRUE(without.verts.empty());
  // The model's own decoder, with no layer sink at all, reports no error either.
  StreamSink sink;
  std::vector<uint8_t> ws;
  sink.ctx = &ws;
  sink.sequence = [](void* c, const SequenceHeader&, size_t, size_t bytes, uint8_t** w) {
    auto& v = *static_cast<std::vector<uint8_t>*>(c);
    v.resize(bytes);
    *w = v.data();
    return Status::kOk;
  };
  StreamSummary sum;
  EXPECT_EQ(decode_stream(s.data(), s.size(), 0, sink, &sum), Status::kOk);
  EXPECT_EQ(sum.errors, 0u);
  EXPECT_EQ(sum.frames, anim_->frame_count());
}

TEST_F(OriginalMode, ALowerLevelOfDetailStillReturnsEveryVertex) {
  const std::vector<uint8_t>& s = result_->stream;
  Collected full, half;
  ASSERT_TRUE(decode_bytes("full", s.data(), s.size(), 0, {}, full).clean());
  ASSERT_TRUE(decode_bytes("half", s.data(), s.size(), 1, {}, half).clean());
  ASSERT_EQ(half.verts.size(), full.verts.size());
  const double diag = bbox_diagonal(anim_->positions[0]);
  for (const auto& [d, v] : half.verts) {
    ASSERT_EQ(v.size(), anim_->vertex_count());
    double e = 0;
    for (size_t i = 0; i < v.size(); ++i)
      for (int c = 0; c < 3; ++c) e += (v[i][c] - anim_->positions[d][i][c]) * (v[i][c] - anim_->positions[d][i][c]);
    EXPECT_LT(std::sqrt(e / v.size()) / diag, 0.05) << "frame " << d;  // coarser, still the shape
  }
}

TEST_F(OriginalMode, DamagedLayerPacketsAreReportedAndTheRestDecodes) {
  // Rewrite one packet's payload (with a valid CRC, as an attacker would) and decode.
  auto rewrite = [&](PacketType which, int nth, const std::function<void(std::vector<uint8_t>&)>& edit, bool drop = false) {
    const std::vector<uint8_t>& s = result_->stream;
    std::vector<uint8_t> out;
    PacketReader r;
    int seen = 0;
    for (;;) {
      const PacketEvent e = r.next(s.data() + r.offset(), s.size() - r.offset(), true);
      if (e.kind == PacketEvent::kEnd) break;
      std::vector<uint8_t> pay(e.packet.payload, e.packet.payload + e.packet.payload_len);
      if (e.packet.type == which && seen++ == nth) {
        if (drop) continue;
        edit(pay);
      }
      if (e.packet.type != PacketType::kIndex) append_packet(out, e.packet.type, pay);
    }
    return out;
  };
  struct Case {
    const char* what;
    PacketType type;
    int nth;
    std::function<void(std::vector<uint8_t>&)> edit;
    const char* message;
    size_t vertex_frames;
  };
  const size_t frames = anim_->frame_count();
  const std::vector<Case> cases = {
      {"draco bytes garbled", PacketType::kMesh, 0, [](std::vector<uint8_t>& p) { for (size_t i = 10; i < p.size(); i += 3) p[i] ^= 0x5A; },
       "mesh header", 0},
      {"mesh header cut", PacketType::kMesh, 0, [](std::vector<uint8_t>& p) { p.resize(7); }, "mesh header", 0},
      {"a place off the grid", PacketType::kMesh, 0,
       [&](std::vector<uint8_t>& p) {
         MeshHeader h;
         ASSERT_EQ(parse_mesh_header(p.data(), p.size(), 33, &h), Status::kOk);
         h.u[5] = (32u << h.uv_frac) + 1;
         p = write_mesh_payload(h);
       },
       "mesh header", 0},
      {"vertex payload cut", PacketType::kVertices, 2, [](std::vector<uint8_t>& p) { p.resize(p.size() / 2); }, "vertex packet of frame 2",
       2},  // frames 0 and 1; frame 2 fails and the frames after it predict from it
      {"an I-frame's layer predicted", PacketType::kVertices, 0, [](std::vector<uint8_t>& p) { p[4] = 1; }, "vertex packet of frame 0", 0},
      {"step zero", PacketType::kVertices, 1, [](std::vector<uint8_t>& p) { std::fill(p.begin() + 9, p.begin() + 13, 0); },
       "vertex packet of frame 1", 1},
  };
  for (const Case& c : cases) {
    const std::vector<uint8_t> s = rewrite(c.type, c.nth, c.edit);
    Collected got;
    const DecodeReport rep = decode_bytes("damaged.gv", s.data(), s.size(), 0, {}, got);
    ASSERT_FALSE(rep.clean()) << c.what;
    EXPECT_NE(rep.messages()[0].find(c.message), std::string::npos) << c.what << ": " << rep.messages()[0];
    EXPECT_EQ(got.gim_md5.size(), frames) << c.what;  // the geometry images all decode
    EXPECT_EQ(got.verts.size(), c.vertex_frames) << c.what;
    // Each damaged packet is reported once, and a vertex packet that failed is not also "missing".
    for (const std::string& m : rep.messages()) {
      EXPECT_EQ(m.find("no vertex packet follows"), std::string::npos) << c.what << ": " << m;
      EXPECT_EQ(m.find("mesh header: mesh header"), std::string::npos) << c.what << ": " << m;
      EXPECT_EQ(m.find(": vertex packet:"), std::string::npos) << c.what << ": " << m;
    }
  }
  // A vertex packet dropped: its frame is named once as missing its vertices.
  const std::vector<uint8_t> s = rewrite(PacketType::kVertices, 3, {}, true);
  Collected got;
  const DecodeReport rep = decode_bytes("dropped.gv", s.data(), s.size(), 0, {}, got);
  const std::vector<std::string> msgs = rep.messages();
  ASSERT_FALSE(msgs.empty());
  EXPECT_NE(msgs[0].find("frame 3: no vertex packet follows it"), std::string::npos) << msgs[0];
  EXPECT_EQ(std::count_if(msgs.begin(), msgs.end(), [](const std::string& m) { return m.find("no vertex packet") != std::string::npos; }), 1);
  EXPECT_EQ(got.gim_md5.size(), frames);
  EXPECT_EQ(got.verts.size(), 3u);
}

// Each vertex packet of a stream with the header of the frame it follows, and its packet size.
void for_each_layer_packet(const std::vector<uint8_t>& s, const std::function<void(const FrameHeader&, const VertexPacket&, size_t)>& fn) {
  PacketReader rd;
  FrameHeader fh{};
  for (;;) {
    const PacketEvent e = rd.next(s.data() + rd.offset(), s.size() - rd.offset(), true);
    if (e.kind == PacketEvent::kEnd) break;
    ASSERT_EQ(e.kind, PacketEvent::kPacket);
    if (e.packet.type == PacketType::kFrame) {
      ASSERT_EQ(parse_frame_header(e.packet.payload, e.packet.payload_len, &fh), Status::kOk);
    } else if (e.packet.type == PacketType::kVertices) {
      VertexPacket vp{};
      ASSERT_EQ(parse_vertex_packet(e.packet.payload, e.packet.payload_len, &vp), Status::kOk);
      fn(fh, vp, e.packet.total_len);
    }
  }
}

// A vertex packet predicts from whichever reference layer codes it in fewer bytes: in a sequence
// that alternates between two shapes, a P-frame's layer predicts from the frame two back (the
// same shape), not from its frame's own reference, and the stream decodes.
TEST(OriginalLayer, APacketPredictsFromTheReferenceNearerIt) {
  MeshAnimation m = synth::torus_mesh(24, 12, 6);
  for (size_t k = 2; k < m.frame_count(); ++k) m.positions[k] = m.positions[k % 2];
  OriginalConfig c;
  c.gim.gop = 6;
  c.gim.bframes = 0;
  c.gim.repeats = false;  // else frames 2 to 5 are copies of 0 and 1, and 0 and 1 stay the references
  c.bpv = 16;
  c.sizes = {33};
  c.bframes = {0};
  c.shares = {0.5};
  const OriginalResult r = encode_original(m, c);
  int from_own = 0, from_other = 0;
  for_each_layer_packet(r.stream, [&](const FrameHeader& fh, const VertexPacket& vp, size_t) {
    if (fh.type == FrameType::kI) return;
    ASSERT_TRUE(vp.temporal) << "frame " << fh.display;
    if (fh.display >= 2) {
      EXPECT_EQ(vp.ref, fh.display - 2) << "frame " << fh.display;
    }
    (vp.ref == fh.ref[0] ? from_own : from_other)++;
  });
  EXPECT_EQ(from_own, 1);  // frame 1, whose only layer is frame 0's
  EXPECT_EQ(from_other, 4);
  Collected got;
  ASSERT_TRUE(decode_bytes("alternating.gv", r.stream.data(), r.stream.size(), 0, {}, got).clean());
  EXPECT_EQ(got.verts.size(), m.frame_count());
}

// A B-frame's layer has the wider dead zone: with b_widen its packets take a smaller part of the
// layer's bytes, the references a larger, the file at the same rate.
TEST(OriginalLayer, BFramesHaveTheWiderDeadZone) {
  const MeshAnimation m = synth::torus_mesh(24, 12, 9);
  auto b_part = [&](double widen) {
    OriginalConfig c;
    c.gim.gop = 9;
    c.bpv = 16;
    c.sizes = {33};
    c.bframes = {1};
    c.shares = {0.6};
    c.layer.b_widen = widen;
    const OriginalResult r = encode_original(m, c);
    EXPECT_NEAR(8.0 * r.stream.size() / (double(m.vertex_count()) * m.frame_count()), 16, 16 * 0.03) << widen;
    double b = 0, all = 0;
    for_each_layer_packet(r.stream, [&](const FrameHeader& fh, const VertexPacket&, size_t bytes) {
      all += bytes;
      if (fh.type == FrameType::kB) b += bytes;
    });
    EXPECT_GT(b, 0) << "no B-frame: the dead zone is not tested";
    return b / all;
  };
  EXPECT_LT(b_part(0.75), 0.8 * b_part(0));
}

// The encoder's choice: the first B-frame count at the first share, then the other shares, then
// the other B-frame counts at the better share, then the best of those at the other P-frame
// shares; the stream kept is the candidate with the least probe L2, at the rate.
TEST(OriginalChoice, KeepsTheCandidateWithTheNearestVertices) {
  const MeshAnimation m = synth::torus_mesh(24, 12, 6);
  OriginalConfig c;
  c.gim.gop = 6;
  c.gim.choose = true;
  c.bpv = 12;
  c.sizes = {33};
  c.bframes = {0, 1};
  c.shares = {0.65, 0.5};
  const OriginalResult r = encode_original(m, c);
  ASSERT_EQ(r.tried.size(), 5u);  // 0.65 with no B-frames, with one, 0.5 at the better count, 2 P-frame shares
  double least = r.tried[0].probe_l2_e4;
  for (const auto& t : r.tried) least = std::min(least, t.probe_l2_e4);
  EXPECT_EQ(r.probe_l2_e4, least);
  EXPECT_EQ(r.tried[1].bframes, 1);
  EXPECT_NE(r.tried[0].probe_l2_e4, r.tried[1].probe_l2_e4) << "the B-frames make no difference: the choice is not tested";
  EXPECT_EQ(r.tried[2].share, 0.5);
  EXPECT_EQ(r.tried[2].bframes, r.tried[1].probe_l2_e4 < r.tried[0].probe_l2_e4 ? 1 : 0);
  EXPECT_NE(r.tried[2].probe_l2_e4, r.tried[r.tried[2].bframes].probe_l2_e4) << "the shares make no difference: the choice is not tested";
  EXPECT_TRUE(r.share == 0.65 || r.share == 0.5);
  // The P-frame shares at the nearest of the first three.
  size_t first = 0;
  for (size_t k = 1; k < 3; ++k)
    if (r.tried[k].probe_l2_e4 < r.tried[first].probe_l2_e4) first = k;
  for (size_t k = 3; k < 5; ++k) {
    EXPECT_EQ(r.tried[k].bframes, r.tried[first].bframes);
    EXPECT_EQ(r.tried[k].share, r.tried[first].share);
    EXPECT_EQ(r.tried[k].p_share, c.p_shares[k - 3]);
    EXPECT_NE(r.tried[k].probe_l2_e4, r.tried[first].probe_l2_e4) << "the P-frame share makes no difference: the choice is not tested";
  }
  EXPECT_EQ(r.p_share, r.tried[std::min_element(r.tried.begin(), r.tried.end(), [](const auto& a, const auto& b) { return a.probe_l2_e4 < b.probe_l2_e4; }) - r.tried.begin()].p_share);
  const double bpvf = 8.0 * r.stream.size() / (double(m.vertex_count()) * m.frame_count());
  EXPECT_NEAR(bpvf, 12, 12 * 0.03);
}

// A layer share whose bytes hold the mesh header but not the packets at the coarsest steps is
// no candidate (it would overrun the rate): with only that share there is none.
TEST(OriginalChoice, AShareTooSmallForTheCoarsestPacketsIsRefused) {
  const MeshAnimation m = synth::torus_mesh(24, 12, 6);
  OriginalConfig c;
  c.gim.gop = 6;
  c.bpv = 12;
  c.sizes = {33};
  c.bframes = {0};
  c.shares = {0.35};  // 907 bytes: the mesh header's 856 and 51 for six packets
  EXPECT_THROW(encode_original(m, c), std::runtime_error);
}

// fit_images minimizes its objective, computed here directly: the squared Laplacian over the
// interior plus the weighted squared misses of the bilinear samples at the vertices' places.
// The fitted frames score below the resampled ones and below the fit moved at any interior
// sample, and the perimeter is the resampled one; at a large weight the samples at the places
// off the perimeter (those on it are the perimeter's) are nearer the vertices than the resampled
// frames'.
TEST(OriginalFit, TheImagesMinimizeSmoothnessPlusMissAtTheVertices) {
  const MeshAnimation m = synth::torus_mesh(24, 12, 3);
  PrepareOptions opt;
  opt.gim.n = 33;
  const Prepared p = prepare(m, opt);
  const int n = p.video.n;
  const Places pl = layer_places(original_uv(p.param), n, -1);
  const double weight = 30;
  GeometryVideo fit = p.video, close = p.video;
  fit_images(fit, m, pl, weight);
  fit_images(close, m, pl, 1e4);
  const double unit = std::ldexp(1.0, -pl.uv_frac);
  auto sample = [&](const std::vector<float>& x, size_t i) {
    const double u = pl.u[i] * unit, v = pl.v[i] * unit;
    const int c0 = std::min(int(u), n - 2), r0 = std::min(int(v), n - 2);
    const double fc = u - c0, fr = v - r0;
    auto at = [&](int r, int c) { return double(x[size_t(r) * n + c]); };
    return at(r0, c0) * (1 - fc) * (1 - fr) + at(r0, c0 + 1) * fc * (1 - fr) + at(r0 + 1, c0) * (1 - fc) * fr + at(r0 + 1, c0 + 1) * fc * fr;
  };
  auto inside = [&](size_t i) { return pl.u[i] > 0 && pl.v[i] > 0 && pl.u[i] * unit < n - 1 && pl.v[i] * unit < n - 1; };
  auto miss = [&](const std::vector<float>& x, size_t f, int ch, bool interior_only = false) {
    double e = 0;
    for (size_t i = 0; i < m.vertex_count(); ++i)
      if (!interior_only || inside(i)) e += std::pow(sample(x, i) - m.positions[f][i][ch], 2);
    return e;
  };
  auto objective = [&](const std::vector<float>& x, size_t f, int ch) {
    double e = 0;
    for (int r = 1; r < n - 1; ++r)
      for (int c = 1; c < n - 1; ++c) {
        const size_t s = size_t(r) * n + c;
        e += std::pow(4.0 * x[s] - x[s - 1] - x[s + 1] - x[s - n] - x[s + n], 2);
      }
    return e + weight * miss(x, f, ch);
  };
  std::mt19937 rng(seed());
  for (size_t f = 0; f < m.frame_count(); ++f)
    for (int ch = 0; ch < kChannels; ++ch) {
      const std::vector<float>& got = fit.frames[f].c[ch];
      const std::vector<float>& was = p.video.frames[f].c[ch];
      for (int k = 0; k < n; ++k)
        for (const size_t s : {size_t(k), size_t(n - 1) * n + k, size_t(k) * n, size_t(k) * n + n - 1})
          ASSERT_EQ(got[s], was[s]) << "frame " << f << " channel " << ch << ": the perimeter moved at " << s;
      const double j = objective(got, f, ch);
      EXPECT_LT(j, objective(was, f, ch)) << "frame " << f << " channel " << ch;
      EXPECT_LT(miss(close.frames[f].c[ch], f, ch, true), 0.5 * miss(was, f, ch, true)) << "frame " << f << " channel " << ch;
      for (int t = 0; t < 20; ++t) {
        std::vector<float> moved = got;
        const size_t s = size_t(1 + rng() % (n - 2)) * n + 1 + rng() % (n - 2);
        moved[s] += (t % 2 ? 1e-3f : -1e-3f);
        EXPECT_GT(objective(moved, f, ch), j) << "frame " << f << " channel " << ch << ": moving sample " << s << " lowers it";
      }
    }
}

}  // namespace
}  // namespace gv
