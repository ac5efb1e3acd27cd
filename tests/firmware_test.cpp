// The firmware's device-side pieces on the host: its MD5 against OpenSSL's, the player (the
// model's stream decoder over the core's driver) with the software core decoding every
// conformance vector to its recorded MD5s and recovering from damage frame for frame as the
// model does, the USB device (docs/usb.md) driven through its endpoints as a host would, and the
// software core refusing bad configurations without touching memory it was not given.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "firmware/device.hpp"
#include "tests/device_host.hpp"
#include "firmware/player.hpp"
#include "firmware/soft_core.hpp"
#include "host/io.hpp"
#include "tests/vectors.hpp"
#include "model/decoder.hpp"

namespace gv::fw {
namespace {

namespace fs = std::filesystem;
using test::kVectors;
using test::slurp;

std::string hex(const uint8_t d[16]) {
  char h[33];
  md5_hex(d, h);
  return h;
}

std::string md5_of(const std::vector<uint8_t>& v) {
  Md5 m;
  m.update(v.data(), v.size());
  uint8_t d[16];
  m.finish(d);
  return hex(d);
}

TEST(Md5, Rfc1321TestSuite) {
  // RFC 1321 appendix A.5.
  const std::pair<const char*, const char*> suite[] = {
      {"", "d41d8cd98f00b204e9800998ecf8427e"},
      {"a", "0cc175b9c0f1b6a831c399e269772661"},
      {"abc", "900150983cd24fb0d6963f7d28e17f72"},
      {"message digest", "f96b697d7cb7938d525a2f31aaf161d0"},
      {"abcdefghijklmnopqrstuvwxyz", "c3fcd3d76192e4007dfb496cca67e13b"},
      {"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789", "d174ab98d277d9f5a5611c2c9f419d9f"},
      {"12345678901234567890123456789012345678901234567890123456789012345678901234567890",
       "57edf4a22be3c955ac49da2e2107b67a"},
  };
  for (const auto& [text, want] : suite) {
    const std::string s = text;
    EXPECT_EQ(md5_of(std::vector<uint8_t>(s.begin(), s.end())), want) << '"' << s << '"';
  }
}

// Every length around the 64-byte block and its 56-byte padding boundary, fed whole and in
// random pieces, against OpenSSL's MD5 (host/io.cpp).
TEST(Md5, EqualsOpenSslOnEveryLengthAndSplit) {
  std::mt19937 rng(12345);
  for (size_t len = 0; len < 300; ++len) {
    std::vector<uint8_t> v(len);
    for (auto& b : v) b = static_cast<uint8_t>(rng());
    const std::string want = gv::md5_hex(v.data(), v.size());
    EXPECT_EQ(md5_of(v), want) << "length " << len;
    Md5 m;
    for (size_t at = 0; at < len;) {
      const size_t n = std::min<size_t>(len - at, rng() % 70);
      m.update(v.data() + at, n);
      at += n;
    }
    uint8_t d[16];
    m.finish(d);
    EXPECT_EQ(hex(d), want) << "length " << len << " in pieces";
  }
}

// A stream through the player over the software core, and through the model's stream decoder:
// the "display md5" lines of each and the errors they reported.
struct Played {
  std::string md5;
  std::vector<std::string> errors;
};

// through_core: the player over the software core (frames laid out and started by `plan`);
// else the model's StreamDecoder.
Played decode(const std::vector<uint8_t>& s, int lod, bool through_core, CorePlan plan = CorePlan::kAuto) {
  struct Ctx {
    Played r;
    Player* player = nullptr;
    std::vector<uint8_t> ws;
  } ctx;
  StreamSink k;
  k.ctx = &ctx;
  k.sequence = [](void* c, const SequenceHeader&, size_t, size_t bytes, uint8_t** ws) {
    Ctx* x = static_cast<Ctx*>(c);
    if (x->player) {  // the core's memory
      const CoreBus& bus = x->player->decoder().bus();
      if (bytes > bus.mem_len) return Status::kWorkspaceTooSmall;
      *ws = bus.mem;
    } else {
      x->ws.assign(bytes, 0);
      *ws = x->ws.data();
    }
    return Status::kOk;
  };
  k.frame = [](void* c, const DecodedFrame& f, size_t) {
    uint8_t d[16];
    frame_md5(f, d);
    static_cast<Ctx*>(c)->r.md5 += std::to_string(f.display) + " " + hex(d) + "\n";
  };
  k.error = [](void* c, size_t at, Status st, bool skipped) {
    static_cast<Ctx*>(c)->r.errors.push_back(std::to_string(at) + (skipped ? " skipped " : " ") + status_text(st));
  };
  if (!through_core) {
    StreamDecoder d(lod, k);
    d.feed(s.data(), s.size(), true);
    return ctx.r;
  }
  std::vector<uint64_t> mem(1u << 20);  // 8 MiB, 8-byte aligned
  std::vector<Coef> tmp(129 * 129);
  SoftCore core(reinterpret_cast<uint8_t*>(mem.data()), mem.size() * 8, tmp.data(), tmp.size());
  Player p(lod, k);
  ctx.player = &p;
  p.decoder().attach(core.bus());
  p.decoder().set_plan(plan);
  p.feed(s.data(), s.size(), true);
  return ctx.r;
}
Played play(const std::vector<uint8_t>& s, int lod) { return decode(s, lod, true); }
Played model(const std::vector<uint8_t>& s, int lod) { return decode(s, lod, false); }


TEST(Player, SoftCoreDecodesEveryVectorToItsRecordedMd5s) {
  int lists = 0;
  for (const test::Md5List& l : test::md5_lists()) {
    ++lists;
    const Played r = play(read_file(l.stream.string()), l.lod);
    EXPECT_TRUE(r.errors.empty()) << l.stream << ": " << (r.errors.empty() ? "" : r.errors[0]);
    EXPECT_EQ(r.md5, slurp(l.md5)) << l.stream << " lod " << l.lod;
  }
  EXPECT_GE(lists, 7);
}

// The same through OPS.ONE_CHAN and PRED_ONLY: every frame channel by channel, predicted into
// the reconstruction's own plane (the UP5K board's plan, which the software core must take too).
TEST(Player, SoftCoreDecodesEveryVectorChannelByChannel) {
  int lists = 0;
  for (const test::Md5List& l : test::md5_lists()) {
    ++lists;
    const Played r = decode(read_file(l.stream.string()), l.lod, true, CorePlan::kChannel);
    EXPECT_TRUE(r.errors.empty()) << l.stream << ": " << (r.errors.empty() ? "" : r.errors[0]);
    EXPECT_EQ(r.md5, slurp(l.md5)) << l.stream << " lod " << l.lod;
  }
  EXPECT_GE(lists, 7);
}

// Damage (a flipped byte in a frame packet, a cut in the middle of the stream) is reported at
// the same bytes, and the frames that follow are the model's, frame for frame.
TEST(Player, RecoversFromDamageAsTheModelDoes) {
  const std::vector<uint8_t> s = read_file((kVectors / "gop_ball65_global_dd137.gv").string());
  std::mt19937 rng(777);
  for (int trial = 0; trial < 12; ++trial) {
    std::vector<uint8_t> d = s;
    const size_t at = 200 + rng() % (d.size() - 400);
    if (trial % 3 == 2)
      d.erase(d.begin() + static_cast<long>(at), d.begin() + static_cast<long>(at + 1 + rng() % 300));
    else
      d[at] ^= static_cast<uint8_t>(1u << (rng() % 8));
    const Played want = model(d, 0), got = play(d, 0);
    EXPECT_EQ(got.md5, want.md5) << "damage at byte " << at;
    EXPECT_EQ(got.errors, want.errors) << "damage at byte " << at;
    EXPECT_FALSE(want.errors.empty()) << "damage at byte " << at << " went unnoticed";
  }
}

// The USB device over the software core, driven through its endpoints as a host's stack would
// (tests/device_host.hpp).
class Board {
 public:
  explicit Board(uint16_t max_packet = 64, size_t tx_len = 64 << 10, size_t rx_len = 256 << 10)
      : host_(core_.bus(), max_packet, tx_len, rx_len) {}
  Device& dev() { return host_.dev(); }
  int control(uint8_t type, uint8_t req, uint16_t value, uint16_t length, uint8_t* data = nullptr) {
    return host_.control(type, req, value, length, data);
  }
  Replies play(const std::vector<uint8_t>& s, uint16_t options = 0) { return host_.play(s, options); }

