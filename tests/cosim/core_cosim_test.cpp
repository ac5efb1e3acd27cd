// Co-simulation of the decoder core (rtl/gv_core.sv) under Verilator, driven by the firmware
// (firmware/core_driver.cpp) over a memory model (rtl/sim/core_sim.cpp), in lockstep with the
// model: every frame of the conformance vectors, of encoded synthetic sequences at 65², 129² and
// 257² and of a real cowheavy sequence must equal the model's sample for sample (and so match the
// recorded frame MD5s), with and without memory stalls. Cycles per frame are checked against
// the kernels' ideal; bad register writes and a malformed member list are refused cleanly.
// Built for both configurations (tests/CMakeLists.txt): the fast core, and with GV_LOWAREA the
// low-area one (grids up to 65, up to 16 patches, serial affine and blend), whose budget is a
// frame rate: 30 frames/s at 24 MHz.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "tests/cosim/seed.hpp"
#include "host/encoder.hpp"
#include "host/export.hpp"
#include "host/mesh.hpp"
#include "host/prepare.hpp"
#include "host/synth.hpp"
#include "firmware/core_timing.hpp"
#include "rtl/sim/core_sim.hpp"
#include "rtl/sim/stimulus.hpp"
#include "tests/vectors.hpp"

namespace gv {
namespace {

namespace fs = std::filesystem;
#ifdef GV_LOWAREA
constexpr bool kLowArea = true;
#else
constexpr bool kLowArea = false;
#endif
// The low-area core's frame budget: 24 MHz / 30 frames/s.
constexpr uint64_t kLowAreaFrameClocks = 24'000'000 / 30;
using test::kVectors;
using test::slurp;

std::string md5_text(const sim::Lockstep& r) {
  std::string s;
  for (const auto& [d, m] : r.md5) s += std::to_string(d) + " " + m + "\n";
  return s;
}

// Cycles against the ideal, per frame type, and the simulation speed.
double report(const char* what, const sim::Lockstep& r) {
  const sim::CycleSummary c = sim::summarize(r);
  std::printf("core%s %s: %zu frames, %s; all %.3fx the ideal; Verilator %.2f M cycles/s\n", kLowArea ? " low-area" : "",
              what, r.frames.size(), sim::describe(c).c_str(), c.ratio(), r.sim_cycles / r.sim_seconds / 1e6);
  if (kLowArea) {
    uint64_t slowest = 0;
    for (const sim::FrameStats& f : r.frames) slowest = std::max<uint64_t>(slowest, f.cycles.total);
    if (slowest) std::printf("  slowest frame %llu clocks: %.1f frames/s at 24 MHz\n", static_cast<unsigned long long>(slowest), 24e6 / static_cast<double>(slowest));
  }
  return c.ratio();
}

void expect_clean(const sim::Lockstep& r, const std::string& what) {
  EXPECT_EQ(r.error, "") << what;
  EXPECT_EQ(r.mismatch, "") << what;
}

TEST(CoreCosim, ConformanceVectorsMatchTheirMd5s) {
  int lists = 0;
  for (const test::Md5List& l : test::md5_lists()) {
    ++lists;
    const sim::Lockstep r = sim::run_lockstep(read_file(l.stream.string()), l.lod);
    const std::string name = l.stream.filename().string() + " lod " + std::to_string(l.lod);
    expect_clean(r, name);
    EXPECT_EQ(md5_text(r), slurp(l.md5)) << name;
    report(name.c_str(), r);
  }
  EXPECT_GE(lists, 7);
}

// The fast core takes either plan: channel by channel (OPS.ONE_CHAN and PRED_ONLY, in the
// low-area core the only one) decodes the conformance vectors to the same frames, with every
// stage compared as in the frame plan. (The low-area core runs the channel plan in every test.)
TEST(CoreCosim, ChannelPlanMatchesTheModel) {
  if (kLowArea) GTEST_SKIP() << "the low-area core takes nothing but the channel plan (CAPS.CHAN_ONLY)";
  int lists = 0;
  for (const test::Md5List& l : test::md5_lists()) {
    if (l.lod != 0) continue;
    ++lists;
    const sim::Lockstep r = sim::run_lockstep(read_file(l.stream.string()), l.lod, {}, nullptr, fw::CorePlan::kChannel);
    const std::string name = l.stream.filename().string() + " by channel";
    expect_clean(r, name);
    EXPECT_EQ(md5_text(r), slurp(l.md5)) << name;
    for (const sim::FrameStats& f : r.frames) {  // a START per channel, and one more per prediction pass
      EXPECT_TRUE(f.starts.size() == 3 || (f.type != FrameType::kI && f.starts.size() == 6)) << name;
      if (f.type == FrameType::kB) EXPECT_EQ(f.starts.size(), 6u) << name;
    }
    report(name.c_str(), r);
  }
  EXPECT_GE(lists, 5);
}

TEST(CoreCosim, MemoryStallsAndLatencyChangeNothing) {
  const struct {
    const char* vector;
    sim::MemoryOptions opt;
  } cases[] = {
      {"b_tube33_localblend_dd97", {9, 0.6, 0.5, 11}},
      {"p_torus33_local_dd137", {1, 0.8, 0.3, 12}},
      {"gop_ball65_global_dd137", {2, 0.3, 0.9, 13}},
  };
  GV_SEEDED(seed, 0);
  for (auto c : cases) {
    c.opt.seed += seed;
    const fs::path p = kVectors / (std::string(c.vector) + ".gv");
    const sim::Lockstep r = sim::run_lockstep(read_file(p.string()), 0, c.opt);
    expect_clean(r, c.vector);
    EXPECT_EQ(md5_text(r), slurp(kVectors / (std::string(c.vector) + ".md5"))) << c.vector;
    char what[128];
    std::snprintf(what, sizeof what, "%s latency %d ready %.1f/%.1f", c.vector, c.opt.latency, c.opt.read_ready,
                  c.opt.write_ready);
    report(what, r);
  }
}

// Streams no encoder makes (rtl/sim/stimulus.hpp): random coefficients up to the datapath
// range, so the idwt clamps, the reconstruction and the predictions saturate at both bounds and
// stitch averages extreme values; every filter, two sizes, with memory stalls. The model decodes
// each without an event (the streams are valid), and the core matches it frame by frame.
TEST(CoreCosim, StressStreamsReachTheClampsAndSaturations) {
  GV_SEEDED(seed, 100);
  int k = 0;
  for (const Filter f : {Filter::kLeGall53, Filter::kDD97, Filter::kDD137})
    for (const int n : {33, 65}) {
      const uint32_t s = seed + static_cast<uint32_t>(k++);
      const std::vector<uint8_t> stream = sim::stress_stream(n, f, s);
      const sim::MemoryOptions opt{1 + static_cast<int>(s % 7), 0.7, 0.8, s};
      const sim::Lockstep r = sim::run_lockstep(stream, 0, opt);
      const std::string name = "stress n=" + std::to_string(n) + " filter " + std::to_string(static_cast<int>(f)) +
                               " stream seed " + std::to_string(s);
      expect_clean(r, name);
      EXPECT_TRUE(r.events.empty()) << name << ": " << (r.events.empty() ? "" : r.events[0]);
      EXPECT_EQ(r.frames.size(), 7u) << name;
    }
}

// I, P and B frames of the synthetic ball with local transforms and blends: the fast core's
// cycles per frame stay within 1.25x the kernels' ideal at every grid size; the low-area core's
// (65² only) within the clocks of 30 frames/s at 24 MHz for every frame type.
void expect_frame_budget(const sim::Lockstep& r, const std::string& name) {
  for (size_t k = 0; k < r.frames.size(); ++k) {
    const sim::FrameStats& f = r.frames[k];
    EXPECT_LE(f.cycles.total, kLowAreaFrameClocks)
        << name << ": frame " << k << " (" << "IPB"[static_cast<int>(f.type)] << ") takes " << f.cycles.total << " clocks";
  }
}

// The synthetic ball of the cycle checks: 5 frames, I P B, local transforms and blends, 16 patches.
EncodeConfig ball_config(int n) {
  EncodeConfig c;
  c.n = n;
  c.frames = 5;
  c.gop = 5;
  c.bframes = 1;
  c.patches = 4;
  c.bpv = 4;
  return c;
}

TEST(CoreCosim, CyclesPerFrameWithinBudgetAt65And129And257) {
  for (int n : {65, 129, 257}) {
    if (kLowArea && n > 129) continue;
    const EncodeConfig c = ball_config(n);
    const EncodeResult e = encode_video(synth::ball(n, c.frames), c);
    // The low-area core's budget is measured on the board's memory: a read's data two clocks
    // after it is taken (rtl/spram_ctrl.sv registers the access, the SPRAM answers the clock
    // after), the ports always ready; the fast core's at the memory model's default latency.
    sim::MemoryOptions mo;
    if (kLowArea) mo.latency = 2;
    const sim::Lockstep r = sim::run_lockstep(e.stream, 0, mo);
    const std::string name = "ball " + std::to_string(n) + "x" + std::to_string(n);
    if (kLowArea && n > 65) {  // beyond CAPS.MAX_GRID: the firmware refuses the sequence
      EXPECT_TRUE(r.frames.empty()) << name;
      EXPECT_NE(r.error.find(status_text(Status::kLimitExceeded)), std::string::npos) << name << ": " << r.error;
      continue;
    }
    expect_clean(r, name);
    ASSERT_EQ(r.frames.size(), 5u);
    for (const auto& [d, m] : r.md5) EXPECT_EQ(m, frame_md5(e.recon.at(d))) << name << " display " << d;
    const double ratio = report(name.c_str(), r);
    if (kLowArea) expect_frame_budget(r, name);
    else EXPECT_LE(ratio, 1.25) << name;
  }
}

TEST(CoreCosim, RealCowheavySequence) {
  const fs::path d = fs::path(GV_SOURCE_DIR) / ".." / "shared" / "data" / "cowheavy";
  if (!fs::exists(d)) GTEST_SKIP() << "../shared/data not present (a fresh clone has no shared data)";
  std::vector<std::string> files = frame_files(d.string());
  files.resize(6);
  PrepareOptions opt;
  opt.gim.n = 65;
  const Prepared p = prepare(load_frames(files, "cowheavy"), opt);
  EncodeConfig c;
  c.n = 65;
  c.frames = 6;
  c.gop = 6;
  c.bframes = 1;
  c.patches = 4;
  c.bpv = 4;
  c.vertices = 2904;
  const EncodeResult e = encode_video(p.video, c);
  const sim::Lockstep r = sim::run_lockstep(e.stream, 0, {3, 0.9, 0.9, 5});
  expect_clean(r, "cowheavy");
  ASSERT_EQ(r.frames.size(), 6u);
  for (const auto& [disp, m] : r.md5) EXPECT_EQ(m, frame_md5(e.recon.at(disp))) << "cowheavy display " << disp;
  report("cowheavy 65x65", r);
  if (kLowArea) expect_frame_budget(r, "cowheavy 65x65");
}

// The register map refuses what it cannot run: each rule sets its ERROR bit, the core stays
// idle, and a malformed member list aborts the frame without hanging.
TEST(CoreCosim, BadRegisterWritesAreRefused) {
  sim::CoreSim s(1 << 16);
  EXPECT_EQ(s.read_reg(fw::kId), fw::kCoreId);
  namespace f = fw::field;
  // CAPS reports the parameters the core was verilated with (rtl/CMakeLists.txt).
  const uint32_t caps = s.read_reg(fw::kCaps);
  const uint32_t addr_bits = f::kCapsAddrBits.get(caps);
  EXPECT_EQ(addr_bits, kLowArea ? 17u : 32u);
  EXPECT_EQ(f::kCapsPatchBits.get(caps), kLowArea ? 4u : 8u);
  EXPECT_EQ(f::kCapsSerial.get(caps), kLowArea ? 1u : 0u);
  const bool readable = f::kCapsCfgReadable.get(caps);  // the low-area core has no configuration read mux
  EXPECT_EQ(readable, !kLowArea);
  EXPECT_EQ(f::kCapsMaxGrid.get(caps), kLowArea ? 65u : fw::kMaxGridDefault);
  EXPECT_EQ(f::kCapsBeat.get(caps), kLowArea ? 0u : 2u);  // 16-bit beats (the SPRAM) or 64-bit
  EXPECT_EQ(f::kCapsChanOnly.get(caps), kLowArea ? 1u : 0u);  // a channel a START
  const uint32_t one = static_cast<uint32_t>(f::kOpsOneChan.put(kLowArea));  // channel 0 on the low-area core
  auto program = [&](uint32_t grid) {
    s.write_reg(fw::kGrid, grid);
    s.write_reg(fw::kOps, one);
    s.write_reg(fw::kPlane, 2048);
    s.write_reg(fw::kCplane, 4096);
    s.write_reg(fw::kCoef, 0x100);
    s.write_reg(fw::kRec, 0x4000);
    s.write_reg(fw::kStitchList, 0x8000);
    s.write_reg(fw::kStitchCount, 0);
  };
  auto grid = [&](uint32_t m, uint32_t levels, uint32_t filter, uint32_t depth) {
    return static_cast<uint32_t>(f::kGridM.put(m) | f::kGridLevels.put(levels) | f::kGridFilter.put(filter) |
                                 f::kGridBitDepth.put(depth));
  };
  const uint32_t good = grid(17, 3, 2, 16);
  struct Bad {
    uint32_t reg, value, bit;
  };
  std::vector<Bad> bad = {
      {fw::kGrid, grid(18, 3, 0, 16), fw::kErrGrid},  // 18 - 1 is not a multiple of 2^3
      {fw::kGrid, grid(17, 5, 0, 16), fw::kErrGrid},  // (17-1) >> 5 == 0
      {fw::kGrid, grid(17, 3, 3, 16), fw::kErrFormat},
      {fw::kGrid, grid(17, 3, 0, 17), fw::kErrFormat},
      {fw::kGrid, good | (1u << 13), fw::kErrGrid},  // a bit between the fields
      {fw::kCoef, 0x104, fw::kErrAlign},
      {fw::kPlane, 96, fw::kErrStride},
      {fw::kStitchCount, 1u << fw::kStitchCountBits, fw::kErrCount},
      {fw::kStitchCount, 17 * 17 + 1, fw::kErrCount},  // more members than samples
      {fw::kOps, static_cast<uint32_t>(f::kOpsOneChan.put(1) | f::kOpsChan.put(3)), fw::kErrFormat},  // no channel 3
      {fw::kOps, static_cast<uint32_t>(one | f::kOpsPredOnly.put(1)), fw::kErrFormat},  // nothing to predict
  };
  if (kLowArea) bad.push_back({fw::kOps, 0, fw::kErrFormat});  // three channels on a CHAN_ONLY core
  if (addr_bits < 32) {  // an address beyond the core's memory, a stride beyond it
    bad.push_back({fw::kCoef, 0x100 | (1u << addr_bits), fw::kErrRange});
    bad.push_back({fw::kPlane, 2048 | (1u << 31), fw::kErrRange});
  }
  for (const Bad& b : bad) {
    program(good);
    s.write_reg(b.reg, b.value);
    s.write_reg(fw::kCtrl, 1);
    for (int i = 0; i < 4; ++i) s.tick();
    EXPECT_EQ(f::kStatusBusy.get(s.read_reg(fw::kStatus)), 0u) << "reg " << b.reg;
    EXPECT_EQ(s.read_reg(fw::kError), b.bit) << "reg 0x" << std::hex << b.reg << " = 0x" << b.value;
    if (b.bit == fw::kErrRange && readable) {  // the bits beyond the memory are not stored
      EXPECT_EQ(s.read_reg(b.reg), b.value & ((1u << addr_bits) - 1)) << "reg 0x" << std::hex << b.reg;
    }
  }
  // A good configuration runs; writes while it runs are refused and flagged.
  program(good);
  // Offsets beyond the map do not alias onto it: 0x80 + 0x08 is not GRID; CAPS is read-only.
  for (uint32_t off : {0x7Cu, 0x88u, 0xFCu}) s.write_reg(off, 0xFFFFFFFFu);
  EXPECT_EQ(s.read_reg(fw::kGrid), readable ? good : 0u);  // and START below runs
  EXPECT_EQ(s.read_reg(fw::kCaps), caps);
  EXPECT_EQ(s.read_reg(0x88), 0u);
  EXPECT_EQ(f::kStatusStep.get(s.read_reg(fw::kStatus)), static_cast<uint32_t>(fw::Step::kIdle));
  s.write_reg(fw::kCtrl, 1);
  // START is validated in the clock after the write; BUSY covers that clock, STEP follows.
  EXPECT_EQ(f::kStatusBusy.get(s.read_reg(fw::kStatus)), 1u) << "BUSY from the clock after START";
  s.tick();
  const uint32_t st = s.read_reg(fw::kStatus);
  EXPECT_EQ(f::kStatusBusy.get(st), 1u);
  EXPECT_EQ(f::kStatusStep.get(st), static_cast<uint32_t>(fw::Step::kIdwt)) << "an I-frame starts with idwt";
  s.write_reg(fw::kGrid, 33);  // M 33 with B 0: START would refuse it (FORMAT)
  ASSERT_TRUE(s.wait_idle());
  EXPECT_EQ(s.read_reg(fw::kGrid), readable ? good : 0u);
  EXPECT_EQ(s.read_reg(fw::kError), fw::kErrBusy);
  EXPECT_EQ(f::kStatusDone.get(s.read_reg(fw::kStatus)), 1u);
  const uint32_t cycles = s.read_reg(fw::kCycles);
  s.write_reg(fw::kCtrl, 1);  // the same configuration again: the write while busy did not land
  ASSERT_TRUE(s.wait_idle());
  EXPECT_EQ(s.read_reg(fw::kError), 0u) << "a write while busy must not land";
  EXPECT_EQ(s.read_reg(fw::kCycles), cycles);
  // Malformed member lists: the frame is aborted, without a hang.
  uint32_t* list = reinterpret_cast<uint32_t*>(s.mem() + 0x8000);
  auto last = [&](uint32_t size, uint32_t index) {
    return static_cast<uint32_t>(f::kMemberLast.put(1) | f::kMemberSize.put(size) | f::kMemberIndex.put(index));
  };
  // A group that never closes, one whose size disagrees, one with a member beyond the 17x17 plane.
  const uint32_t lists[3][3] = {{1, 2, 3}, {1, 2, last(5, 3)}, {1, 2, last(3, 17 * 17)}};
  for (const auto& l : lists) {
    for (int k = 0; k < 3; ++k) list[k] = l[k];
    program(good);
    s.write_reg(fw::kStitchCount, 3);
    s.write_reg(fw::kCtrl, 1);
    ASSERT_TRUE(s.wait_idle()) << "the core hung on a malformed member list";
    EXPECT_EQ(s.read_reg(fw::kError), fw::kErrStitch);
  }
  // And the core still decodes a whole stream afterwards is covered by every other test, which
  // share nothing with this one; here the same instance runs a good frame again.
  program(good);
  s.write_reg(fw::kCtrl, 1);
  ASSERT_TRUE(s.wait_idle());
  EXPECT_EQ(s.read_reg(fw::kError), 0u);
  EXPECT_EQ(s.fault(), "");
}


// The timed model of the core (firmware/core_timing.hpp, the platform model's and the software
// core's clock) against the core itself, at the memory it was calibrated on: per stream and
// frame type, the clocks it estimates are within 5% of the core's own CYCLES. Every conformance
// vector at every level of detail with an MD5 list, the synthetic ball at 65, 129 and 257, and
// cowheavy's first 6 frames at the same sizes (the low-area core: 65 only).
TEST(CoreCosim, TimedModelWithinFivePercentOfTheCore) {
#if GV_SANITIZED
  GTEST_SKIP() << "a timing calibration, not a memory-safety check: it runs in the Release build";
#endif
  const fw::CoreCosts& costs = kLowArea ? fw::kLowAreaCoreCosts : fw::kFastCoreCosts;
  sim::MemoryOptions mo;
  mo.latency = kLowArea ? 2 : 4;
  std::vector<std::pair<std::string, std::pair<std::vector<uint8_t>, int>>> streams;  // name, (stream, lod)
  for (const auto& e : fs::directory_iterator(kVectors)) {
    if (e.path().extension() != ".gv") continue;
    for (int lod = 0; lod <= 4; ++lod) {
      fs::path want = e.path();
      want.replace_extension(lod == 0 ? ".md5" : ".lod" + std::to_string(lod) + ".md5");
      if (fs::exists(want))
        streams.push_back({e.path().stem().string() + " lod " + std::to_string(lod), {read_file(e.path().string()), lod}});
    }
  }
  const fs::path d = fs::path(GV_SOURCE_DIR) / ".." / "shared" / "data" / "cowheavy";
  MeshAnimation cow;
  const bool have_cow = fs::exists(d);
  if (have_cow) {
    std::vector<std::string> files = frame_files(d.string());
    files.resize(6);
    cow = load_frames(files, "cowheavy");
  }
  for (int n : {65, 129, 257}) {
    if (kLowArea && n > 65) continue;
    EncodeConfig c = ball_config(n);
    streams.push_back({"ball " + std::to_string(n), {encode_video(synth::ball(n, c.frames), c).stream, 0}});
    if (!have_cow) continue;
    PrepareOptions opt;
    opt.gim.n = n;
    c.frames = c.gop = 6;
    c.vertices = 2904;
    streams.push_back({"cowheavy " + std::to_string(n), {encode_video(prepare(cow, opt).video, c).stream, 0}});
  }
  for (const auto& [name, s] : streams) {
    const sim::Lockstep r = sim::run_lockstep(s.first, s.second, mo);
    expect_clean(r, name);
    for (int t = 0; t < 3; ++t) {
      uint64_t got = 0, est = 0, frames = 0;
      for (const sim::FrameStats& f : r.frames)
        if (static_cast<int>(f.type) == t) {
          got += f.cycles.total;
          est += sim::timed_clocks(f, costs);
          ++frames;
        }
      if (!frames) continue;
      const double ratio = static_cast<double>(est) / static_cast<double>(got);
      std::printf("timed %s %c: core %llu clocks/frame, timed model %llu (%.3f)\n", name.c_str(), "IPB"[t],
                  static_cast<unsigned long long>(got / frames), static_cast<unsigned long long>(est / frames), ratio);
      EXPECT_NEAR(ratio, 1.0, 0.05) << name << " " << "IPB"[t] << " frames: the timed model (" << costs.name
                                    << ") is off the core by more than 5%";
    }
  }
  if (!have_cow) std::printf("timed: ../shared/data not present, cowheavy left out\n");
}

}  // namespace
}  // namespace gv
