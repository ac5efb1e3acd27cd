// Hostile input: mutated, truncated and garbage streams through every parser and the stream
// decoder. Built with AddressSanitizer and UndefinedBehaviorSanitizer (tests/CMakeLists.txt), so
// any out-of-bounds access or overflow aborts the test; the assertions check clean status codes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "model/bits.hpp"
#include "model/decoder.hpp"
#include "model/entropy_enc.hpp"
#include "model/idwt.hpp"
#include "model/syntax_enc.hpp"

namespace gv {
namespace {

// A small valid stream: I, P (local), B (local blend), P (global), made with the model's encoder
// halves only (no host code, so this suite stays sanitizer-clean end to end).
std::vector<uint8_t> make_stream(int n, int levels) {
  SequenceParams sp;
  sp.n = n;
  sp.levels = levels;
  sp.patch_grid = 2;
  sp.overlap = 4;
  const int e = n - 1;
  sp.stitch.groups = {{0, static_cast<uint16_t>(e), static_cast<uint16_t>(2 * e), static_cast<uint16_t>(3 * e)}};
  sp.stitch.runs = {{1, static_cast<uint16_t>(e - 1), static_cast<uint16_t>(e / 2 - 1), 0}};
  std::vector<uint8_t> s;
  append_packet(s, PacketType::kSequence, write_sequence_payload(sp));
  std::mt19937 rng(7);
  const std::vector<uint8_t> shifts = default_shifts(sp.filter, levels);
  std::vector<IndexEntry> index;
  auto frame = [&](FrameType t, uint32_t disp, uint32_t r0, uint32_t r1, TransformMode m, BlendMode b) {
    FrameParams f;
    f.affine_frac = 20;
    f.translation_frac = 8;
    f.type = t;
    f.display = disp;
    f.ref[0] = r0;
    f.ref[1] = r1;
    if (t != FrameType::kI) f.tmode[0] = m;
    if (t == FrameType::kB) { f.tmode[1] = m; f.bmode = b; }
    const int count = m == TransformMode::kLocal ? 4 : 1;
    for (int r = 0; r < 2; ++r) {
      f.affine[r].assign(static_cast<size_t>(count) * 12, 0);
      for (int p = 0; p < count; ++p)
        for (int k = 0; k < 12; ++k)
          f.affine[r][p * 12 + k] = (k % 4 == 3) ? static_cast<int32_t>(rng() % 2000) - 1000
                                   : (k / 4 == k % 4 ? (1 << 20) : 0) + static_cast<int32_t>(rng() % 4000) - 2000;
    }
    const int bc = b == BlendMode::kLocal ? 4 : 1;
    f.blend.assign(static_cast<size_t>(bc) * 9, 1 << 13);
    for (int c = 0; c < 3; ++c) {
      std::vector<Coef> img(static_cast<size_t>(n) * n), tmp(static_cast<size_t>(n) * n);
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x)
          img[static_cast<size_t>(y) * n + x] = static_cast<Coef>(8000 * std::sin(0.2 * x + c) * std::cos(0.15 * y)) +
                                                static_cast<Coef>(rng() % 64);
      EXPECT_EQ(fdwt(img.data(), n, levels, sp.filter, 16, tmp.data()), Status::kOk);
      const ChannelParams cp{n, levels, 16, shifts.data(), 0};
      EXPECT_EQ(encode_channel(img.data(), cp, &f.channel[c]), Status::kOk);
      f.cut[c] = static_cast<uint32_t>(f.channel[c].bytes.size() / 2);
    }
    index.push_back({disp, t, s.size()});
    append_packet(s, PacketType::kFrame, write_frame_payload(f));
  };
  frame(FrameType::kI, 0, 0, 0, TransformMode::kIdentity, BlendMode::kGlobal);
  frame(FrameType::kP, 2, 0, 0, TransformMode::kLocal, BlendMode::kGlobal);
  frame(FrameType::kB, 1, 0, 2, TransformMode::kLocal, BlendMode::kLocal);
  frame(FrameType::kP, 3, 2, 0, TransformMode::kGlobal, BlendMode::kGlobal);
  append_index(s, index);
  return s;
}

struct Count {
  int frames = 0, errors = 0;
  std::vector<uint8_t>* ws = nullptr;
};

StreamSummary run(const std::vector<uint8_t>& s, int lod = 0) {
  static std::vector<uint8_t> ws(16 << 20);  // reused: fresh 16 MiB per run is slow under ASan
  StreamSink sink;
  Count c;
  c.ws = &ws;
  sink.ctx = &c;
  sink.sequence = [](void* p, const SequenceHeader&, size_t, size_t bytes, uint8_t** out) {
    std::vector<uint8_t>& w = *static_cast<Count*>(p)->ws;
    if (bytes > w.size()) return Status::kLimitExceeded;
    *out = w.data();
    return Status::kOk;
  };
  sink.frame = [](void* p, const DecodedFrame& f, size_t) {
    // Touch every output sample so a bad pointer would be caught.
    int64_t sum = 0;
    for (int ch = 0; ch < 3; ++ch)
      for (int i = 0; i < f.n * f.n; ++i) sum += f.plane[ch][i];
    static_cast<Count*>(p)->frames += 1 + static_cast<int>(sum & 0);
  };
  sink.error = [](void* p, size_t, Status s, bool) {
    EXPECT_NE(s, Status::kOk);
    static_cast<Count*>(p)->errors++;
  };
  StreamSummary sum;
  decode_stream(s.data(), s.size(), lod, sink, &sum);
  EXPECT_EQ(static_cast<int>(sum.frames), c.frames);
  return sum;
}

// Recomputes every packet's CRC so mutations reach the parsers behind it.
void refresh_crcs(std::vector<uint8_t>& s) {
  size_t pos = 0;
  while (pos + kPacketOverhead <= s.size()) {
    if (std::memcmp(s.data() + pos, kSync, 4) != 0) { ++pos; continue; }
    const uint32_t len = s[pos + 6] | (s[pos + 7] << 8) | (s[pos + 8] << 16) | (static_cast<uint32_t>(s[pos + 9]) << 24);
    if (len > s.size() - pos - kPacketOverhead) { ++pos; continue; }
    const uint32_t crc = crc32(s.data() + pos + 4, 6 + len);
    for (int i = 0; i < 4; ++i) s[pos + 10 + len + i] = static_cast<uint8_t>(crc >> (8 * i));
    pos += kPacketOverhead + len;
  }
}

TEST(Robustness, CleanStreamDecodes) {
  const std::vector<uint8_t> s = make_stream(17, 3);
  const StreamSummary sum = run(s);
  EXPECT_EQ(sum.frames, 4u);
  EXPECT_EQ(sum.errors, 0u);
  EXPECT_TRUE(sum.footer);
  EXPECT_EQ(run(s, 2).frames, 4u);
}

TEST(Robustness, MutationsBehindValidCrcs) {
  const std::vector<uint8_t> base = make_stream(17, 3);
  std::mt19937 rng(99);
  for (int trial = 0; trial < 6000; ++trial) {
    std::vector<uint8_t> s = base;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < edits; ++k) {
      const size_t at = rng() % s.size();
      switch (rng() % 4) {
        case 0: s[at] ^= static_cast<uint8_t>(1u << (rng() % 8)); break;
        case 1: s[at] = static_cast<uint8_t>(rng()); break;
        case 2: s[at] = (rng() & 1) ? 0xFF : 0x00; break;
        default: s.insert(s.begin() + at, static_cast<uint8_t>(rng())); break;
      }
    }
    if (trial % 2 == 0) refresh_crcs(s);
    run(s);
  }
}

