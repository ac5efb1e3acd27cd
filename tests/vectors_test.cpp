// Conformance vectors (tests/vectors): every stream decodes to the recorded frame MD5s, at full
// and reduced level of detail, and the lossless vector reproduces its synthetic source.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "host/encoder.hpp"
#include "host/io.hpp"
#include "host/synth.hpp"
#include "model/decoder.hpp"

namespace gv {
namespace {

namespace fs = std::filesystem;
const fs::path kDir = fs::path(GV_SOURCE_DIR) / "tests" / "vectors";

struct Out {
  std::string md5;
  std::map<uint32_t, Frame> frames;
  uint32_t errors = 0;
};

Out decode(const std::vector<uint8_t>& s, int lod) {
  SequenceHeader h;
  EXPECT_EQ(peek_sequence_header(s.data(), s.size(), &h), Status::kOk);
  std::vector<uint8_t> ws(Decoder::workspace_bytes(h, lod));
  Out o;
  StreamSink sink;
  sink.ctx = &o;
  sink.frame = [](void* p, const DecodedFrame& f) {
    Out& o = *static_cast<Out*>(p);
    const size_t area = static_cast<size_t>(f.n) * f.n;
    std::vector<uint8_t> b;
    Frame fr;
    fr.n = f.n;
    for (int c = 0; c < 3; ++c) {
      fr.c[c].assign(f.plane[c], f.plane[c] + area);
      for (size_t i = 0; i < area; ++i) {
        b.push_back(static_cast<uint8_t>(static_cast<uint16_t>(f.plane[c][i])));
        b.push_back(static_cast<uint8_t>(static_cast<uint16_t>(f.plane[c][i]) >> 8));
      }
    }
    o.frames[f.display] = fr;
    o.md5 += std::to_string(f.display) + " " + md5_hex(b.data(), b.size()) + "\n";
  };
  StreamSummary sum;
  decode_stream(s.data(), s.size(), lod, ws.data(), ws.size(), sink, &sum);
  o.errors = sum.errors;
  return o;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(Vectors, EveryStreamMatchesItsRecordedMd5s) {
  int streams = 0, lists = 0;
  for (const auto& e : fs::directory_iterator(kDir)) {
    if (e.path().extension() != ".gv") continue;
    ++streams;
    const std::vector<uint8_t> s = read_file(e.path().string());
    for (int lod = 0; lod <= 4; ++lod) {
      fs::path want = e.path();
      want.replace_extension(lod == 0 ? ".md5" : ".lod" + std::to_string(lod) + ".md5");
      if (!fs::exists(want)) continue;
      ++lists;
      const Out o = decode(s, lod);
      EXPECT_EQ(o.errors, 0u) << e.path();
      EXPECT_EQ(o.md5, slurp(want)) << e.path() << " lod " << lod;
    }
  }
  EXPECT_GE(streams, 5);
  EXPECT_GE(lists, 7);
}

TEST(Vectors, LosslessVectorReproducesItsSource) {
  const std::vector<uint8_t> s = read_file((kDir / "i_ball33_lossless_legall53.gv").string());
  const Out o = decode(s, 0);
  const GeometryVideo v = synth::ball(33, 3);
  const Quantizer q = Quantizer::fit(v, 16);
  ASSERT_EQ(o.frames.size(), 3u);
  for (auto& [t, f] : o.frames) {
    const Frame src = quantize(v.frames[t], q);
    for (int c = 0; c < 3; ++c)
      for (size_t i = 0; i < src.c[c].size(); ++i)
        ASSERT_LE(std::abs(src.c[c][i] - f.c[c][i]), 1) << "frame " << t << " (only stitch rounding may differ)";
  }
}

}  // namespace
}  // namespace gv
