// The platform model (platform/): every conformance vector, at every level of detail with an MD5
// list, and a real cowheavy stream (65x65, and 257x257 on the external-memory device) decoded on
// the simulated devices, with the firmware and the software core producing the frames: every
// frame's MD5 is the model's (the vectors' recorded lists, cowheavy's from gv::decode_frames),
// the END reply comes, and the times are consistent (each frame done after it started; the run
// no shorter than its link's or its MCU's busy time). The external-memory device also runs each
// vector on the verilated fast core instead of its timed model: the same MD5s, and the timed
// model's clocks within 5% of the RTL's. One SystemC simulation runs every device.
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
  // The verilated fast core in place of its timed model, on the vectors at lod 0: the same
  // frames, and the timed model's clocks within 5% of the RTL's per stream and frame type.
  std::vector<std::pair<size_t, size_t>> pairs;  // (timed job, rtl job)
  const size_t timed_jobs = jobs.size();
  for (size_t k = 0; k < timed_jobs; ++k)
    if (jobs[k].second.name == "ext257" && jobs[k].second.lod == 0 &&
        !(GV_SANITIZED && cases[k].name.rfind("cowheavy", 0) == 0)) {  // 257x257 on the RTL: Release only
      platform::Device d = jobs[k].second;
      d.rtl = true;
      jobs.push_back({jobs[k].first, d});
      cases.push_back({cases[k].name + " (verilated core)", cases[k].want});
      pairs.push_back({k, jobs.size() - 1});
    }
  ASSERT_GE(pairs.size(), 5u);  // every vector with a lod-0 list (and cowheavy where ../shared is)
  ASSERT_GE(cases.size(), 19u);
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
  for (const auto& [t, v] : pairs) {
    ASSERT_EQ(r[t].frames.size(), r[v].frames.size()) << cases[v].name;
    for (const char type : {'I', 'P', 'B'}) {
      uint64_t timed = 0, rtl = 0;
      for (size_t i = 0; i < r[t].frames.size(); ++i)
        if (r[t].frames[i].type == type) {
          timed += r[t].frames[i].core_clocks;
          rtl += r[v].frames[i].core_clocks;
        }
      if (!rtl) continue;
      const double ratio = static_cast<double>(timed) / static_cast<double>(rtl);
      std::printf("platform %s %c frames: timed model %.3f of the verilated core's clocks\n", cases[t].name.c_str(), type, ratio);
      EXPECT_NEAR(ratio, 1.0, 0.05) << cases[t].name << " " << type;
    }
  }
}

}  // namespace
}  // namespace gv
