// Co-simulation of rtl/spi_target.sv under Verilator: an SPI master modelled pin by pin (mode 0,
// SCK at clk/4 and slower, with jitter) runs random register and memory transactions, some cut
// short by CS at any bit, against a register file and a memory with random latency and
// back-pressure; every register write, every byte written and every byte read back must be what
// docs/spi.md says, independently of the RTL. Built for one data line and for four (GV_QUAD).
#include <type_traits>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <deque>
#include <random>
#include <vector>

#include "Vspi_target.h"
#include "tests/cosim/harness.hpp"
#include "tests/cosim/seed.hpp"
#include "tests/cosim/spi_master.hpp"

namespace gv {
namespace {

// The memory port's word: 64 bits, or 16 (GV_NARROW, the board's: the SPRAM's width).
#ifdef GV_NARROW
constexpr uint32_t kBeat = 2;
#else
constexpr uint32_t kBeat = 8;
#endif
#if defined(GV_QUAD) || defined(GV_NARROW)
constexpr int kLanes = 4;
#else
constexpr int kLanes = 1;
#endif
constexpr int kAddrBits = 17;  // the RTL's default
constexpr uint32_t kMemBytes = 1u << kAddrBits;
using namespace test::spi;  // docs/spi.md: commands and STATUS flags

// The board around the target: SPI master pins, a register file, a memory.
struct Board {
  Harness<Vspi_target> h;
  Vspi_target* d;
  std::mt19937 rng;
  double ready = 1.0;           // memory port ready probability
  int max_latency = 1;          // read response latency 1..max_latency clocks
  std::vector<uint8_t> mem = std::vector<uint8_t>(kMemBytes);
  uint32_t regs[64] = {};
  uint64_t reg_writes = 0;
  struct Rsp { uint64_t due; uint64_t data; };
  std::deque<Rsp> rsp;
  test::SpiMaster<Vspi_target, kLanes> m{d, [this] { clock(); }, rng};

  explicit Board(uint32_t seed)
      : h([](Vspi_target& v) {
          v.sck_i = 0;
          v.csn_i = 1;
          v.sdi_i = 0;
          v.reg_rdata_i = 0;
          v.rd_req_ready_i = 0;
          v.rd_rsp_valid_i = 0;
          v.rd_rsp_data_i = 0;
          v.wr_ready_i = 0;
        }),
        d(h.dut.get()),
        rng(seed) {
    for (auto& b : mem) b = static_cast<uint8_t>(rng());
    for (auto& r : regs) r = static_cast<uint32_t>(rng());
  }