TEST(Robustness, TruncationAtEveryByte) {
  const std::vector<uint8_t> base = make_stream(9, 2);
  for (size_t cut = 0; cut <= base.size(); ++cut) {
    std::vector<uint8_t> s(base.begin(), base.begin() + cut);
    run(s);
  }
}

TEST(Robustness, GarbageAndEmptyInput) {
  std::mt19937 rng(5);
  run({});
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<uint8_t> s(rng() % 4096);
    for (auto& b : s) b = static_cast<uint8_t>(rng());
    if (s.size() > 8 && trial % 2) std::memcpy(s.data(), kSync, 4);
    run(s);
  }
}

TEST(Robustness, EntropyDecoderOnRandomPayloads) {
  std::mt19937 rng(6);
  const int n = 33, levels = 5;
  std::vector<Coef> out(static_cast<size_t>(n) * n);
  std::vector<uint8_t> work(entropy_workspace_bytes(n, levels));
  uint8_t shifts[6] = {0, 1, 2, 3, 4, 6};
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<uint8_t> pay(rng() % 2000);
    for (auto& b : pay) b = static_cast<uint8_t>(rng());
    ChannelParams p{n, levels, 16, shifts, static_cast<int>(rng() % 31)};
    ChannelStats st;
    ASSERT_EQ(decode_channel(pay.data(), pay.size(), p, out.data(), work.data(), work.size(), &st), Status::kOk);
    const int32_t lim = 1 << (16 + kDatapathHeadroom);
    for (Coef c : out) ASSERT_TRUE(c >= -lim && c < lim);
    std::vector<Coef> tmp(static_cast<size_t>(n) * n);
    idwt(out.data(), n, levels, Filter::kDD137, 16, tmp.data());
  }
}

TEST(Robustness, HeaderParsersOnRandomBytes) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<uint8_t> b(rng() % 300);
    for (auto& x : b) x = static_cast<uint8_t>(rng());
    if (b.size() > 8 && trial % 3 == 0) { b[0] = 1; b[1] = 0; b[2] = 17; b[3] = 0; b[4] = 3; b[5] = 1; b[6] = 16; b[7] = 2; }
    SequenceHeader h;
    if (parse_sequence_header(b.data(), b.size(), &h) == Status::kOk) {
      std::vector<uint8_t> ws(Decoder::workspace_bytes(h, 0));
      Decoder d;
      EXPECT_EQ(d.start(h, 0, ws.data(), ws.size()), Status::kOk);
    }
    FrameHeader f;
    parse_frame_header(b.data(), b.size(), &f);
    uint32_t count;
    parse_index_count(b.data(), b.size(), &count);
  }
}

}  // namespace
}  // namespace gv
