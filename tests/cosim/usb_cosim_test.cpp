// The whole chain but the wire: the host's libusb transport (host/usb.cpp) to the emulated board
// (host/usb_board.cpp: umockdev's usbdevfs node answered by the firmware's device over the
// verilated core). Every conformance vector played through it decodes to its recorded MD5s; the
// faults of a USB link (damage in transit, a halted endpoint, a board too slow to answer, a
// second program claiming the board, the board pulled out) each end in a clear message or are
// recovered from, never in a hang or a wrong frame. Runs under umockdev-wrapper.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <map>
#include <set>
#include <thread>

#include "firmware/device.hpp"
#include "host/io.hpp"
#include "tests/vectors.hpp"
#include "host/usb.hpp"
#include "host/usb_board.hpp"
#include "tests/device_host.hpp"
#include "model/decoder.hpp"
#include "rtl/sim/core_sim.hpp"

namespace gv {
namespace {

namespace fs = std::filesystem;
using test::kVectors;
using test::slurp;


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

// A play's frames as "display md5" lines and its ERROR replies as "offset status".
struct Heard {
  std::string md5;
  std::vector<std::string> errors;
  usb::PlayStats stats;
};
Heard play(usb::Link& link, const std::vector<uint8_t>& s, const std::function<void(const usb::Reply&)>& also = {}) {
  Heard h;
  link.reset();
  h.stats = link.play(s.data(), s.size(), [&](const usb::Reply& r) {
    if (r.kind == fw::usb::kFrame) h.md5 += std::to_string(r.display) + " " + r.md5 + "\n";
    if (r.kind == fw::usb::kError) h.errors.push_back(std::to_string(r.offset) + " " + std::to_string(r.status));
    if (also) also(r);
  });
  return h;
}
// The model's stream decoder on the same bytes.
Heard model(const std::vector<uint8_t>& s) {
  Heard h;
  std::vector<uint8_t> ws;
  struct Ctx {
    Heard* h;
    std::vector<uint8_t>* ws;
  } c{&h, &ws};
  StreamSink k;
  k.ctx = &c;
  k.sequence = [](void* x, const SequenceHeader&, size_t, size_t bytes, uint8_t** w) {
    static_cast<Ctx*>(x)->ws->assign(bytes, 0);
    *w = static_cast<Ctx*>(x)->ws->data();
    return Status::kOk;
  };
  k.frame = [](void* x, const DecodedFrame& f, size_t) {
    uint8_t d[16];
    fw::frame_md5(f, d);
    static_cast<Ctx*>(x)->h->md5 += std::to_string(f.display) + " " + fw::md5_text(d) + "\n";
  };
  k.error = [](void* x, size_t at, Status st, bool) {
    static_cast<Ctx*>(x)->h->errors.push_back(std::to_string(at) + " " + std::to_string(static_cast<int>(st)));
  };
  StreamDecoder d(0, k);
  d.feed(s.data(), s.size(), true);
  return h;
}

class UsbFaults : public ::testing::Test {
 protected:
  sim::CoreSim core{8u << 20};
  UsbBoard board{core.bus()};
  std::vector<uint8_t> stream = read_file((kVectors / "gop_ball65_global_dd137.gv").string());
  std::string want = slurp(kVectors / "gop_ball65_global_dd137.md5");
};

// A byte damaged on its way to the board: the board reports the packet, resumes at the next
// I-frame, and every frame it does report is the model's for the same damaged bytes.
TEST_F(UsbFaults, DamageInTransitIsReportedAndRecoveredFrom) {
  usb::Link link;
  for (const size_t at : {stream.size() / 4, stream.size() / 2, stream.size() * 3 / 4}) {
    std::vector<uint8_t> damaged = stream;
    damaged[at] ^= 0x20;
    board.corrupt_stream_byte(at);
    const Heard got = play(link, stream), expect = model(damaged);
    EXPECT_FALSE(got.errors.empty()) << "byte " << at;
    EXPECT_EQ(got.errors, expect.errors) << "byte " << at;
    EXPECT_EQ(got.md5, expect.md5) << "byte " << at;
    EXPECT_NE(got.md5, want);
  }
  EXPECT_EQ(play(link, stream).md5, want) << "the next stream, undamaged";
}

// A halted endpoint is cleared and what the transfer did not deliver is sent again (every URB
// queued on a halted endpoint fails, so each IN transfer in flight meets the halt).
TEST_F(UsbFaults, AStalledEndpointIsClearedAndPlaybackGoesOn) {
  usb::Link link;
  for (const uint8_t ep : {fw::usb::kEpOut, fw::usb::kEpIn}) {
    board.stall(ep);
    const Heard h = play(link, stream);
    EXPECT_EQ(h.md5, want) << "endpoint " << int(ep);
    EXPECT_TRUE(h.errors.empty());
    EXPECT_GE(h.stats.stalls, 1) << "endpoint " << int(ep);
    EXPECT_LE(h.stats.stalls, 2) << "endpoint " << int(ep);
  }
}

// A board slower than the host's timeout: a timeout message naming the transfer, no hang; at
// its normal speed the board plays the stream again (to a link with the default timeout, as a
// frame on the verilated core of a loaded machine can take most of a second).
TEST_F(UsbFaults, ABoardTooSlowTimesOutWithAMessageAndTheBoardRecovers) {
  {
    usb::Link::Options o;
    o.timeout_ms = 1000;
    usb::Link link(o);
    board.delay(5000);
    try {
      play(link, stream);
      ADD_FAILURE() << "no timeout";
    } catch (const usb::UsbError& e) {
      EXPECT_NE(std::string(e.what()).find("timed out after 1000 ms"), std::string::npos) << e.what();
    }
    board.delay(0);
  }
  usb::Link link;
  EXPECT_EQ(play(link, stream).md5, want);
}

// A second program (here, a second link) cannot claim a board in use.
TEST_F(UsbFaults, ASecondClaimantIsRefused) {
  usb::Link first;
  try {
    usb::Link second;
    ADD_FAILURE() << "the second claim succeeded";
  } catch (const usb::UsbError& e) {
    EXPECT_NE(std::string(e.what()).find("another program has claimed its interface"), std::string::npos) << e.what();
  }
  EXPECT_EQ(play(first, stream).md5, want) << "the first link is unaffected";
}

// The board pulled out after its first frame: a message that says so, no hang; the board is
// gone from the bus.
TEST_F(UsbFaults, UnplugInTheMiddleEndsWithAMessage) {
  usb::Link link;
  bool pulled = false;
  try {
    play(link, stream, [&](const usb::Reply& r) {
      if (r.kind == fw::usb::kFrame && !pulled) {
        pulled = true;
        board.unplug();
      }
    });
    ADD_FAILURE() << "playback went on after the unplug";
  } catch (const usb::UsbError& e) {
    EXPECT_NE(std::string(e.what()).find("unplugged"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(pulled);
  try {
    usb::Link again;
    ADD_FAILURE() << "a board opened after the unplug";
  } catch (const usb::UsbError& e) {
    EXPECT_NE(std::string(e.what()).find("no board 1209:0001 attached"), std::string::npos) << e.what();
  }
  board.replug();
  usb::Link back;
  EXPECT_EQ(play(back, stream).md5, want) << "plugged in again";
}

// Unplugged after its third frame and plugged in again 300 ms later: play_resuming waits for the
// board, sends the sequence header again and the stream from the next I-frame; every frame the
// board reports is the model's frame of that display index, the frames from that I-frame on are
// all there, and those in between are reported as skipped.
TEST_F(UsbFaults, UnplugAndReplugResumesAtTheNextIFrame) {
  std::map<uint32_t, std::string> model_md5;  // display -> md5
  std::istringstream in(want);
  for (uint32_t d; in >> d;) in >> model_md5[d];
  std::vector<std::pair<uint32_t, std::string>> got;
  std::vector<std::string> events;
  std::thread replug;
  const usb::PlayStats st = usb::play_resuming(
      usb::Link::Options{}, stream.data(), stream.size(), 0, 5000, 2,
      [&](const usb::Reply& r) {
        if (r.kind != fw::usb::kFrame) return;
        got.push_back({r.display, r.md5});
        if (got.size() == 3) {
          board.unplug();
          replug = std::thread([&] {
            std::this_thread::sleep_for(std::chrono::milliseconds(300));
            board.replug();
          });
        }
      },
      [&](const std::string& e) { events.push_back(e); });
  if (replug.joinable()) replug.join();
  ASSERT_EQ(events.size(), 2u);
  EXPECT_NE(events[0].find("unplugged"), std::string::npos) << events[0];
  EXPECT_NE(events[1].find("resuming at byte"), std::string::npos) << events[1];
  std::set<uint32_t> seen;
  for (const auto& [d, m] : got) {
    EXPECT_EQ(m, model_md5[d]) << "display " << d;
    EXPECT_TRUE(seen.insert(d).second) << "display " << d << " twice";
  }
  EXPECT_LT(got.size(), model_md5.size()) << "nothing was skipped";
  EXPECT_TRUE(seen.count(6) && seen.count(11)) << "the second GOP (I-frame at display 6) is not all there";
  EXPECT_GT(st.bytes_out, 0u);
}

// The board resets by itself after its fifth frame and is back 100 ms later: the same
// recovery, no frame mislabelled, the next GOP whole.
TEST_F(UsbFaults, ADeviceResetIsRecoveredFromAtTheNextIFrame) {
  std::map<uint32_t, std::string> model_md5;
  std::istringstream in(want);
  for (uint32_t d; in >> d;) in >> model_md5[d];
  std::set<uint32_t> seen;
  int frames = 0;
  std::vector<std::string> events;
  usb::play_resuming(
      usb::Link::Options{}, stream.data(), stream.size(), 0, 5000, 2,
      [&](const usb::Reply& r) {
        if (r.kind != fw::usb::kFrame) return;
        EXPECT_EQ(r.md5, model_md5[r.display]) << "display " << r.display;
        EXPECT_TRUE(seen.insert(r.display).second) << "display " << r.display << " twice";
        if (++frames == 5) board.reset_itself(100);
      },
      [&](const std::string& e) { events.push_back(e); });
  EXPECT_EQ(events.size(), 2u);
  EXPECT_TRUE(seen.count(6) && seen.count(11)) << "the second GOP is not all there";
}

}  // namespace
}  // namespace gv
