// The firmware as a USB device (firmware/device.hpp) over the verilated decoder core: every
// conformance vector sent through the device's endpoints (tests/device_host.hpp) is decoded by
// the firmware and the RTL core (rtl/sim/core_sim.cpp) to its recorded frame MD5s, the FRAME
// replies carrying the core's own cycle counts; a damaged stream is reported and recovered from
// as the model does. Built for the fast core and, with GV_LOWAREA, the low-area one.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "host/io.hpp"
#include "tests/vectors.hpp"
#include "rtl/sim/core_sim.hpp"
#include "tests/device_host.hpp"

namespace gv::fw {
namespace {

namespace fs = std::filesystem;
using test::kVectors;
using test::slurp;


TEST(DeviceCosim, EveryVectorThroughTheDeviceAndTheRtlCore) {
  int streams = 0;
  for (const auto& e : fs::directory_iterator(kVectors)) {
    if (e.path().extension() != ".gv") continue;
    ++streams;
    fs::path want = e.path();
    want.replace_extension(".md5");
    sim::CoreSim sim(8u << 20);
    DeviceHost host(sim.bus());
    const Replies r = host.play(read_file(e.path().string()));
    EXPECT_EQ(r.md5, slurp(want)) << e.path();
    EXPECT_TRUE(r.errors.empty()) << e.path() << ": " << (r.errors.empty() ? "" : r.errors[0]);
    EXPECT_TRUE(sim.fault().empty()) << sim.fault();
    for (size_t i = 0; i < r.cycles.size(); ++i) EXPECT_GT(r.cycles[i], 0u) << e.path() << " frame " << i;
  }
  EXPECT_GE(streams, 5);
}

// A byte flipped in transit: the ERROR replies and the frames after it are those of the
// firmware over the software core, which the host test holds to the model's.
TEST(DeviceCosim, DamageIsRecoveredFromAtTheNextIFrame) {
  std::vector<uint8_t> s = read_file((kVectors / "gop_ball65_global_dd137.gv").string());
  s[s.size() / 3] ^= 0x04;
  sim::CoreSim sim(8u << 20);
  DeviceHost host(sim.bus());
  const Replies r = host.play(s);
  std::vector<uint64_t> mem(1u << 20);
  std::vector<Coef> tmp(129 * 129);
  SoftCore soft(reinterpret_cast<uint8_t*>(mem.data()), mem.size() * 8, tmp.data(), tmp.size());
  DeviceHost ref(soft.bus());
  const Replies want = ref.play(s);
  EXPECT_FALSE(want.errors.empty());
  EXPECT_EQ(r.errors, want.errors);
  EXPECT_EQ(r.md5, want.md5);
  EXPECT_TRUE(sim.fault().empty()) << sim.fault();
}

}  // namespace
}  // namespace gv::fw
