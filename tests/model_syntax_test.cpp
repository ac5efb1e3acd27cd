// Packets, sequence header and frame header: round trips and every validation error
// (docs/bitstream.md §3-§6).
#include <gtest/gtest.h>

#include <vector>

#include "model/bits.hpp"
#include "model/bits_enc.hpp"
#include "model/syntax.hpp"
#include "model/syntax_enc.hpp"

namespace gv {
namespace {

TEST(Crc32, KnownCheckValue) {
  const char* s = "123456789";  // CRC-32/ISO-HDLC check value
  EXPECT_EQ(crc32(reinterpret_cast<const uint8_t*>(s), 9), 0xCBF43926u);
}

TEST(ExpGolomb, RoundTrip) {
  BitWriter w;
  const int32_t vals[] = {0, 1, -1, 2, -2, 1000, -1000, 1 << 29, -(1 << 29), 2147483647};
  for (int32_t v : vals) w.se(v);
  w.ue(0);
  w.ue(4000000000u);
  BitReader r(w.data().data(), w.data().size());
  for (int32_t v : vals) EXPECT_EQ(r.se(), v);
  EXPECT_EQ(r.ue(), 0u);
  EXPECT_EQ(r.ue(), 4000000000u);
  EXPECT_TRUE(r.ok());
  r.ue();
  r.ue();
  EXPECT_FALSE(r.ok()) << "reading past the end must fail";
}

SequenceParams params() {
  SequenceParams p;
  p.n = 33;
  p.levels = 5;
  p.patch_grid = 2;
  p.overlap = 8;
  p.stitch.groups = {{0, 32, 64, 96}};
  p.stitch.runs = {{1, 31, 15, 0}};
  return p;
}

TEST(SequenceHeader, RoundTrip) {
  const SequenceParams p = params();
  const std::vector<uint8_t> pay = write_sequence_payload(p);
  SequenceHeader h;
  ASSERT_EQ(parse_sequence_header(pay.data(), pay.size(), &h), Status::kOk);
  EXPECT_EQ(h.n, 33);
  EXPECT_EQ(h.levels, 5);
  EXPECT_EQ(h.patch_grid, 2);
  EXPECT_EQ(h.overlap, 8);
  EXPECT_EQ(h.group_count, 1);
  EXPECT_EQ(h.run_count, 1);
  const StitchRun r = stitch_run(h, 0);
  EXPECT_EQ(r.a, 1);
  EXPECT_EQ(r.b, 31);
  EXPECT_EQ(r.length, 15);
  const uint8_t* pos;
  EXPECT_EQ(stitch_group_size(h, 0, &pos), 4);
  // Every truncation fails cleanly.
  for (size_t cut = 0; cut < pay.size(); ++cut)
    EXPECT_NE(parse_sequence_header(pay.data(), cut, &h), Status::kOk) << cut;
}

Status parse_with(SequenceParams p) {
  const std::vector<uint8_t> pay = write_sequence_payload(p);
  SequenceHeader h;
  return parse_sequence_header(pay.data(), pay.size(), &h);
}

TEST(SequenceHeader, RejectsEachBadField) {
  SequenceParams p = params();
  p.n = 34;
  EXPECT_EQ(parse_with(p), Status::kBadGrid);
  p = params();
  p.levels = 6;
  p.shifts.assign(7, 0);
  EXPECT_EQ(parse_with(p), Status::kBadGrid);
  p = params();
  p.filter = static_cast<Filter>(7);
  EXPECT_EQ(parse_with(p), Status::kBadFilter);
  p = params();
  p.bit_depth = 17;
  EXPECT_EQ(parse_with(p), Status::kBadBitDepth);
  p = params();
  p.shifts = {0, 0, 0, 0, 0, 9};
  EXPECT_EQ(parse_with(p), Status::kBadShift);
  p = params();
  p.exponent = 63;
  EXPECT_EQ(parse_with(p), Status::kBadDequant);
  p = params();
  p.patch_grid = 0;
  EXPECT_EQ(parse_with(p), Status::kBadPatchGrid);
  p = params();
  p.overlap = 300;
  EXPECT_EQ(parse_with(p), Status::kBadOverlap);
  p = params();
  p.weight_table.assign(8, 100);
  p.weight_table[3] = 120;  // increasing
  EXPECT_EQ(parse_with(p), Status::kBadWeightTable);
  p = params();
  p.stitch.groups = {{0, 200}};  // beyond the perimeter (128)
  EXPECT_EQ(parse_with(p), Status::kBadStitch);
  p = params();
  p.stitch.groups = {{0, 1}};  // 1 is also in the run
  EXPECT_EQ(parse_with(p), Status::kBadStitch);
  p = params();
  p.stitch.runs = {{1, 31, 0, 0}};  // empty run
  EXPECT_EQ(parse_with(p), Status::kBadStitch);
  p = params();
  p.stitch.groups = {{5}};  // a group of one
  EXPECT_EQ(parse_with(p), Status::kBadStitch);
  std::vector<uint8_t> pay = write_sequence_payload(params());
  pay[0] = 2;
  SequenceHeader h;
  EXPECT_EQ(parse_sequence_header(pay.data(), pay.size(), &h), Status::kBadVersion);
  pay = write_sequence_payload(params());
  pay.push_back(0);
  EXPECT_EQ(parse_sequence_header(pay.data(), pay.size(), &h), Status::kBadPayloadLength);
}

TEST(Packet, RoundTripAndDamage) {
  std::vector<uint8_t> s;
  append_packet(s, PacketType::kFrame, {1, 2, 3, 4, 5});
  Packet p;
  ASSERT_EQ(parse_packet(s.data(), s.size(), &p), Status::kOk);
  EXPECT_EQ(p.payload_len, 5u);
  EXPECT_EQ(p.total_len, s.size());
  for (size_t cut = 0; cut < s.size(); ++cut) EXPECT_EQ(parse_packet(s.data(), cut, &p), Status::kTruncated);
  for (size_t i = 0; i < s.size(); ++i) {
    std::vector<uint8_t> d = s;
    d[i] ^= 0x10;
    EXPECT_NE(parse_packet(d.data(), d.size(), &p), Status::kOk) << "flipped byte " << i;
  }
}

FrameParams pframe() {
  FrameParams f;
  f.type = FrameType::kP;
  f.display = 3;
  f.ref[0] = 2;
  f.tmode[0] = TransformMode::kGlobal;
  f.affine_frac = 20;
  f.affine[0] = {1 << 20, 5, -3, 700, 2, (1 << 20) - 9, 0, -12, 1, 1, 1 << 20, 44};
  return f;
}

TEST(FrameHeader, RoundTripWithSideInformation) {
  const FrameParams f = pframe();
  const std::vector<uint8_t> pay = write_frame_payload(f);
  FrameHeader fh;
  ASSERT_EQ(parse_frame_header(pay.data(), pay.size(), &fh), Status::kOk);
  EXPECT_EQ(fh.type, FrameType::kP);
  EXPECT_EQ(fh.display, 3u);
  SequenceParams sp = params();
  const std::vector<uint8_t> sq = write_sequence_payload(sp);
  SequenceHeader h;
  ASSERT_EQ(parse_sequence_header(sq.data(), sq.size(), &h), Status::kOk);
  int32_t a0[16 * 16 * 12], a1[16 * 16 * 12], bl[16 * 16 * 9];
  ASSERT_EQ(parse_side(h, fh, a0, a1, bl), Status::kOk);
  for (int k = 0; k < 12; ++k) EXPECT_EQ(a0[k], f.affine[0][k]);
  for (size_t cut = 0; cut < pay.size(); ++cut)
    EXPECT_NE(parse_frame_header(pay.data(), cut, &fh), Status::kOk) << cut;
}

TEST(FrameHeader, RejectsBadModesPrecisionAndCoefficients) {
  FrameHeader fh;
  FrameParams f = pframe();
  f.type = FrameType::kI;  // an I-frame may not carry a transform mode
  std::vector<uint8_t> pay = write_frame_payload(f);
  EXPECT_EQ(parse_frame_header(pay.data(), pay.size(), &fh), Status::kBadFrameType);
  f = pframe();
  f.affine_frac = 30;
  pay = write_frame_payload(f);
  EXPECT_EQ(parse_frame_header(pay.data(), pay.size(), &fh), Status::kBadTransform);
  pay = write_frame_payload(pframe());
  pay[0] = 3;
  EXPECT_EQ(parse_frame_header(pay.data(), pay.size(), &fh), Status::kBadFrameType);
  f = pframe();
  f.affine[0][0] = 1 << 25;  // 32.0 in Q20: beyond |a| < 16
  pay = write_frame_payload(f);
  ASSERT_EQ(parse_frame_header(pay.data(), pay.size(), &fh), Status::kOk);
  const std::vector<uint8_t> sq = write_sequence_payload(params());
  SequenceHeader h;
  ASSERT_EQ(parse_sequence_header(sq.data(), sq.size(), &h), Status::kOk);
  int32_t a0[16 * 16 * 12], a1[16 * 16 * 12], bl[16 * 16 * 9];
  EXPECT_EQ(parse_side(h, fh, a0, a1, bl), Status::kBadCoefficient);
  f = pframe();
  f.tmode[0] = TransformMode::kLocal;  // 4 patches expected, 1 sent
  pay = write_frame_payload(f);
  ASSERT_EQ(parse_frame_header(pay.data(), pay.size(), &fh), Status::kOk);
  EXPECT_EQ(parse_side(h, fh, a0, a1, bl), Status::kTruncated);
}

TEST(Perimeter, ClockwiseFromTheOrigin) {
  int r, c;
  perimeter_rc(5, 0, &r, &c);
  EXPECT_EQ(r * 10 + c, 0);
  perimeter_rc(5, 4, &r, &c);
  EXPECT_EQ(r * 10 + c, 4);   // top-right
  perimeter_rc(5, 8, &r, &c);
  EXPECT_EQ(r * 10 + c, 44);  // bottom-right
  perimeter_rc(5, 12, &r, &c);
  EXPECT_EQ(r * 10 + c, 40);  // bottom-left
  perimeter_rc(5, 15, &r, &c);
  EXPECT_EQ(r * 10 + c, 10);
}

}  // namespace
}  // namespace gv
