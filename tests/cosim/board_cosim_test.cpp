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
  EXPECT_EQ(b.m.status(), 0);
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
      std::vector<uint8_t> bytes(4 * area);
      for (int i = 0; i < area; ++i)
        for (int k = 0; k < 4; ++k) bytes[4 * i + k] = static_cast<uint8_t>(static_cast<uint32_t>(coef[c][i]) >> (8 * k));
      b.m.mem_write(coef_at + c * cplane, bytes);
    }
    ASSERT_EQ(b.m.status(), 0);
    namespace f = fw::field;
    b.m.reg_write(fw::kGrid, static_cast<uint32_t>(f::kGridM.put(n) | f::kGridLevels.put(levels) |
                                                   f::kGridFilter.put(static_cast<uint32_t>(filter)) |
                                                   f::kGridBitDepth.put(depth)));
    b.m.reg_write(fw::kOps, 0);
    b.m.reg_write(fw::kPlane, plane);
    b.m.reg_write(fw::kCplane, cplane);
    b.m.reg_write(fw::kCoef, coef_at);
    b.m.reg_write(fw::kRec, rec_at);
    b.m.reg_write(fw::kStitchList, list_at);
    b.m.reg_write(fw::kStitchCount, 0);
    EXPECT_FALSE(b.d->irq_o);
    b.irq_seen = false;
    b.m.reg_write(fw::kCtrl, 1);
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
    for (int c = 0; c < 3; ++c) {
      std::vector<Coef> want = coef[c], tmp(area);
      idwt(want.data(), n, levels, filter, depth, tmp.data());
      const std::vector<uint8_t> got = b.m.mem_read(rec_at + c * plane, 2 * area);
      const Coef hi = (1 << (depth - 1)) - 1, lo = -(1 << (depth - 1));
      for (int i = 0; i < area; ++i) {
        const int16_t s = static_cast<int16_t>(got[2 * i] | got[2 * i + 1] << 8);
        ASSERT_EQ(s, std::clamp(want[i], lo, hi)) << "filter " << static_cast<int>(filter) << " channel " << c
                                                   << " sample " << i;
      }
    }
    EXPECT_EQ(b.m.status(), 0);
  }
}

}  // namespace
}  // namespace gv
