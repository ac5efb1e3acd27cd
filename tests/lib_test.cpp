// The public interface of libgv (lib/gv/gv.hpp) as a program outside gv sees it: only that
// header is included. Every conformance vector decodes to its recorded digests at each level
// of detail recorded, from a file and from memory; damage is reported and recovered from; the
// limits refuse before allocating; a torus animation encodes, decodes and evaluates; bad input
// throws gv::Error naming what is wrong. Runs in both builds (the second under ASan and UBSan).
#include <gv/gv.hpp>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>

#include "tests/vectors.hpp"

namespace {

std::vector<uint8_t> bytes_of(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::string md5_lines(gv::Reader& r) {
  std::string s;
  for (gv::VideoFrame f; r.next(f);) s += std::to_string(f.display) + " " + f.md5() + "\n";
  return s;
}

// A closed genus-1 mesh that breathes over `frames` frames.
gv::Animation torus(int frames) {
  const int ring = 16, tube = 8;
  gv::Animation a;
  for (int i = 0; i < ring; ++i)
    for (int j = 0; j < tube; ++j) {
      const int p = i * tube + j, q = ((i + 1) % ring) * tube + j, r = ((i + 1) % ring) * tube + (j + 1) % tube,
                s = i * tube + (j + 1) % tube;
      a.faces.push_back({p, q, r});
      a.faces.push_back({p, r, s});
    }
  for (int f = 0; f < frames; ++f) {
    std::vector<std::array<double, 3>> v;
    const double rr = 0.3 + 0.05 * std::sin(f);
    for (int i = 0; i < ring; ++i)
      for (int j = 0; j < tube; ++j) {
        const double u = 2 * M_PI * i / ring, w = 2 * M_PI * j / tube;
        v.push_back({(1 + rr * std::cos(w)) * std::cos(u), (1 + rr * std::cos(w)) * std::sin(u), rr * std::sin(w) * (1 + 0.1 * f)});
      }
    a.frames.push_back(v);
  }
  return a;
}

TEST(Lib, EveryVectorDecodesToItsDigestsFromAFileAndFromMemory) {
  int checked = 0, digests = 0;
  for (const auto& e : std::filesystem::directory_iterator(gv::test::kVectors)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    digests += e.path().extension() == ".md5";
    static const std::regex digest(R"((.*?)(?:\.lod(\d+))?\.md5)");
    if (!std::regex_match(name, m, digest)) continue;
    const auto stream = gv::test::kVectors / (m[1].str() + ".gv");
    const int lod = m[2].matched ? std::stoi(m[2].str()) : 0;
    const std::string want = gv::test::slurp(e.path());
    gv::Reader file = gv::Reader::open(stream.string(), lod);
    EXPECT_EQ(md5_lines(file), want) << name;
    EXPECT_TRUE(file.damage().empty()) << name;
    EXPECT_EQ(file.bytes(), std::filesystem::file_size(stream)) << name;
    gv::Reader mem = gv::Reader::from_bytes(bytes_of(stream), lod);
    EXPECT_EQ(md5_lines(mem), want) << name;
    ASSERT_FALSE(mem.sequences().empty());
    EXPECT_EQ(mem.sequences()[0].decoded_grid, (mem.sequences()[0].grid - 1) / (1 << lod) + 1) << name;
    EXPECT_TRUE(mem.missing(0).empty()) << name;
    ++checked;
  }
  EXPECT_EQ(checked, digests);
  EXPECT_GE(checked, 7);
}

TEST(Lib, PositionsAreTheHeadersDequantization) {
  gv::Reader r = gv::Reader::open((gv::test::kVectors / "gop_ball65_global_dd137.gv").string());
  gv::VideoFrame f;
  ASSERT_TRUE(r.next(f));
  const gv::Sequence& h = r.sequences()[0];
  const std::vector<float> p = f.positions();
  const size_t area = static_cast<size_t>(f.n) * f.n;
  ASSERT_EQ(p.size(), 3 * area);
  for (size_t i = 0; i < area; i += 97)
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(p[3 * i + c], static_cast<float>(std::ldexp(h.origin[c] + static_cast<double>(f.samples[c * area + i]) * h.step[c], -h.exponent)));
}

TEST(Lib, DecodeIsDisplayOrderAndRefusesDamage) {
  const auto path = gv::test::kVectors / "gop_ball65_global_dd137.gv";
  const std::vector<gv::VideoFrame> v = gv::decode(path.string());
  ASSERT_EQ(v.size(), 12u);
  for (size_t k = 0; k < v.size(); ++k) EXPECT_EQ(v[k].display, k);
  std::vector<uint8_t> b = bytes_of(path);
  b[b.size() / 2] ^= 0xFF;
  gv::Reader r = gv::Reader::from_bytes(b, 0, {}, "bad.gv");
  const std::string got = md5_lines(r);
  ASSERT_FALSE(r.damage().empty());
  EXPECT_FALSE(r.missing(0).empty());
  EXPECT_FALSE(got.empty());  // it recovers at the next I-frame
  const auto bad = std::filesystem::temp_directory_path() / "gv_lib_test_bad.gv";
  std::ofstream(bad, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  EXPECT_THROW(gv::decode(bad.string()), gv::Error);
  std::filesystem::remove(bad);
}

TEST(Lib, LimitsRefuseAndErrorsNameTheFile) {
  gv::Limits l;
  l.max_grid = 33;
  try {
    gv::Reader r = gv::Reader::open((gv::test::kVectors / "gop_ball65_global_dd137.gv").string(), 0, l);
    gv::VideoFrame f;
    EXPECT_FALSE(r.next(f));
    ASSERT_FALSE(r.damage().empty());
    EXPECT_NE(r.damage()[0].message.find("grid size 65 exceeds the decoder's limit of 33"), std::string::npos) << r.damage()[0].message;
  } catch (const gv::Error& e) {
    ADD_FAILURE() << e.what();
  }
  try {
    gv::Reader::open("/nonexistent/x.gv");
    ADD_FAILURE() << "opened a file that does not exist";
  } catch (const gv::Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.gv: cannot open"), std::string::npos) << e.what();
  }
  EXPECT_THROW(gv::Reader::open((gv::test::kVectors / "gop_ball65_global_dd137.gv").string(), 9), gv::Error);
}

TEST(Lib, EncodesDecodesAndEvaluatesAnAnimation) {
  const gv::Animation a = torus(4);
  gv::EncodeOptions o;
  o.size = 17;
  o.bpv = 16;
  o.gop = 4;
  const std::vector<uint8_t> s = gv::encode(a, o);
  gv::Reader r = gv::Reader::from_bytes(s);
  int frames = 0;
  for (gv::VideoFrame f; r.next(f);) ++frames;
  EXPECT_EQ(frames, 4);
  EXPECT_EQ(r.sequences()[0].grid, 17);
  const gv::Evaluation e = gv::evaluate(a, s, 2000);
  ASSERT_EQ(e.frames.size(), 4u);
  EXPECT_GT(e.mean_l2_e4, 0);
  EXPECT_LT(e.mean_l2_e4, 200);
  EXPECT_DOUBLE_EQ(e.bpvf, 8.0 * s.size() / (128 * 4));
}

TEST(Lib, BadAnimationsThrowNamingTheElement) {
  gv::Animation a = torus(2);
  a.faces[5][1] = 1000;
  try {
    gv::encode(a);
    ADD_FAILURE() << "encoded a face naming a missing vertex";
  } catch (const gv::Error& e) {
    EXPECT_NE(std::string(e.what()).find("face 5 names vertex 1000"), std::string::npos) << e.what();
  }
  gv::EncodeOptions o;
  o.filter = "haar";
  EXPECT_THROW(gv::encode(torus(2), o), gv::Error);
  o = gv::EncodeOptions{};
  o.allocate = "even";
  try {
    gv::encode(torus(2), o);
    ADD_FAILURE() << "encoded with an allocation that does not exist";
  } catch (const gv::Error& e) {
    EXPECT_NE(std::string(e.what()).find("allocate 'even'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(gv::read_animation("/nonexistent/frames"), gv::Error);
}

}  // namespace
