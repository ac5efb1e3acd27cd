// The web player's decoder (web/decoder.hpp) built natively, against the model's own stream
// decoding (host decode_frames): fed in random chunks, restarted at I-frames at another level of
// detail, on damaged and truncated streams, and at its limits. The same source compiled to
// WebAssembly is checked in a browser by tests/web/web_test.mjs.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "host/export.hpp"
#include "host/gim.hpp"
#include "host/io.hpp"
#include "tests/cosim/seed.hpp"
#include "web/decoder.hpp"

namespace gv {
namespace {

namespace fs = std::filesystem;
const fs::path kDir = fs::path(GV_SOURCE_DIR) / "tests" / "vectors";

struct Decoded {
  std::vector<std::string> lines;  // "display md5" per frame, "error OFFSET" per error, decode order
  int frames = 0, errors = 0;
};

// Decodes through the C interface, appending the stream in chunks of 1..max_chunk bytes and
// calling gvw_next whenever it needs more, as the worker does.
Decoded run(GvwDecoder* d, const std::vector<uint8_t>& s, std::mt19937& rng, size_t max_chunk) {
  Decoded out;
  size_t fed = 0;
  for (;;) {
    const int32_t e = gvw_next(d);
    if (e == kGvwFrame) {
      const int m = gvw_frame_size(d);
      out.lines.push_back(std::to_string(gvw_frame_display(d)) + " " +
                          md5_hex(gvw_frame_samples(d), static_cast<size_t>(3) * m * m * sizeof(int16_t)));
      ++out.frames;
    } else if (e == kGvwError) {
      out.lines.push_back("error " + std::to_string(gvw_error_offset(d)));
      ++out.errors;
    } else if (e == kGvwEnd) {
      break;
    } else if (e == kGvwNeedMore) {
      if (fed == s.size()) {
        gvw_finish(d);
        continue;
      }
      const size_t n = std::min(s.size() - fed, std::uniform_int_distribution<size_t>(1, max_chunk)(rng));
      uint8_t* p = gvw_reserve(d, static_cast<uint32_t>(n));
      EXPECT_NE(p, nullptr) << gvw_last_error(d);
      if (!p) break;
      std::copy(s.begin() + static_cast<std::ptrdiff_t>(fed), s.begin() + static_cast<std::ptrdiff_t>(fed + n), p);
      gvw_commit(d, static_cast<uint32_t>(n));
      fed += n;
    }
  }
  return out;
}

// The model's decoding of the same bytes, in the same form.
Decoded model(const std::vector<uint8_t>& s, int lod) {
  const StreamFrames f = decode_frames("stream", s, lod);
  Decoded out;
  out.errors = static_cast<int>(f.errors.size());
  for (const auto& [disp, m] : f.md5) out.lines.push_back(std::to_string(disp) + " " + m);
  out.frames = static_cast<int>(f.md5.size());
  return out;
}

std::vector<std::string> frames_only(const Decoded& d) {
  std::vector<std::string> v;
  for (const std::string& l : d.lines)
    if (l.rfind("error", 0) != 0) v.push_back(l);
  return v;
}

TEST(WebDecoder, EveryVectorAtEveryLevelInRandomChunks) {
  GV_SEEDED(seed, 9100);
  std::mt19937 rng(seed);
  int runs = 0;
  for (const auto& e : fs::directory_iterator(kDir)) {
    if (e.path().extension() != ".gv") continue;
    const std::vector<uint8_t> s = read_file(e.path().string());
    SequenceHeader h;
    ASSERT_EQ(peek_sequence_header(s.data(), s.size(), &h), Status::kOk);
    for (int lod = 0; lod <= h.levels; ++lod) {
      GvwDecoder* d = gvw_create(lod, 1u << 24, 1025);
      const Decoded got = run(d, s, rng, 1 + rng() % 700);
      gvw_destroy(d);
      const Decoded want = model(s, lod);
      EXPECT_EQ(got.errors, 0) << e.path() << " lod " << lod;
      EXPECT_EQ(frames_only(got), want.lines) << e.path() << " lod " << lod;
      ++runs;
    }
  }
  EXPECT_GE(runs, 20);
}

TEST(WebDecoder, SeekRestartsAtTheLastIFrameAtTheNewLevel) {
  const std::vector<uint8_t> s = read_file((kDir / "gop_ball65_global_dd137.gv").string());
  std::mt19937 rng(1);
  GvwDecoder* d = gvw_create(0, 1u << 24, 1025);
  const Decoded full = run(d, s, rng, 500);
  ASSERT_EQ(frames_only(full), model(s, 0).lines);
  // Display 8 lies in the second GOP, whose I-frame is display 6; decoding resumes there at lod 2.
  EXPECT_EQ(gvw_seek(d, 2, 8), 6);
  const Decoded at2 = run(d, s, rng, 500);
  const std::vector<std::string> lod2 = model(s, 2).lines;
  EXPECT_EQ(frames_only(at2), std::vector<std::string>(lod2.begin() + 6, lod2.end()));
  EXPECT_EQ(gvw_seq_lod(d), 2);
  // Before the second GOP: from the first I-frame, display 0, at lod 0 again.
  EXPECT_EQ(gvw_seek(d, 0, 5), 0);
  EXPECT_EQ(frames_only(run(d, s, rng, 500)), model(s, 0).lines);
  gvw_destroy(d);
}

TEST(WebDecoder, DamagedAndTruncatedStreamsDecodeAsTheModelDoes) {
  GV_SEEDED(seed, 9200);
  std::mt19937 rng(seed);
  const std::vector<uint8_t> clean = read_file((kDir / "gop_ball65_global_dd137.gv").string());
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<uint8_t> s = clean;
    const size_t at = rng() % s.size();
    s[at] ^= static_cast<uint8_t>(1 + rng() % 255);
    if (trial % 4 == 3) s.resize(at);  // and cut there
    SCOPED_TRACE("byte " + std::to_string(at) + (trial % 4 == 3 ? " flipped and cut" : " flipped"));
    Decoded want;
    try {
      want = model(s, 0);
    } catch (const std::exception&) {
      continue;  // the header itself is damaged: gv decode refuses the file
    }
    GvwDecoder* d = gvw_create(0, 1u << 24, 1025);
    const Decoded got = run(d, s, rng, 300);
    gvw_destroy(d);
    EXPECT_EQ(frames_only(got), want.lines);
    EXPECT_EQ(got.errors, want.errors);
  }
}

TEST(WebDecoder, LimitsAreRefusedWithAReason) {
  const std::vector<uint8_t> s = read_file((kDir / "gop_ball65_global_dd137.gv").string());
  // A grid beyond the player's: the header is refused, every frame after it reported.
  GvwDecoder* d = gvw_create(0, 1u << 24, 33);
  std::mt19937 rng(2);
  int32_t e;
  uint8_t* p = gvw_reserve(d, static_cast<uint32_t>(s.size()));
  ASSERT_NE(p, nullptr);
  std::copy(s.begin(), s.end(), p);
  gvw_commit(d, static_cast<uint32_t>(s.size()));
  gvw_finish(d);
  ASSERT_EQ(e = gvw_next(d), kGvwError);
  EXPECT_EQ(std::string(gvw_error_text(d)).find("grid 65 beyond this player's 33") != std::string::npos, true)
      << gvw_error_text(d);
  while ((e = gvw_next(d)) != kGvwEnd) EXPECT_NE(e, kGvwFrame);
  gvw_destroy(d);
  // A stream beyond max_bytes: reserve refuses, nothing is allocated.
  d = gvw_create(0, 1000, 1025);
  EXPECT_NE(gvw_reserve(d, 1000), nullptr);
  gvw_commit(d, 1000);
  EXPECT_EQ(gvw_reserve(d, 1), nullptr);
  EXPECT_NE(std::string(gvw_last_error(d)).find("limit of 1000 bytes"), std::string::npos);
  gvw_destroy(d);
  EXPECT_EQ(gvw_create(-1, 1000, 1025), nullptr);
  EXPECT_EQ(gvw_create(0, 1000, 2), nullptr);
}

TEST(WebDecoder, GridIndexIsTheTriangulationOfSection14) {
  GvwDecoder* d = gvw_create(0, 1000, 65);
  for (int m : {2, 3, 17, 65}) {
    const uint32_t* p = gvw_grid_index(d, m);
    ASSERT_NE(p, nullptr);
    const std::vector<Tri> want = grid_triangles(m);  // host's, as the exporters write it
    for (size_t k = 0; k < want.size(); ++k)
      for (int j = 0; j < 3; ++j) ASSERT_EQ(p[3 * k + j], static_cast<uint32_t>(want[k][j])) << "m " << m << " triangle " << k;
  }
  // 3 x 3 by hand from §14's words: quads (0,0) and (1,1) split along (r,c)-(r+1,c+1), the
  // top-right (0,1) and bottom-left (1,0) along the other diagonal.
  const uint32_t* p3 = gvw_grid_index(d, 3);
  const std::vector<uint32_t> by_hand = {0, 4, 1, 0, 3, 4, 1, 4, 2, 2, 4, 5, 3, 6, 4, 4, 6, 7, 4, 8, 5, 4, 7, 8};
  EXPECT_EQ(std::vector<uint32_t>(p3, p3 + by_hand.size()), by_hand);
  EXPECT_EQ(gvw_grid_index(d, 1), nullptr);
  EXPECT_EQ(gvw_grid_index(d, 66), nullptr);
  gvw_destroy(d);
}

}  // namespace
}  // namespace gv
