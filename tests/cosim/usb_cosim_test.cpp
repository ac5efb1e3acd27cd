// The whole chain but the wire: the host's libusb transport (host/usb.cpp) to the emulated board
// (host/usb_board.cpp: umockdev's usbdevfs node answered by the firmware's device over the
// verilated core). Every conformance vector played through it decodes to its recorded MD5s.
// Runs under umockdev-wrapper (tests/CMakeLists.txt).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "firmware/device.hpp"
#include "host/io.hpp"
#include "host/usb.hpp"
#include "host/usb_board.hpp"
#include "rtl/sim/core_sim.hpp"

namespace gv {
namespace {

namespace fs = std::filesystem;
const fs::path kVectors = fs::path(GV_SOURCE_DIR) / "tests" / "vectors";

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(UsbCosim, EveryVectorThroughLibusbTheFirmwareAndTheRtlCore) {
  ASSERT_TRUE(UsbBoard::in_mock_environment()) << "run under umockdev-wrapper";
  sim::CoreSim core(8u << 20);
  UsbBoard board(core.bus());
  usb::Link link;
  EXPECT_EQ(link.info().protocol, 1u);
  EXPECT_EQ(link.info().core_id, fw::kCoreId);
  int streams = 0;
  for (const auto& e : fs::directory_iterator(kVectors)) {
    if (e.path().extension() != ".gv") continue;
    ++streams;
    const std::vector<uint8_t> s = read_file(e.path().string());
    std::string md5;
    uint32_t errors = 0;
    bool end = false;
    link.reset();
    const usb::PlayStats st = link.play(s.data(), s.size(), [&](const usb::Reply& r) {
      if (r.kind == fw::usb::kFrame) md5 += std::to_string(r.display) + " " + r.md5 + "\n";
      if (r.kind == fw::usb::kError) ++errors;
      if (r.kind == fw::usb::kEnd) end = true;
    });
    fs::path want = e.path();
    want.replace_extension(".md5");
    EXPECT_EQ(md5, slurp(want)) << e.path();
    EXPECT_EQ(errors, 0u) << e.path();
    EXPECT_TRUE(end);
    EXPECT_EQ(st.bytes_out, s.size());
    EXPECT_TRUE(board.fault().empty()) << board.fault();
  }
  EXPECT_GE(streams, 5);
}

}  // namespace
}  // namespace gv
