// Conformance vectors (tests/vectors): every stream decodes to the recorded frame MD5s, at full
// and reduced level of detail, with the model's kernels and with every fast-kernel table, and the
// lossless vector reproduces its synthetic source.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "fast/kernels.hpp"
#include "host/decode.hpp"
#include "host/encoder.hpp"
#include "host/export.hpp"
#include "host/io.hpp"
#include "host/synth.hpp"
#include "model/decoder.hpp"
#include "tests/vectors.hpp"

namespace gv {
namespace {

namespace fs = std::filesystem;
const fs::path kDir = test::kVectors;

struct Out {
  std::string md5;  // "display md5" lines, decode order: the format of the .md5 files
  std::map<uint32_t, Frame> frames;
  uint32_t errors = 0;
};

Out decode(const std::vector<uint8_t>& s, int lod, const Kernels* k = nullptr) {
  DecodeLimits l;
  l.kernels = k;
  StreamFrames d = decode_frames("vector", s, lod, nullptr, l);
  Out o;
  for (const auto& [disp, m] : d.md5) o.md5 += std::to_string(disp) + " " + m + "\n";
  o.frames = std::move(d.frames);
  o.errors = d.summary.errors;
  return o;
}


TEST(Vectors, EveryStreamMatchesItsRecordedMd5s) {
  int lists = 0;
  for (const test::Md5List& l : test::md5_lists()) {
    ++lists;
    const Out o = decode(read_file(l.stream.string()), l.lod);
    EXPECT_EQ(o.errors, 0u) << l.stream;
    EXPECT_EQ(o.md5, test::slurp(l.md5)) << l.stream << " lod " << l.lod;
  }
  EXPECT_GE(lists, 8);
}

// The original-connectivity vector (§17): its original vertices, frame by frame, as recorded in
// NAME.vmd5 ("display md5" over int64 Q4 positions), from the model's kernels and the fast ones,
// and with the faces and vertex count of the mesh it was made from.
TEST(Vectors, TheOriginalConnectivityVectorReturnsItsRecordedVertices) {
  int vectors = 0;
  for (const auto& e : fs::directory_iterator(kDir)) {
    if (e.path().extension() != ".vmd5") continue;
    ++vectors;
    fs::path gv = e.path();
    gv.replace_extension(".gv");
    const std::vector<uint8_t> s = read_file(gv.string());
    for (const Kernels* k : {&reference_kernels(), static_cast<const Kernels*>(nullptr)}) {
      struct V : FrameConsumer {
        std::string md5;
        uint32_t nv = 0;
        size_t faces = 0;
        void frame(const SequenceInfo&, const DecodedFrame&) override {}
        void mesh(const SequenceInfo&, const MeshHeader& h) override { nv = h.vertices; faces = h.faces.size(); }
        void vertices(const SequenceInfo&, const VertexFrame& v) override { md5 += std::to_string(v.display) + " " + vertices_md5(v) + "\n"; }
      } v;
      DecodeLimits l;
      l.kernels = k;
      const DecodeReport rep = decode_bytes(gv.string(), s.data(), s.size(), 0, l, v);
      EXPECT_TRUE(rep.clean()) << gv;
      EXPECT_EQ(v.md5, test::slurp(e.path())) << gv << (k ? " model kernels" : " fast kernels");
      const MeshAnimation m = synth::torus_mesh(40, 20, 6);  // what make_vectors coded
      EXPECT_EQ(v.nv, m.vertex_count());
      EXPECT_EQ(v.faces, m.faces.size());
    }
  }
  EXPECT_EQ(vectors, 1);
}

// The same lists from the model's own kernels, and from every fast-kernel build this CPU runs, on
// one thread and threaded: every frame word for word (the lists alone are checked above).
TEST(Vectors, EveryKernelTableDecodesEveryVectorAsTheModel) {
  std::vector<const Kernels*> tables;
  for (int v = 0; v < fast::variant_count(); ++v)
    if (fast::variant_usable(v)) {
      tables.push_back(&fast::kernels(v, false));
      tables.push_back(&fast::kernels(v, true));
    }
  int decodes = 0;
  for (const test::Md5List& l : test::md5_lists()) {
    const std::vector<uint8_t> s = read_file(l.stream.string());
    const Out m = decode(s, l.lod, &reference_kernels());
    EXPECT_EQ(m.md5, test::slurp(l.md5)) << l.stream << " lod " << l.lod << ": the model";
    for (const Kernels* k : tables) {
      const Out o = decode(s, l.lod, k);
      ++decodes;
      ASSERT_EQ(o.frames.size(), m.frames.size()) << l.stream << " " << k->name;
      for (const auto& [disp, f] : m.frames)
        for (int c = 0; c < kChannels; ++c)
          ASSERT_EQ(o.frames.at(disp).c[c], f.c[c]) << l.stream << " lod " << l.lod << " frame " << disp << " channel " << c
                                                    << ": " << k->name << (k->lanes > 1 ? " threaded" : "");
    }
  }
  EXPECT_GE(decodes, 7 * 2);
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