 private:
  std::vector<uint64_t> mem_ = std::vector<uint64_t>(1u << 20);
  std::vector<Coef> tmp_ = std::vector<Coef>(129 * 129);
  SoftCore core_{reinterpret_cast<uint8_t*>(mem_.data()), mem_.size() * 8, tmp_.data(), tmp_.size()};
  DeviceHost host_;
};

TEST(Device, DecodesEveryVectorThroughItsEndpoints) {
  int streams = 0;
  for (const auto& e : fs::directory_iterator(kVectors)) {
    if (e.path().extension() != ".gv") continue;
    ++streams;
    const std::vector<uint8_t> s = read_file(e.path().string());
    fs::path want = e.path();
    want.replace_extension(".md5");
    Board b;
    const Replies r = b.play(s);
    EXPECT_EQ(r.md5, slurp(want)) << e.path();
    EXPECT_TRUE(r.errors.empty()) << e.path() << ": " << (r.errors.empty() ? "" : r.errors[0]);
    EXPECT_EQ(r.sequences, 1u);
    EXPECT_EQ(r.end_frames, r.display.size());
  }
  EXPECT_GE(streams, 5);
}

// READBACK: every frame's samples, equal to the model's decoded frame.
TEST(Device, ReadbackEqualsTheModelsFrames) {
  const std::vector<uint8_t> s = read_file((kVectors / "b_tube33_localblend_dd97.gv").string());
  std::vector<std::vector<int16_t>> want;
  std::vector<uint8_t> ws;
  StreamSink k;
  struct Ctx {
    std::vector<std::vector<int16_t>>* want;
    std::vector<uint8_t>* ws;
  } ctx{&want, &ws};
  k.ctx = &ctx;
  k.sequence = [](void* c, const SequenceHeader&, size_t, size_t bytes, uint8_t** w) {
    static_cast<Ctx*>(c)->ws->assign(bytes, 0);
    *w = static_cast<Ctx*>(c)->ws->data();
    return Status::kOk;
  };
  k.frame = [](void* c, const DecodedFrame& f, size_t) {
    std::vector<int16_t> v;
    for (int ch = 0; ch < kChannels; ++ch) v.insert(v.end(), f.plane[ch], f.plane[ch] + f.n * f.n);
    static_cast<Ctx*>(c)->want->push_back(v);
  };
  StreamDecoder d(0, k);
  d.feed(s.data(), s.size(), true);
  Board b;
  const Replies r = b.play(s, usb::kReadback | usb::kNoMd5);
  ASSERT_EQ(r.samples.size(), want.size());
  for (uint32_t i = 0; i < want.size(); ++i) EXPECT_EQ(r.samples.at(i), want[i]) << "frame " << i;
  EXPECT_EQ(r.md5.find("d41d8cd9"), std::string::npos);
}

// SET_OPTIONS' level of detail: the reduced-size frames the model records.
TEST(Device, DecodesAtTheLevelOfDetailAsked) {
  const std::vector<uint8_t> s = read_file((kVectors / "gop_ball65_global_dd137.gv").string());
  for (int lod = 1; lod <= 2; ++lod) {
    Board b;
    const Replies r = b.play(s, static_cast<uint16_t>(lod << usb::kLodShift));
    EXPECT_EQ(r.md5, slurp(kVectors / ("gop_ball65_global_dd137.lod" + std::to_string(lod) + ".md5"))) << "lod " << lod;
  }
  Board b;  // more levels than the sequence has: the sequence is refused, its frames reported
  const Replies r = b.play(s, static_cast<uint16_t>(9 << usb::kLodShift));
  EXPECT_TRUE(r.md5.empty());
  ASSERT_FALSE(r.errors.empty());
  EXPECT_NE(r.errors[0].find(status_text(Status::kBadGrid)), std::string::npos) << r.errors[0];
}

// Damage in transit is reported at the bytes the model reports it, and the frames are the
// model's, frame for frame; the device goes on to END.
TEST(Device, DamageIsReportedAndRecoveredFromAsTheModelDoes) {
  const std::vector<uint8_t> s = read_file((kVectors / "gop_ball65_global_dd137.gv").string());
  std::mt19937 rng(4242);
  for (int trial = 0; trial < 6; ++trial) {
    std::vector<uint8_t> d = s;
    for (int k = 0; k < 1 + trial % 3; ++k) d[100 + rng() % (d.size() - 200)] ^= 0x10;
    const Played want = model(d, 0);
    Board b;
    const Replies r = b.play(d);
    EXPECT_EQ(r.md5, want.md5) << "trial " << trial;
    EXPECT_EQ(r.errors, want.errors) << "trial " << trial;
    EXPECT_EQ(r.end_failed, want.errors.size());
  }
}

// A host that stops reading replies stops the decoding, then the stream: the endpoint NAKs,
// the replies stay within the buffer, and once the host reads again nothing is missing.
TEST(Device, AHostThatStopsReadingStopsTheStreamAndLosesNothing) {
  const std::vector<uint8_t> s = read_file((kVectors / "gop_ball65_global_dd137.gv").string());
  EXPECT_GT(s.size(), 4096u);
  for (size_t tx = 90; tx <= 300; tx += 11) {  // room for two to five replies
    Board b(64, tx, 4096);                      // the stream is 1.6 times the stream buffer
    Device& dev = b.dev();
    size_t at = 0;
    for (int step = 0; step < 20000; ++step) {
      if (at < s.size() && dev.out_ready()) at += dev.out(s.data() + at, std::min<size_t>(64, s.size() - at));
      dev.poll();
      ASSERT_LE(dev.replies_queued(), tx);
    }
    EXPECT_FALSE(dev.out_ready()) << "the device kept taking the stream with its replies unread";
    EXPECT_LT(at, s.size());
    EXPECT_EQ(dev.replies_lost(), 0u) << "reply buffer " << tx;
    const Replies r = b.play(std::vector<uint8_t>(s.begin() + static_cast<long>(at), s.end()));
    EXPECT_EQ(r.md5, slurp(kVectors / "gop_ball65_global_dd137.md5")) << "reply buffer " << tx;
    EXPECT_TRUE(r.errors.empty());
  }
}

// Batches ending on a full packet end with a zero-length packet, and the replies still parse
// (a 16-byte endpoint makes SEQUENCE and ERROR batches end on a packet boundary).
TEST(Device, FullPacketBatchesEndWithAZeroLengthPacket) {
  const std::vector<uint8_t> s = read_file((kVectors / "p_torus33_local_dd137.gv").string());
  Board b(16);
  const Replies r = b.play(s);
  EXPECT_GT(r.zlps, 0u);
  EXPECT_EQ(r.md5, slurp(kVectors / "p_torus33_local_dd137.md5"));
}

TEST(Device, ControlRequests) {
  Board b;
  uint8_t info[64] = {};
  ASSERT_EQ(b.control(usb::kVendorIn, usb::kGetInfo, 0, 32, info), 32);
  auto u32 = [](const uint8_t* p) { return uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24; };
  EXPECT_EQ(u32(info), usb::kInfoMagic);
  EXPECT_EQ(info[4] | info[5] << 8, usb::kProtocol);
  EXPECT_EQ(u32(info + 8), kCoreId);
  EXPECT_EQ(u32(info + 16), (256u << 10) - 64);
  EXPECT_EQ(u32(info + 28), usb::kOptions);
  // Malformed or unknown requests STALL.
  EXPECT_EQ(b.control(usb::kVendorIn, usb::kGetInfo, 0, 16, info), -1) << "wLength short of INFO";
  EXPECT_EQ(b.control(usb::kVendorIn, 0x7F, 0, 32, info), -1) << "unknown request";
  EXPECT_EQ(b.control(usb::kVendorOut, usb::kGetInfo, 0, 0), -1) << "wrong direction";
  EXPECT_EQ(b.control(usb::kVendorOut, usb::kSetOptions, 0x80, 0), -1) << "reserved option bit";
  EXPECT_EQ(b.control(usb::kVendorOut, usb::kReset, 0, 4), -1) << "RESET with data";
  EXPECT_EQ(b.control(0x21, usb::kReset, 0, 0), -1) << "class request";
  uint8_t buf[64];
  EXPECT_EQ(b.dev().control(usb::Setup{usb::kVendorIn, usb::kGetStatus, 0, 1, 16}, buf, sizeof buf), -1) << "wIndex 1";
  // RESET in the middle of a stream: the next stream decodes whole.
  const std::vector<uint8_t> s = read_file((kVectors / "i_ball33_lossless_legall53.gv").string());
  Device& dev = b.dev();
  for (size_t at = 0; at < s.size() / 2 && dev.out_ready(); at += 64) dev.out(s.data() + at, 64);
  for (int k = 0; k < 100; ++k) dev.poll();
  uint8_t st[16];
  ASSERT_EQ(b.control(usb::kVendorIn, usb::kGetStatus, 0, 16, st), 16);
  EXPECT_GT(u32(st), 0u) << "bytes accepted";
  EXPECT_EQ(b.control(usb::kVendorOut, usb::kReset, 0, 0), 0);
  ASSERT_EQ(b.control(usb::kVendorIn, usb::kGetStatus, 0, 16, st), 16);
  EXPECT_EQ(u32(st), 0u);
  EXPECT_EQ(u32(st + 12), 0u) << "replies dropped by RESET";
  const Replies r = b.play(s);
  EXPECT_EQ(r.md5, slurp(kVectors / "i_ball33_lossless_legall53.md5"));
}

// The software core on configurations the firmware never writes: each ERROR bit, STATUS.ERROR,
// and nothing written outside the buffers it was given (the memory's guard bytes stay).
class SoftCoreChecks : public ::testing::Test {
 protected:
  static constexpr size_t kMem = 1 << 16, kGuard = 4096;
  std::vector<uint64_t> words = std::vector<uint64_t>((kMem + kGuard) / 8, 0x5A5A5A5A5A5A5A5Aull);
  std::vector<Coef> tmp = std::vector<Coef>(33 * 33);
  uint8_t* mem = reinterpret_cast<uint8_t*>(words.data());
  SoftCore core{mem, kMem, tmp.data(), tmp.size()};

