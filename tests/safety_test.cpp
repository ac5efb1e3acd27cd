// Nothing lost, nothing read out of bounds (issue #9): the incremental stream decoder against the
// whole-buffer one, decoding limits refused before allocation, every sequence of a stream, frame
// name patterns that never reach a format string, and outputs that never replace an input.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "host/decode.hpp"
#include "host/encoder.hpp"
#include "host/export.hpp"
#include "host/io.hpp"
#include "host/synth.hpp"
#include "model/syntax_enc.hpp"

namespace gv {
namespace {

namespace fs = std::filesystem;

std::vector<uint8_t> synth_stream(const char* name, int n, int frames, int bframes = 1) {
  EncodeConfig c;
  c.name = name;
  c.n = n;
  c.frames = frames;
  c.gop = 4;
  c.bframes = bframes;
  c.patches = 2;
  c.bpv = 6;
  return encode_video(synth::by_name(name, n, frames), c).stream;
}

// A stream without its footer, so that streams can be concatenated into one of several sequences.
std::vector<uint8_t> body(std::vector<uint8_t> s) {
  s.resize(s.size() - kFooterBytes);
  return s;
}

// Everything the stream decoder reports, as text, in order.
struct Trace : FrameConsumer {
  std::vector<std::string> ev;
  void sequence(const SequenceInfo& s) override { ev.push_back("seq " + std::to_string(s.index) + " n " + std::to_string(s.header.n)); }
  void frame(const SequenceInfo& s, const DecodedFrame& f) override {
    ev.push_back(std::to_string(s.index) + ":" + std::to_string(f.display) + " " + frame_md5(f));
  }
};

std::vector<std::string> trace(const DecodeReport& r, const Trace& t) {
  std::vector<std::string> v = t.ev;
  for (const StreamError& e : r.errors) v.push_back("err " + std::to_string(e.offset) + " " + e.text);
  return v;
}

// Feeds the model's StreamDecoder in chunks of random size, keeping only the unconsumed bytes, as
// decode_file does; returns frames and errors as text.
std::vector<std::string> feed_in_chunks(const std::vector<uint8_t>& s, uint32_t seed, size_t max_chunk) {
  struct Ctx {
    std::vector<std::string> ev;
    std::vector<uint8_t> ws;
  } c;
  StreamSink k;
  k.ctx = &c;
  k.sequence = [](void* p, const SequenceHeader& h, size_t, size_t bytes, uint8_t** ws) {
    Ctx& x = *static_cast<Ctx*>(p);
    x.ws.assign(bytes, 0);
    *ws = x.ws.data();
    x.ev.push_back("seq n " + std::to_string(h.n));
    return Status::kOk;
  };
  k.frame = [](void* p, const DecodedFrame& f, size_t at) {
    static_cast<Ctx*>(p)->ev.push_back(std::to_string(at) + ":" + std::to_string(f.display) + " " + frame_md5(f));
  };
  k.error = [](void* p, size_t at, Status st, bool skipped) {
    static_cast<Ctx*>(p)->ev.push_back("err " + std::to_string(at) + " " + status_text(st) + (skipped ? " skipped" : ""));
  };
  StreamDecoder d(0, k);
  std::mt19937 rng(seed);
  std::vector<uint8_t> buf;
  size_t pos = 0;
  while (!d.ended()) {
    while (pos < s.size() && (buf.size() < d.need() || rng() % 3 == 0)) {
      const size_t take = std::min(s.size() - pos, 1 + rng() % max_chunk);
      buf.insert(buf.end(), s.begin() + static_cast<std::ptrdiff_t>(pos), s.begin() + static_cast<std::ptrdiff_t>(pos + take));
      pos += take;
    }
    const size_t used = d.feed(buf.data(), buf.size(), pos == s.size());
    EXPECT_LE(used, buf.size());
    buf.erase(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(used));
    EXPECT_LE(buf.size(), s.size());
  }
  EXPECT_EQ(d.offset(), s.size());
  return c.ev;
}

TEST(StreamDecoder, FedInChunksEqualsTheWholeStream) {
  std::vector<uint8_t> s = body(synth_stream("torus", 17, 9));
  const std::vector<uint8_t> b = synth_stream("ball", 33, 6);
  s.insert(s.end(), b.begin(), b.end());
  std::vector<std::vector<uint8_t>> cases = {s};
  std::mt19937 rng(11);
  for (int k = 0; k < 12; ++k) {  // damaged copies: flipped bytes, cut ends, a sync word in the rubble
    std::vector<uint8_t> d = s;
    for (int j = 0; j < 1 + k % 3; ++j) d[rng() % d.size()] ^= static_cast<uint8_t>(1 + rng() % 255);
    if (k % 4 == 1) d.resize(d.size() - rng() % 200);
    if (k % 4 == 2) d.insert(d.begin() + static_cast<std::ptrdiff_t>(rng() % d.size()), kSync, kSync + 4);
    cases.push_back(d);
  }
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::vector<std::string> whole = feed_in_chunks(cases[i], 1, cases[i].size());
    EXPECT_FALSE(whole.empty());
    for (size_t chunk : {size_t{1}, size_t{3}, size_t{13}, size_t{700}})
      EXPECT_EQ(feed_in_chunks(cases[i], static_cast<uint32_t>(i * 7 + chunk), chunk), whole) << "case " << i << " chunk " << chunk;
  }
}

TEST(StreamDecoder, FileReaderAndMemoryAgreeOnEverySequence) {
  std::vector<uint8_t> s = body(synth_stream("ball", 17, 5));
  const std::vector<uint8_t> b = body(synth_stream("torus", 33, 7));
  s.insert(s.end(), b.begin(), b.end());
  size_t last_frame = 0;  // the last frame packet, made corrupt
  for (size_t i = 0; i + 5 < s.size(); ++i)
    if (std::equal(kSync, kSync + 4, s.begin() + static_cast<std::ptrdiff_t>(i)) && s[i + 4] == 2) last_frame = i;
  s[last_frame + 20] ^= 0x40;
  const fs::path p = fs::temp_directory_path() / "gv_safety_two.gv";
  write_file_atomic(p.string(), s);
  Trace a, m;
  const DecodeReport ra = decode_file(p.string(), 0, {}, a);
  const DecodeReport rm = decode_bytes("mem", s.data(), s.size(), 0, {}, m);
  EXPECT_EQ(trace(ra, a), trace(rm, m));
  ASSERT_EQ(ra.sequences.size(), 2u);
  EXPECT_EQ(ra.sequences[0].header.n, 17);
  EXPECT_EQ(ra.sequences[1].header.n, 33);  // a smaller grid, then a larger one: both decode
  EXPECT_EQ(ra.sequences[0].decoded, 5u);
  EXPECT_EQ(ra.sequences[1].missing().size(), 1u);  // its last frame
  ASSERT_EQ(ra.errors.size(), 1u);
  EXPECT_EQ(ra.errors[0].offset, last_frame);
  EXPECT_EQ(ra.bytes, s.size());
  fs::remove(p);
}

// A header-only stream asking for the largest grid, patch grid and overlap the syntax allows.
std::vector<uint8_t> hostile_header(int n, int levels, int patches, int overlap) {
  SequenceParams sp;
  sp.n = n;
  sp.levels = levels;
  sp.patch_grid = patches;
  sp.overlap = overlap;
  std::vector<uint8_t> s;
  append_packet(s, PacketType::kSequence, write_sequence_payload(sp));
  return s;
}

SequenceHeader hostile_header_info(int n, int patches, int overlap) {
  SequenceHeader h{};
  h.n = n;
  h.patch_grid = patches;
  h.overlap = overlap;
  return h;
}

TEST(DecodeLimits, AHostileHeaderIsRefusedBeforeAnythingIsAllocated) {
  const std::vector<uint8_t> s = hostile_header(4097, 12, 16, 256);
  Trace t;
  const DecodeReport r = decode_bytes("hostile.gv", s.data(), s.size(), 0, {}, t);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].status, Status::kLimitExceeded);
  EXPECT_NE(r.errors[0].text.find("grid size 4097 exceeds the decoder's limit of 1025 (--max-grid)"), std::string::npos)
      << r.errors[0].text;
  EXPECT_TRUE(r.sequences.empty());
  // Within the grid limit, but the patch weights would take seconds: refused by the setup work.
  const std::vector<uint8_t> w = hostile_header(1025, 10, 16, 256);
  const DecodeReport rw = decode_bytes("w.gv", w.data(), w.size(), 0, {}, t);
  ASSERT_EQ(rw.errors.size(), 1u);
  EXPECT_NE(rw.errors[0].text.find("exceeds the decoder's limit of 16777216 (--max-setup)"), std::string::npos) << rw.errors[0].text;
  EXPECT_EQ(setup_work(hostile_header_info(257, 4, 64)), 16u * (65 + 128) * (65 + 128));
  DecodeLimits l;
  l.max_grid = 129;
  l.max_overlap = 8;
  const std::vector<uint8_t> o = hostile_header(65, 6, 4, 64);
  const DecodeReport r2 = decode_bytes("o.gv", o.data(), o.size(), 0, l, t);
  ASSERT_EQ(r2.errors.size(), 1u);
  EXPECT_NE(r2.errors[0].text.find("overlap 64 exceeds the decoder's limit of 8 (--max-overlap)"), std::string::npos);
}

