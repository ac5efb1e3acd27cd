// Co-simulation of the board top level (rtl/gv_board.sv: SPI target, memory arbiter and SPRAM
// array, the low-area core) under Verilator, through its pins only: an SPI master modelled pin
// by pin (tests/cosim/spi_master.hpp) identifies the core, writes a frame's coefficient planes
// into the SPRAM, programs the registers, waits for the interrupt pin and reads the
// reconstruction back, which must equal the model's (gv::idwt, then saturation to B bits).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "Vgv_board.h"
#include "firmware/core_regs.hpp"
#include "model/idwt.hpp"
#include "tests/cosim/harness.hpp"
#include "tests/cosim/seed.hpp"
#include "tests/cosim/spi_master.hpp"

namespace gv {
namespace {

constexpr int kLanes = 4;  // the board's build (rtl/gv_board.sv)

struct BoardSim {
  Harness<Vgv_board> h;
  Vgv_board* d;
  std::mt19937 rng;
  bool irq_seen = false;
  test::SpiMaster<Vgv_board, kLanes> m{d, [this] { clock(); }, rng};
  explicit BoardSim(uint32_t seed)
      : h([](Vgv_board& v) {
          v.sck_i = 0;
          v.csn_i = 1;
          v.sdi_i = 0;
        }),
        d(h.dut.get()),
        rng(seed) {}
  void clock() {
    h.tick();
    irq_seen = irq_seen || d->irq_o;
  }
};

TEST(Board, IdentifiesItsCoreOverSpi) {
  GV_SEEDED(seed, 51);
  BoardSim b(seed);
  EXPECT_EQ(b.m.reg_read(fw::kId), fw::kCoreId);
  const uint32_t caps = b.m.reg_read(fw::kCaps);
  namespace f = fw::field;
  EXPECT_EQ(f::kCapsAddrBits.get(caps), 17u);
  EXPECT_EQ(f::kCapsMaxGrid.get(caps), 65u);
  EXPECT_EQ(f::kCapsPatchBits.get(caps), 4u);
  EXPECT_EQ(f::kCapsSerial.get(caps), 1u);
  EXPECT_EQ(f::kCapsCfgReadable.get(caps), 0u);
  EXPECT_EQ(f::kCapsBeat.get(caps), 0u);  // the SPRAM's 16-bit port
  EXPECT_EQ(b.m.status(), 0);
}

// The coefficient planes of a frame as the core reads them (int32, little-endian).
std::vector<uint8_t> coef_bytes(const std::vector<Coef>& c) {
  std::vector<uint8_t> bytes(4 * c.size());
  for (size_t i = 0; i < c.size(); ++i)
    for (int k = 0; k < 4; ++k) bytes[4 * i + k] = static_cast<uint8_t>(static_cast<uint32_t>(c[i]) >> (8 * k));
  return bytes;
}

// Programs an I-frame of `coef_at`'s planes into `rec_at` (no prediction, no stitch) and starts it.
void start_iframe(BoardSim& b, int n, int levels, Filter filter, int depth, uint32_t plane, uint32_t cplane,
                  uint32_t coef_at, uint32_t rec_at, uint32_t list_at) {
  namespace f = fw::field;
  b.m.reg_write(fw::kGrid, static_cast<uint32_t>(f::kGridM.put(static_cast<uint32_t>(n)) |
                                                 f::kGridLevels.put(static_cast<uint32_t>(levels)) |
                                                 f::kGridFilter.put(static_cast<uint32_t>(filter)) |
                                                 f::kGridBitDepth.put(static_cast<uint32_t>(depth))));
  b.m.reg_write(fw::kOps, 0);
  b.m.reg_write(fw::kPlane, plane);
  b.m.reg_write(fw::kCplane, cplane);
  b.m.reg_write(fw::kCoef, coef_at);
  b.m.reg_write(fw::kRec, rec_at);
  b.m.reg_write(fw::kStitchList, list_at);
  b.m.reg_write(fw::kStitchCount, 0);
  b.m.reg_write(fw::kCtrl, 1);
  b.irq_seen = false;  // DONE (the pin) of the frame before stays up until START is taken
}

// The reconstruction read back over SPI equals the model's idwt of the planes, saturated to B bits.
void expect_reconstruction(BoardSim& b, const std::vector<Coef> (&coef)[3], int n, int levels, Filter filter,
                           int depth, uint32_t rec_at, uint32_t plane, const char* what) {
  const int area = n * n;
  for (int c = 0; c < 3; ++c) {
    std::vector<Coef> want = coef[c], tmp(static_cast<size_t>(area));
    idwt(want.data(), n, levels, filter, depth, tmp.data());
    const std::vector<uint8_t> got = b.m.mem_read(rec_at + static_cast<uint32_t>(c) * plane, 2 * static_cast<size_t>(area));
    const Coef hi = (1 << (depth - 1)) - 1, lo = -(1 << (depth - 1));
    for (int i = 0; i < area; ++i) {
      const int16_t s = static_cast<int16_t>(got[2 * i] | got[2 * i + 1] << 8);
      ASSERT_EQ(s, std::clamp(want[i], lo, hi)) << what << " channel " << c << " sample " << i;
    }
  }
}

// An I-frame at 33x33 with 3 inverse levels of each filter, random coefficients, through the pins.
TEST(Board, DecodesAFrameWrittenOverSpi) {
  GV_SEEDED(seed, 52);
  for (Filter filter : {Filter::kLeGall53, Filter::kDD97, Filter::kDD137}) {
    BoardSim b(seed + static_cast<uint32_t>(filter));
    const int n = 33, levels = 3, depth = 12, area = n * n;
    const uint32_t plane = (2 * area + 7) & ~7u, cplane = (4 * area + 7) & ~7u;
    const uint32_t coef_at = 0, rec_at = 0x4000, list_at = 0x8000;
    std::vector<Coef> coef[3];
    for (int c = 0; c < 3; ++c) {
      coef[c].resize(area);
      for (Coef& v : coef[c]) v = static_cast<Coef>(b.rng() % 4096) - 2048;
      b.m.mem_write(coef_at + static_cast<uint32_t>(c) * cplane, coef_bytes(coef[c]));
    }
    ASSERT_EQ(b.m.status(), 0);
    EXPECT_FALSE(b.d->irq_o);
    start_iframe(b, n, levels, filter, depth, plane, cplane, coef_at, rec_at, list_at);
    // While the core runs, the MCU uses the memory too (a scratch area the frame does not touch):
    // the arbiter must keep both sides' data.
    int rounds = 0;
    for (; rounds < 10'000 && !b.irq_seen; ++rounds) {
      std::vector<uint8_t> scratch(1 + b.rng() % 24);
      for (auto& x : scratch) x = static_cast<uint8_t>(b.rng());
      const uint32_t at = 0xC000 + static_cast<uint32_t>(b.rng() % 256);
      b.m.mem_write(at, scratch);
      ASSERT_EQ(b.m.mem_read(at, scratch.size()), scratch) << "scratch at 0x" << std::hex << at;
    }
    ASSERT_TRUE(b.irq_seen) << "no interrupt";
    EXPECT_GT(rounds, 2) << "the frame ended before the MCU's traffic overlapped it";
    EXPECT_EQ(b.m.reg_read(fw::kError), 0u);
    const uint32_t cycles = b.m.reg_read(fw::kCycles);
    std::printf("board: a %dx%d I-frame (filter %d, %d levels) in %u core clocks\n", n, n, static_cast<int>(filter),
                levels, cycles);
    expect_reconstruction(b, coef, n, levels, filter, depth, rec_at, plane, "the frame");
    EXPECT_EQ(b.m.status(), 0);
  }
}

// The SPI traffic of a frame inside the frame's time: a 65x65 I-frame (6 levels of DD 13/7) is
// decoded while the MCU writes the next frame's three coefficient planes (50 712 B) over SPI
// into a second coefficient area of the 128 KiB SPRAM; both frames must come out as the model
// has them. Prints the clocks from START until both the frame and the transfer are done.
TEST(Board, DecodesAFrameWhileTheNextFramesCoefficientsArrive) {
  GV_SEEDED(seed, 53);
  BoardSim b(seed);
  const int n = 65, levels = 6, depth = 12, area = n * n;
  const Filter filter = Filter::kDD137;
  const uint32_t plane = (2 * area + 7) & ~7u, cplane = (4 * area + 7) & ~7u;
  const uint32_t coef_at[2] = {0, 3 * cplane}, rec_at = 6 * cplane, list_at = rec_at + 3 * plane;
  ASSERT_LE(list_at, 128u * 1024) << "the buffers exceed the SPRAM";
  std::vector<Coef> coef[2][3];
  for (auto& frame : coef)
    for (auto& c : frame) {
      c.resize(area);
      for (Coef& v : c) v = static_cast<Coef>(b.rng() % 4096) - 2048;
    }
  std::vector<uint8_t> next;  // frame 1's planes, one MEM_WRITE
  for (int c = 0; c < 3; ++c) {
    b.m.mem_write(coef_at[0] + static_cast<uint32_t>(c) * cplane, coef_bytes(coef[0][c]));
    std::vector<uint8_t> bytes = coef_bytes(coef[1][c]);
    bytes.resize(cplane);
    next.insert(next.end(), bytes.begin(), bytes.end());
  }
  ASSERT_EQ(b.m.status(), 0);

  start_iframe(b, n, levels, filter, depth, plane, cplane, coef_at[0], rec_at, list_at);
  const uint64_t start = b.h.cycles;
  b.m.mem_write(coef_at[1], next);
  const uint64_t spi_done = b.h.cycles;
  uint64_t frame_done = b.irq_seen ? spi_done : 0;
  while (!b.irq_seen && b.h.cycles - start < 2'000'000) b.clock();
  ASSERT_TRUE(b.irq_seen) << "no interrupt";
  if (frame_done == 0) frame_done = b.h.cycles;
  EXPECT_EQ(b.m.reg_read(fw::kError), 0u);
  const uint32_t core = b.m.reg_read(fw::kCycles);
  const uint64_t both = std::max(spi_done, frame_done) - start;
  std::printf("board: a 65x65 I-frame (DD 13/7, 6 levels) in %u core clocks while the next frame's %zu coefficient "
              "bytes arrived over SPI x4 in %llu clocks: both done %llu clocks after START, %.1f frames/s at 24 MHz\n",
              core, next.size(), static_cast<unsigned long long>(spi_done - start), static_cast<unsigned long long>(both),
              24e6 / static_cast<double>(both));
  EXPECT_LE(both, 24'000'000u / 30) << "30 frames/s at 24 MHz, the SPI traffic included";
  expect_reconstruction(b, coef[0], n, levels, filter, depth, rec_at, plane, "frame 0");

  start_iframe(b, n, levels, filter, depth, plane, cplane, coef_at[1], rec_at, list_at);
  while (!b.irq_seen && b.h.cycles - start < 4'000'000) b.clock();
  ASSERT_TRUE(b.irq_seen) << "no interrupt for frame 1";
  EXPECT_EQ(b.m.reg_read(fw::kError), 0u);
  expect_reconstruction(b, coef[1], n, levels, filter, depth, rec_at, plane, "frame 1");
  EXPECT_EQ(b.m.status(), 0);
}

}  // namespace
}  // namespace gv
