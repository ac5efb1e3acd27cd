// An SPI master modelled pin by pin for the co-simulations of rtl/spi_target.sv and of the board
// (rtl/gv_board.sv): mode 0, most significant bit first, 1 or 4 data lines, SCK half periods of
// a random number of target clocks between half_min and half_max, the transactions of
// docs/spi.md. V is the verilated design with pins sck_i, csn_i, sdi_i, sdo_o and sdo_oe_o;
// `clock` advances it one target clock (and serves whatever else it needs).
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <random>
#include <vector>

namespace gv::test {

namespace spi {
enum : uint8_t { kRegWrite = 1, kRegRead = 2, kMemWrite = 3, kMemRead = 4, kStatus = 5 };   // commands
enum : uint8_t { kBadCmd = 1, kOverrun = 2, kUnderrun = 4, kRange = 8 };                    // STATUS flags
}  // namespace spi

template <class V, int Lanes>
struct SpiMaster {
  V* d;
  std::function<void()> clock;
  std::mt19937& rng;
  int half_min = 2, half_max = 2;

  void wait(int n) {
    for (int i = 0; i < n; ++i) clock();
  }
  int half() { return half_min + static_cast<int>(rng() % static_cast<uint32_t>(half_max - half_min + 1)); }

  // `out` bytes sent, then `in` bytes received (the lines released after `out` when quad); cut
  // short after `cut_edges` SCK edges if it is >= 0. Returns the bytes received.
  std::vector<uint8_t> transact(const std::vector<uint8_t>& out, size_t in, long cut_edges = -1) {
    std::vector<uint8_t> got(in, 0);
    d->csn_i = 0;
    wait(half());
    const size_t total = out.size() + in;
    long edges = 0;
    for (size_t b = 0; b < total && !(cut_edges >= 0 && edges == cut_edges); ++b) {
      const bool sending = b < out.size();
      const uint8_t o = sending ? out[b] : 0;
      uint8_t r = 0;
      for (int e = 0; e < 8 / Lanes && !(cut_edges >= 0 && edges == cut_edges); ++e) {
        const int shift = 8 - Lanes * (e + 1);
        d->sdi_i = sending || Lanes == 1 ? (o >> shift) & ((1 << Lanes) - 1) : (rng() & 15);  // released lines float
        wait(half());
        if (!sending) {
          EXPECT_TRUE(d->sdo_oe_o) << "the target does not drive the lines in a read";
        }
        r = static_cast<uint8_t>(r << Lanes | (d->sdo_o & ((1 << Lanes) - 1)));
        d->sck_i = 1;
        wait(half());
        d->sck_i = 0;
        ++edges;
      }
      if (!sending) got[b - out.size()] = r;
    }
    wait(half());
    d->csn_i = 1;
    d->sck_i = 0;
    wait(2 * half_max + 4);  // CS high long enough to be seen, and a partial word to land
    return got;
  }

  static std::vector<uint8_t> mem_cmd(uint8_t cmd, uint32_t addr) {
    return {cmd, static_cast<uint8_t>(addr >> 16), static_cast<uint8_t>(addr >> 8), static_cast<uint8_t>(addr)};
  }
  void reg_write(uint8_t a, uint32_t v) {
    transact({spi::kRegWrite, a, static_cast<uint8_t>(v), static_cast<uint8_t>(v >> 8), static_cast<uint8_t>(v >> 16),
              static_cast<uint8_t>(v >> 24)},
             0);
  }
  uint32_t reg_read(uint8_t a) {
    const auto r = transact({spi::kRegRead, a, 0}, 4);
    return r[0] | r[1] << 8 | r[2] << 16 | static_cast<uint32_t>(r[3]) << 24;
  }
  void mem_write(uint32_t addr, const std::vector<uint8_t>& data) {
    std::vector<uint8_t> out = mem_cmd(spi::kMemWrite, addr);
    out.insert(out.end(), data.begin(), data.end());
    transact(out, 0);
  }
  std::vector<uint8_t> mem_read(uint32_t addr, size_t n) {
    std::vector<uint8_t> out = mem_cmd(spi::kMemRead, addr);
    out.push_back(0);  // dummy
    return transact(out, n);
  }
  uint8_t status() { return transact({spi::kStatus, 0}, 1)[0]; }
};

}  // namespace gv::test