TEST(DecodeLimits, AFrameCountPastTheLimitIsNotBelieved) {
  for (const uint32_t count : {5u, 0xFFFFFFFFu}) {
    SequenceParams sp;
    sp.n = 17;
    sp.levels = 4;
    sp.patch_grid = 1;
    sp.overlap = 0;
    sp.frame_count = count;
    std::vector<uint8_t> s;
    append_packet(s, PacketType::kSequence, write_sequence_payload(sp));
    Trace t;
    const DecodeReport r = decode_bytes("c.gv", s.data(), s.size(), 0, {}, t);
    ASSERT_EQ(r.sequences.size(), 1u);
    // Five frames promised and none sent: five missing. Four billion promised: not believed.
    EXPECT_EQ(r.sequences[0].missing().size(), count == 5 ? 5u : 0u);
  }
}

TEST(DecodeLimits, FramesAndSamplesStopDecoding) {
  const std::vector<uint8_t> s = synth_stream("ball", 17, 6);
  Trace t;
  DecodeLimits l;
  l.max_frames = 4;
  EXPECT_THROW(decode_bytes("s.gv", s.data(), s.size(), 0, l, t), std::runtime_error);
  DecodeLimits m;
  m.max_samples = 17 * 17 * 3 * 2;
  try {
    decode_bytes("s.gv", s.data(), s.size(), 0, m, t);
    FAIL() << "no limit";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("--max-samples"), std::string::npos);
  }
  DecodeLimits p;
  p.max_packet = 64;  // every frame packet is longer
  const DecodeReport r = decode_bytes("s.gv", s.data(), s.size(), 0, p, t);
  EXPECT_EQ(r.summary.frames, 0u);
  ASSERT_FALSE(r.errors.empty());
  EXPECT_NE(r.errors[0].text.find("--max-packet"), std::string::npos);
}