  // One system clock: the register file and memory answer, then the edge.
  void clock() {
    std::bernoulli_distribution rdy(ready);
    d->reg_rdata_i = regs[(d->reg_addr_o >> 2) & 63];
    d->rd_req_ready_i = rdy(rng);
    d->wr_ready_i = rdy(rng);
    d->rd_rsp_valid_i = 0;
    if (!rsp.empty() && rsp.front().due <= h.cycles) {
      d->rd_rsp_valid_i = 1;
      d->rd_rsp_data_i = static_cast<std::remove_reference_t<decltype(d->rd_rsp_data_i)>>(rsp.front().data);
    }
    d->eval();
    const bool rd = d->rd_req_valid_o && d->rd_req_ready_i, wr = d->wr_valid_o && d->wr_ready_i;
    const bool we = d->reg_we_o;
    const uint32_t raddr = d->rd_req_addr_o, waddr = d->wr_addr_o, reg = d->reg_addr_o, wdata = d->reg_wdata_o;
    const uint64_t wd = d->wr_data_o;
    const uint32_t strb = d->wr_strb_o;
    h.tick();
    if (d->rd_rsp_valid_i) rsp.pop_front();
    if (we) {
      regs[(reg >> 2) & 63] = wdata;
      ++reg_writes;
    }
    if (wr) {
      EXPECT_EQ(waddr % kBeat, 0u);
      EXPECT_LT(waddr, kMemBytes);
      for (uint32_t k = 0; k < kBeat; ++k)
        if (strb >> k & 1) mem[(waddr + k) % kMemBytes] = static_cast<uint8_t>(wd >> (8 * k));
    }
    if (rd) {
      EXPECT_EQ(raddr % kBeat, 0u);
      uint64_t v = 0;
      for (uint32_t k = 0; k < kBeat; ++k) v |= static_cast<uint64_t>(mem[(raddr + k) % kMemBytes]) << (8 * k);
      const uint64_t lat = 1 + rng() % static_cast<uint32_t>(max_latency);
      const uint64_t due = std::max<uint64_t>(h.cycles + lat - 1, rsp.empty() ? 0 : rsp.back().due);
      rsp.push_back({due, v});  // in order
    }
  }
};

TEST(SpiTarget, RegistersRoundTrip) {
  GV_SEEDED(seed, 11);
  Board b(seed);
  uint32_t want[64];
  for (int i = 0; i < 64; ++i) want[i] = b.regs[i];
  for (int t = 0; t < 200; ++t) {
    const uint8_t a = static_cast<uint8_t>((b.rng() % 64) * 4);
    if (b.rng() % 2) {
      const uint32_t v = static_cast<uint32_t>(b.rng());
      b.m.reg_write(a, v);
      want[a / 4] = v;
    } else {
      ASSERT_EQ(b.m.reg_read(a), want[a / 4]) << "register 0x" << std::hex << int(a);
    }
  }
  for (int i = 0; i < 64; ++i) EXPECT_EQ(b.regs[i], want[i]);
  EXPECT_EQ(b.m.status(), 0);
}

// Random memory writes and reads, some cut short by CS at any bit; with and without memory
// stalls and latency.
void random_memory(double ready, int latency, int half_min, int half_max, uint32_t base) {
  GV_SEEDED(seed, base);
  Board b(seed);
  b.ready = ready;
  b.max_latency = latency;
  b.m.half_min = half_min;
  b.m.half_max = half_max;
  std::vector<uint8_t> want = b.mem;
  uint64_t regw = 0;
  for (int t = 0; t < 150; ++t) {
    const uint32_t addr = static_cast<uint32_t>(b.rng() % (kMemBytes - 64));
    const size_t len = 1 + b.rng() % 40;
    const int kind = static_cast<int>(b.rng() % 3);
    if (kind == 0) {  // write, maybe cut
      std::vector<uint8_t> out = b.m.mem_cmd(kMemWrite, addr);
      std::vector<uint8_t> data(len);
      for (auto& x : data) x = static_cast<uint8_t>(b.rng());
      out.insert(out.end(), data.begin(), data.end());
      long cut = -1;
      size_t whole = len;
      if (b.rng() % 4 == 0) {
        cut = static_cast<long>(b.rng() % ((out.size() * 8) / kLanes));
        const long data_edges = cut - 4 * (8 / kLanes);
        whole = data_edges <= 0 ? 0 : static_cast<size_t>(data_edges / (8 / kLanes));  // complete bytes
      }
      b.m.transact(out, 0, cut);
      for (size_t k = 0; k < whole; ++k) want[addr + k] = data[k];
    } else if (kind == 1) {  // read
      std::vector<uint8_t> out = b.m.mem_cmd(kMemRead, addr);
      out.push_back(0);  // dummy
      const auto got = b.m.transact(out, len);
      for (size_t k = 0; k < len; ++k)
        ASSERT_EQ(got[k], want[addr + k]) << "read at 0x" << std::hex << addr << " byte " << std::dec << k << " of " << len;
    } else {  // a register write between them
      b.m.reg_write(static_cast<uint8_t>(4 * (b.rng() % 64)), static_cast<uint32_t>(b.rng()));
      ++regw;
    }
  }
  EXPECT_EQ(b.reg_writes, regw) << "one register write per REG_WRITE";
  for (uint32_t i = 0; i < kMemBytes; ++i) ASSERT_EQ(b.mem[i], want[i]) << "memory byte 0x" << std::hex << i;
  EXPECT_EQ(b.m.status(), 0) << "no overrun or underrun with a prompt memory";
}

TEST(SpiTarget, MemoryAtFullSpeed) { random_memory(1.0, 1, 2, 2, 21); }
TEST(SpiTarget, MemoryStallsLatencyAndJitter) { random_memory(0.9, 2, 3, 5, 22); }

TEST(SpiTarget, BadCommandsAndRangeAreReported) {
  GV_SEEDED(seed, 31);
  Board b(seed);
  const std::vector<uint8_t> before = b.mem;
  b.m.transact({0x00, 1, 2, 3}, 0);
  EXPECT_EQ(b.m.status(), kBadCmd);
  EXPECT_EQ(b.m.status(), 0) << "STATUS clears what it reports";
  b.m.transact({0x77, 0x55, 0xAA}, 0);
  EXPECT_EQ(b.m.status(), kBadCmd);
  std::vector<uint8_t> w = b.m.mem_cmd(kMemWrite, kMemBytes);  // just beyond the memory
  w.insert(w.end(), {1, 2, 3});
  b.m.transact(w, 0);
  EXPECT_EQ(b.m.status(), kRange);
  std::vector<uint8_t> r = b.m.mem_cmd(kMemRead, kMemBytes + 5);
  r.push_back(0);
  const auto got = b.m.transact(r, 3);
  EXPECT_EQ(got, std::vector<uint8_t>(3, 0));
  EXPECT_EQ(b.m.status(), kRange);
  // A write that runs off the end stops there.
  w = b.m.mem_cmd(kMemWrite, kMemBytes - 2);
  w.insert(w.end(), {0xA1, 0xA2, 0xA3, 0xA4});
  b.m.transact(w, 0);
  EXPECT_EQ(b.m.status(), kRange);
  EXPECT_EQ(b.mem[kMemBytes - 2], 0xA1);
  EXPECT_EQ(b.mem[kMemBytes - 1], 0xA2);
  for (uint32_t i = 0; i + 2 < kMemBytes; ++i) ASSERT_EQ(b.mem[i], before[i]) << "byte 0x" << std::hex << i;
  EXPECT_EQ(b.reg_writes, 0u);
}

// The link's rate at the fastest SCK (clk / 4): a frame's coefficient planes at 65² (3 x 4 x 65²
// bytes) written in one MEM_WRITE, in clocks and in MB/s at 24 MHz.
TEST(SpiTarget, WriteRate) {
  GV_SEEDED(seed, 41);
  Board b(seed);
  const size_t bytes = 3 * 4 * 65 * 65;
  std::vector<uint8_t> out = b.m.mem_cmd(kMemWrite, 0);
  for (size_t k = 0; k < bytes; ++k) out.push_back(static_cast<uint8_t>(b.rng()));
  const uint64_t start = b.h.cycles;
  b.m.transact(out, 0);
  const uint64_t clocks = b.h.cycles - start;
  for (size_t k = 0; k < bytes; ++k) ASSERT_EQ(b.mem[k], out[4 + k]) << k;
  const double mbs = static_cast<double>(bytes) / (static_cast<double>(clocks) / 24e6) / 1e6;
  std::printf("spi_target x%d, %u-bit port: %zu bytes in %llu clocks (%.2f clocks/byte): %.2f MB/s at 24 MHz, SCK 6 MHz\n",
              kLanes, 8 * kBeat, bytes, static_cast<unsigned long long>(clocks), static_cast<double>(clocks) / bytes, mbs);
  EXPECT_LE(clocks, bytes * 8 / kLanes * 4 + 200) << "one SCK edge per 4 clocks, nothing lost to the memory port";
  EXPECT_EQ(b.m.status(), 0);
}

}  // namespace
}  // namespace gv