  // A valid 17² I-frame: coefficients at 0, reconstruction after them, two levels, LeGall.
  void valid() {
    core.write(kGrid, static_cast<uint32_t>(field::kGridM.put(17) | field::kGridLevels.put(2) |
                                            field::kGridBitDepth.put(12)));
    core.write(kOps, 0);
    core.write(kPlane, 17 * 17 * 2 + 6);  // 584: a multiple of 8
    core.write(kCplane, 17 * 17 * 4 + 4);
    core.write(kCoef, 0);
    core.write(kRec, 4096);
    core.write(kStitchCount, 0);
    for (size_t i = 0; i < kMem; ++i) mem[i] = 0;
  }
  uint32_t start() {
    core.write(kCtrl, 1);
    return core.read(kError);
  }
  void expect_guard() {
    for (size_t i = kMem; i < kMem + kGuard; ++i) ASSERT_EQ(mem[i], 0x5A) << "byte " << i << " beyond the memory";
  }
};

TEST_F(SoftCoreChecks, AValidFrameRunsAndEachRuleIsChecked) {
  valid();
  EXPECT_EQ(start(), 0u);
  EXPECT_EQ(core.read(kStatus), field::kStatusDone.put(1));
  valid();
  core.write(kGrid, static_cast<uint32_t>(field::kGridM.put(15) | field::kGridLevels.put(2) | field::kGridBitDepth.put(12)));
  EXPECT_EQ(start(), kErrGrid);  // M = 2^2 k + 1 does not hold for 15
  EXPECT_NE(core.read(kStatus) & field::kStatusError.mask(), 0u);
  valid();
  core.write(kGrid, static_cast<uint32_t>(field::kGridM.put(35) | field::kGridLevels.put(1) | field::kGridBitDepth.put(12)));
  EXPECT_EQ(start() & kErrGrid, kErrGrid);  // beyond the idwt scratch: CAPS.MAX_GRID is 33
  valid();
  core.write(kGrid, static_cast<uint32_t>(field::kGridM.put(17) | field::kGridFilter.put(3) | field::kGridBitDepth.put(12)));
  EXPECT_EQ(start(), kErrFormat);
  valid();
  core.write(kRec, 4100);
  EXPECT_EQ(start(), kErrAlign);
  valid();
  core.write(kPlane, 64);
  EXPECT_EQ(start(), kErrStride);
  valid();
  core.write(kRec, kMem - 8);  // three planes from here run past the memory
  EXPECT_EQ(start(), kErrRange);
  valid();
  core.write(kOps, static_cast<uint32_t>(field::kOpsAff0.put(1) | field::kOpsAff0Local.put(1)));
  core.write(kFrac, static_cast<uint32_t>(field::kFracAffine.put(16)));
  core.write(kCounts, static_cast<uint32_t>(field::kCountsAff0.put(300)));
  EXPECT_EQ(start(), kErrCount);
  expect_guard();
}

TEST_F(SoftCoreChecks, MalformedListsAndWeightsAreRefused) {
  auto entry = [&](uint32_t k, uint32_t index, uint32_t size, bool last) {
    const uint32_t e = static_cast<uint32_t>(field::kMemberIndex.put(index) | field::kMemberSize.put(size) |
                                             field::kMemberLast.put(last));
    memcpy(mem + 30000 + 4 * k, &e, 4);
  };
  const struct {
    const char* what;
    uint32_t entries[3][3];  // index, size, last
    uint32_t count;
  } lists[] = {
      {"a group of one", {{5, 1, 1}}, 1},
      {"a size that is not the group's", {{5, 0, 0}, {6, 3, 1}}, 2},
      {"a member outside the plane", {{5, 0, 0}, {17 * 17, 2, 1}}, 2},
      {"the list ends inside a group", {{5, 0, 0}, {6, 0, 0}}, 2},
  };
  for (const auto& l : lists) {
    valid();
    for (uint32_t k = 0; k < l.count; ++k) entry(k, l.entries[k][0], l.entries[k][1], l.entries[k][2]);
    core.write(kStitchList, 30000);
    core.write(kStitchCount, l.count);
    EXPECT_EQ(start(), kErrStitch) << l.what;
  }
  // A local affine pass whose weight word names patch 9 of a 4-patch table.
  valid();
  core.write(kOps, static_cast<uint32_t>(field::kOpsAff0.put(1) | field::kOpsAff0Local.put(1)));
  core.write(kFrac, static_cast<uint32_t>(field::kFracAffine.put(16)));
  core.write(kCounts, static_cast<uint32_t>(field::kCountsAff0.put(4)));
  core.write(kAff0Src, 8192);
  core.write(kAff0Dst, 12288);
  core.write(kAff0Tab, 16384);
  core.write(kWeights, 20480);
  const uint64_t w = field::kWeightPatch1.put(9);
  memcpy(mem + 20480 + 8 * 100, &w, 8);
  EXPECT_EQ(start(), kErrCount);
  expect_guard();
}

}  // namespace
}  // namespace gv::fw