TEST(FramePattern, UserTextNeverReachesAFormatString) {
  EXPECT_EQ(FramePattern("f_%04d.obj").name(7), "f_0007.obj");
  EXPECT_EQ(FramePattern("f%d.ply").name(12), "f12.ply");
  EXPECT_EQ(FramePattern("100%%_%3d.obj").name(5), "100%_  5.obj");
  for (const char* bad : {"f%s.ply", "f%n.obj", "f%x.obj", "f%d_%d.obj", "f.obj", "f%.obj", "f%-4d.obj", "f%123d.obj", "f%ld.obj"})
    EXPECT_THROW(FramePattern{bad}, std::runtime_error) << bad;
}

TEST(Outputs, AnOutputThatIsAnInputIsRefused) {
  const fs::path d = fs::temp_directory_path() / "gv_safety_out";
  fs::remove_all(d);
  fs::create_directories(d / "in");
  write_file_atomic((d / "in" / "a.obj").string(), {'#'});
  const std::string in = (d / "in").string(), a = (d / "in" / "a.obj").string();
  EXPECT_THROW(check_output(a, {a}, true), std::runtime_error);                                   // the input itself
  EXPECT_THROW(check_output((d / "in" / "." / "a.obj").string(), {a}, true), std::runtime_error); // by another name
  EXPECT_THROW(check_output(a, {"x.obj"}, false), std::runtime_error);                            // exists
  EXPECT_NO_THROW(check_output(a, {"x.obj"}, true));                                               // asked to
  EXPECT_THROW(check_output(in, {"x.obj"}, true), std::runtime_error);                             // a folder
  EXPECT_THROW(check_output(d.string(), {a}, true), std::runtime_error);                          // holds the input
  EXPECT_NO_THROW(check_output((d / "new.gv").string(), {a}, false));
  fs::remove_all(d);
}

TEST(Outputs, StagedFilesAppearTogetherOrNotAtAll) {
  const fs::path d = fs::temp_directory_path() / "gv_safety_staged";
  fs::remove_all(d);
  {
    StagedFiles s;
    write_file_atomic(s.stage((d / "a.txt").string()), {'a'});
    write_file_atomic(s.stage((d / "b.txt").string()), {'b'});
    EXPECT_FALSE(fs::exists(d / "a.txt"));
  }  // not committed: nothing left, not even the staging folder
  ASSERT_TRUE(fs::exists(d));
  EXPECT_TRUE(fs::is_empty(d));
  write_file_atomic((d / "b.txt").string(), {'x'});
  {
    StagedFiles s;
    write_file_atomic(s.stage((d / "a.txt").string()), {'a'});
    write_file_atomic(s.stage((d / "b.txt").string()), {'b'});
    EXPECT_THROW(s.commit(false), std::runtime_error);  // b.txt exists: nothing moves
  }
  EXPECT_FALSE(fs::exists(d / "a.txt"));
  EXPECT_EQ(read_file((d / "b.txt").string()), std::vector<uint8_t>{'x'});
  {
    StagedFiles s;
    write_file_atomic(s.stage((d / "a.txt").string()), {'a'});
    write_file_atomic(s.stage((d / "b.txt").string()), {'b'});
    s.commit(true);
  }
  EXPECT_EQ(read_file((d / "b.txt").string()), std::vector<uint8_t>{'b'});
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 2);
  fs::remove_all(d);
}

}  // namespace
}  // namespace gv
