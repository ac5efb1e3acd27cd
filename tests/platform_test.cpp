// The platform model (platform/): every conformance vector, at every level of detail with an MD5
// list, and a real cowheavy stream (65x65, and 257x257 on the external-memory device) decoded on
// the simulated devices, with the firmware and the software core producing the frames: every
// frame's MD5 is the model's (the vectors' recorded lists, cowheavy's from gv::decode_frames),
// the END reply comes, and the times are consistent (each frame done after it started; the run
// no shorter than its link's or its MCU's busy time). One SystemC simulation runs every device.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "host/encoder.hpp"
#include "host/export.hpp"
#include "host/io.hpp"
#include "host/mesh.hpp"
#include "host/prepare.hpp"
#include "platform/platform.hpp"

namespace gv {
namespace {

namespace fs = std::filesystem;

struct Case {
  std::string name;
  std::string want;  // "display md5" lines, decode order
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(Platform, DevicesDecodeEveryStreamWithTheModelsMd5s) {
  std::vector<std::pair<std::vector<uint8_t>, platform::Device>> jobs;
  std::vector<Case> cases;
  const fs::path vec = fs::path(GV_SOURCE_DIR) / "tests" / "vectors";
  for (const auto& e : fs::directory_iterator(vec)) {
    if (e.path().extension() != ".gv") continue;
    for (int lod = 0; lod <= 4; ++lod) {
      fs::path want = e.path();
      want.replace_extension(lod == 0 ? ".md5" : ".lod" + std::to_string(lod) + ".md5");
      if (!fs::exists(want)) continue;
      for (const char* dev : {"up5k", "ext257"}) {
        platform::Device d = platform::preset(dev);
        d.lod = lod;
        jobs.push_back({read_file(e.path().string()), d});
        cases.push_back({e.path().stem().string() + " lod " + std::to_string(lod) + " on " + dev, slurp(want)});
      }
    }
  }
  const fs::path cow = fs::path(GV_SOURCE_DIR) / ".." / "shared" / "data" / "cowheavy";
  if (fs::exists(cow)) {
    std::vector<std::string> files = frame_files(cow.string());
    files.resize(8);
    const MeshAnimation m = load_frames(files, "cowheavy");
    for (int n : {65, 257}) {
      PrepareOptions opt;
      opt.gim.n = n;
      EncodeConfig c;
      c.n = n;
      c.frames = c.gop = 8;
      c.bframes = 1;
      c.patches = 4;
      c.bpv = 4;
      c.vertices = 2904;
      const std::vector<uint8_t> s = encode_video(prepare(m, opt).video, c).stream;
      std::string want;
      for (const auto& [d, md5] : decode_frames("cowheavy", s).md5) want += std::to_string(d) + " " + md5 + "\n";
      jobs.push_back({s, platform::preset(n == 65 ? "up5k" : "ext257")});
      cases.push_back({"cowheavy " + std::to_string(n) + " on " + jobs.back().second.name, want});
    }
  } else {
    std::printf("platform: ../shared/data not present, cowheavy left out\n");
  }
  ASSERT_GE(cases.size(), 14u);
  const std::vector<platform::Result> r = platform::simulate(jobs);
  ASSERT_EQ(r.size(), cases.size());
  for (size_t k = 0; k < r.size(); ++k) {
    const platform::Result& x = r[k];
    std::string got;
    for (const platform::FrameTime& f : x.frames) got += std::to_string(f.display) + " " + f.md5 + "\n";
    EXPECT_TRUE(x.ended) << cases[k].name << ": no END reply";
    EXPECT_TRUE(x.errors.empty()) << cases[k].name << ": " << (x.errors.empty() ? "" : x.errors[0]);
    EXPECT_EQ(got, cases[k].want) << cases[k].name;
    for (const platform::FrameTime& f : x.frames) EXPECT_GT(f.done, f.start) << cases[k].name << " frame " << f.index;
    EXPECT_GE(x.seconds * 1.0001, x.link) << cases[k].name;
    EXPECT_GE(x.seconds * 1.0001, x.mcu) << cases[k].name;
    std::printf("platform %s: %zu frames in %.4f s (%.1f frames/s); busy: link %.4f, MCU %.4f, memory %.4f, core %.4f s\n",
                cases[k].name.c_str(), x.frames.size(), x.seconds, x.frames.size() / x.seconds, x.link, x.mcu, x.memory, x.core);
  }
}

}  // namespace
}  // namespace gv
