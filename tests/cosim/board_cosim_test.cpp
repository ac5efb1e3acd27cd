// Co-simulation of the board top level (rtl/gv_board.sv: SPI target, memory arbiter and SPRAM
// array, the low-area core) under Verilator, through its pins only: an SPI master modelled pin
// by pin (tests/cosim/spi_master.hpp) identifies the core, writes a frame's coefficient planes
// into the SPRAM, programs the registers, waits for the interrupt pin and reads the
// reconstruction back, which must equal the model's (gv::idwt, then saturation to B bits). And
// the firmware itself (firmware/player.hpp over firmware/core_driver.cpp) decodes whole
// streams through the pins, its copy of the memory sent and fetched over SPI, every frame
// equal to the model's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include <filesystem>
#include <map>
#include <string>

#include "Vgv_board.h"
#include "firmware/core_regs.hpp"
#include "firmware/player.hpp"
#include "host/encoder.hpp"
#include "host/export.hpp"
#include "host/io.hpp"
#include "host/prepare.hpp"
#include "model/idwt.hpp"
#include "tests/cosim/harness.hpp"
#include "tests/cosim/seed.hpp"
#include "tests/cosim/spi_master.hpp"
#include "tests/vectors.hpp"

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
  EXPECT_EQ(f::kCapsChanOnly.get(caps), 1u);
  EXPECT_EQ(b.m.status(), 0);
}

// The coefficient planes of a frame as the core reads them (int32, little-endian).
std::vector<uint8_t> coef_bytes(const std::vector<Coef>& c) {
  std::vector<uint8_t> bytes(4 * c.size());
  for (size_t i = 0; i < c.size(); ++i)
    for (int k = 0; k < 4; ++k) bytes[4 * i + k] = static_cast<uint8_t>(static_cast<uint32_t>(c[i]) >> (8 * k));
  return bytes;
}

// Programs channel `chan` of an I-frame, coefficient plane `coef_at` into the plane at `rec_at`
// (no prediction, no stitch), and starts it: the board's core does a channel a START
// (CAPS.CHAN_ONLY).
void start_channel(BoardSim& b, int n, int levels, Filter filter, int depth, uint32_t plane, uint32_t cplane,
                   int chan, uint32_t coef_at, uint32_t rec_at, uint32_t list_at) {
  namespace f = fw::field;
  b.m.reg_write(fw::kGrid, static_cast<uint32_t>(f::kGridM.put(static_cast<uint32_t>(n)) |
                                                 f::kGridLevels.put(static_cast<uint32_t>(levels)) |
                                                 f::kGridFilter.put(static_cast<uint32_t>(filter)) |
                                                 f::kGridBitDepth.put(static_cast<uint32_t>(depth))));
  b.m.reg_write(fw::kOps, static_cast<uint32_t>(f::kOpsOneChan.put(1) | f::kOpsChan.put(static_cast<uint32_t>(chan))));
  b.m.reg_write(fw::kPlane, plane);
  b.m.reg_write(fw::kCplane, cplane);
  b.m.reg_write(fw::kCoef, coef_at);
  b.m.reg_write(fw::kRec, rec_at);
  b.m.reg_write(fw::kStitchList, list_at);
  b.m.reg_write(fw::kStitchCount, 0);
  b.m.reg_write(fw::kCtrl, 1);
  b.irq_seen = false;  // DONE (the pin) of the frame before stays up until START is taken
}

// Waits for the interrupt of the START before, at most `limit` clocks; its clocks by CYCLES.
uint32_t wait_irq(BoardSim& b, uint64_t limit) {
  const uint64_t t0 = b.h.cycles;
  while (!b.irq_seen && b.h.cycles - t0 < limit) b.clock();
  EXPECT_TRUE(b.irq_seen) << "no interrupt";
  EXPECT_EQ(b.m.reg_read(fw::kError), 0u);
  return b.m.reg_read(fw::kCycles);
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
    uint32_t cycles = 0;
    for (int c = 0; c < 3; ++c) {
      start_channel(b, n, levels, filter, depth, plane, cplane, c, coef_at + static_cast<uint32_t>(c) * cplane,
                    rec_at + static_cast<uint32_t>(c) * plane, list_at);
      // While the core runs, the MCU uses the memory too (a scratch area the frame does not
      // touch): the arbiter must keep both sides' data.
      int rounds = 0;
      for (; rounds < 10'000 && !b.irq_seen; ++rounds) {
        std::vector<uint8_t> scratch(1 + b.rng() % 24);
        for (auto& x : scratch) x = static_cast<uint8_t>(b.rng());
        const uint32_t at = 0xC000 + static_cast<uint32_t>(b.rng() % 256);
        b.m.mem_write(at, scratch);
        ASSERT_EQ(b.m.mem_read(at, scratch.size()), scratch) << "scratch at 0x" << std::hex << at;
      }
      EXPECT_GT(rounds, 2) << "the channel ended before the MCU's traffic overlapped it";
      cycles += wait_irq(b, 1'000'000);
    }
    std::printf("board: a %dx%d I-frame (filter %d, %d levels) in %u core clocks\n", n, n, static_cast<int>(filter),
                levels, cycles);
    expect_reconstruction(b, coef, n, levels, filter, depth, rec_at, plane, "the frame");
    EXPECT_EQ(b.m.status(), 0);
  }
}

// The SPI traffic of a frame inside the frame's time: a 65x65 I-frame (6 levels of DD 13/7) is
// decoded, a channel a START, while the MCU writes the next frame's three coefficient planes
// (50 712 B) over SPI into a second coefficient area of the 128 KiB SPRAM, a plane during each
// channel; both frames must come out as the model has them. Prints the clocks from the first
// START until both the frame and the transfer are done.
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
  size_t next_bytes = 0;
  for (int c = 0; c < 3; ++c) {
    b.m.mem_write(coef_at[0] + static_cast<uint32_t>(c) * cplane, coef_bytes(coef[0][c]));
    next_bytes += coef_bytes(coef[1][c]).size();
  }
  ASSERT_EQ(b.m.status(), 0);

  const uint64_t start = b.h.cycles;
  uint64_t spi = 0;
  uint32_t core = 0;
  for (int c = 0; c < 3; ++c) {
    const uint32_t at = static_cast<uint32_t>(c);
    start_channel(b, n, levels, filter, depth, plane, cplane, c, coef_at[0] + at * cplane, rec_at + at * plane, list_at);
    const uint64_t t0 = b.h.cycles;
    b.m.mem_write(coef_at[1] + at * cplane, coef_bytes(coef[1][c]));  // frame 1's plane c meanwhile
    spi += b.h.cycles - t0;
    core += wait_irq(b, 2'000'000);
  }
  const uint64_t both = b.h.cycles - start;
  std::printf("board: a 65x65 I-frame (DD 13/7, 6 levels) in %u core clocks while the next frame's %zu coefficient "
              "bytes arrived over SPI x4 in %llu clocks: both done %llu clocks after the first START, %.1f frames/s at 24 MHz\n",
              core, next_bytes, static_cast<unsigned long long>(spi), static_cast<unsigned long long>(both),
              24e6 / static_cast<double>(both));
  EXPECT_LE(both, 24'000'000u / 30) << "30 frames/s at 24 MHz, the SPI traffic included";
  expect_reconstruction(b, coef[0], n, levels, filter, depth, rec_at, plane, "frame 0");

  for (int c = 0; c < 3; ++c) {
    const uint32_t at = static_cast<uint32_t>(c);
    start_channel(b, n, levels, filter, depth, plane, cplane, c, coef_at[1] + at * cplane, rec_at + at * plane, list_at);
    wait_irq(b, 2'000'000);
  }
  expect_reconstruction(b, coef[1], n, levels, filter, depth, rec_at, plane, "frame 1");
  EXPECT_EQ(b.m.status(), 0);
}

// The model's frames of a stream, in decode order: each frame's three planes.
using Planes = std::vector<std::vector<Sample>>;
std::vector<Planes> model_frames(const std::vector<uint8_t>& stream, int lod) {
  std::vector<Planes> out;
  std::vector<uint8_t> ws;
  struct Ctx {
    std::vector<Planes>* out;
    std::vector<uint8_t>* ws;
  } ctx{&out, &ws};
  StreamSink k;
  k.ctx = &ctx;
  k.sequence = [](void* c, const SequenceHeader&, size_t, size_t bytes, uint8_t** w) {
    std::vector<uint8_t>& v = *static_cast<Ctx*>(c)->ws;
    v.assign(bytes, 0);
    *w = v.data();
    return Status::kOk;
  };
  k.frame = [](void* c, const DecodedFrame& f, size_t) {
    Planes p;
    for (int ch = 0; ch < 3; ++ch) p.emplace_back(f.plane[ch], f.plane[ch] + static_cast<size_t>(f.n) * f.n);
    static_cast<Ctx*>(c)->out->push_back(std::move(p));
  };
  StreamDecoder d(lod, k);
  d.feed(stream.data(), stream.size(), true);
  return out;
}

// The firmware's view of the board (fw::CoreBus): registers over REG_WRITE and REG_READ, the
// interrupt pin for completion, and the memory the core reads and writes behind MEM_WRITE and
// MEM_READ: the firmware keeps its copy in `mirror` and puts what it wrote, gets what it reads.
// Counts the clocks the transfers take. With `oracle` (the model's frames in decode order) a get
// costs nothing: the firmware's copy of each plane it fetches (in order, three a frame) is the
// model's, so a frame's clocks are those of everything but its read-back.
struct BoardBus {
  BoardSim& b;
  std::vector<uint64_t> mirror;
  const std::vector<Planes>* oracle = nullptr;
  size_t gets = 0;
  uint64_t put_bytes = 0, get_bytes = 0, get_clocks = 0;
  explicit BoardBus(BoardSim& sim, size_t bytes) : b(sim), mirror((bytes + 7) / 8) {}
  uint8_t* mem() { return reinterpret_cast<uint8_t*>(mirror.data()); }
  fw::CoreBus bus() {
    fw::CoreBus x;
    x.ctx = this;
    x.write = [](void* c, uint32_t reg, uint32_t v) {
      BoardBus& m = *static_cast<BoardBus*>(c);
      m.b.m.reg_write(static_cast<uint8_t>(reg), v);
      if (reg == fw::kCtrl) m.b.irq_seen = false;  // the pin of the START before is down once it is taken
    };
    x.read = [](void* c, uint32_t reg) { return static_cast<BoardBus*>(c)->b.m.reg_read(static_cast<uint8_t>(reg)); };
    x.wait = [](void* c) {
      BoardSim& s = static_cast<BoardBus*>(c)->b;
      for (uint64_t t0 = s.h.cycles; !s.irq_seen && s.h.cycles - t0 < 4'000'000;) s.clock();
      return s.irq_seen;
    };
    x.mem = mem();
    x.mem_len = mirror.size() * 8;
    x.put = [](void* c, uint32_t at, size_t len) {
      BoardBus& m = *static_cast<BoardBus*>(c);
      m.b.m.mem_write(at, std::vector<uint8_t>(m.mem() + at, m.mem() + at + len));
      m.put_bytes += len;
    };
    x.get = [](void* c, uint32_t at, size_t len) {
      BoardBus& m = *static_cast<BoardBus*>(c);
      const size_t k = m.gets++;
      if (m.oracle) {
        const std::vector<Sample>& p = m.oracle->at(k / 3)[k % 3];
        ASSERT_EQ(len, 2 * p.size());
        std::memcpy(m.mem() + at, p.data(), len);
        return;
      }
      const uint64_t t0 = m.b.h.cycles;
      const std::vector<uint8_t> got = m.b.m.mem_read(at, len);
      std::copy(got.begin(), got.end(), m.mem() + at);
      m.get_bytes += len;
      m.get_clocks += m.b.h.cycles - t0;
    };
    return x;
  }
};

// A stream through the firmware and the board: each frame's display and MD5, its type and the
// clocks it took on the board from the end of the frame before (its registers, tables and
// coefficients over SPI, the core, and the frame read back, counted apart).
struct BoardRun {
  std::string md5;
  std::vector<std::string> errors;
  struct Frame {
    char type;
    uint64_t clocks, read_back, core;  // core: the sum of its STARTs' CYCLES
  };
  std::vector<Frame> frames;
};

BoardRun play_on_board(const std::vector<uint8_t>& stream, int lod, uint32_t seed,
                       const std::vector<Planes>* oracle = nullptr) {
  BoardSim b(seed);
  struct Ctx {
    BoardRun r;
    BoardBus* bus = nullptr;
    std::unique_ptr<BoardBus> owned;
    BoardSim* sim = nullptr;
    fw::Player* player = nullptr;
    const std::vector<Planes>* oracle = nullptr;
    uint64_t t = 0, got = 0;
  } ctx;
  ctx.sim = &b;
  ctx.oracle = oracle;
  StreamSink k;
  k.ctx = &ctx;
  k.sequence = [](void* c, const SequenceHeader&, size_t, size_t bytes, uint8_t** ws) {
    Ctx& x = *static_cast<Ctx*>(c);
    x.owned = std::make_unique<BoardBus>(*x.sim, bytes);  // the firmware's copy of the memory
    x.bus = x.owned.get();
    x.bus->oracle = x.oracle;
    x.player->decoder().attach(x.bus->bus());
    *ws = x.bus->mem();
    return Status::kOk;
  };
  k.frame = [](void* c, const DecodedFrame& f, size_t) {
    Ctx& x = *static_cast<Ctx*>(c);
    uint8_t d[16];
    fw::frame_md5(f, d);
    char hex[33];
    for (int i = 0; i < 16; ++i) std::snprintf(hex + 2 * i, 3, "%02x", d[i]);
    x.r.md5 += std::to_string(f.display) + " " + hex + "\n";
    const uint64_t now = x.sim->h.cycles;
    x.r.frames.push_back({"IPB"[static_cast<int>(f.type)], now - x.t, x.bus->get_clocks - x.got,
                          x.player->decoder().driver().cycles().total});
    x.t = now;
    x.got = x.bus->get_clocks;
  };
  k.error = [](void* c, size_t at, Status st, bool skipped) {
    static_cast<Ctx*>(c)->r.errors.push_back(std::to_string(at) + (skipped ? " skipped " : " ") + status_text(st));
  };
  fw::Player p(lod, k);
  ctx.player = &p;
  p.decoder().attach(fw::CoreBus{});  // until the sequence header grants the memory
  // The sequence's set-up (the weights and the member list over SPI) is not a frame's: the first
  // frame is timed from the end of its packet's sequence set-up, approximated here by the start.
  p.feed(stream.data(), stream.size(), true);
  return ctx.r;
}

// Every conformance vector the board's core takes (65x65 at most, 16 patches at most) through
// the firmware and the board's pins: every frame's MD5 is the recorded one.
TEST(Board, TheFirmwareDecodesEveryVectorThroughThePins) {
  GV_SEEDED(seed, 54);
  int lists = 0;
  for (const test::Md5List& l : test::md5_lists()) {
    const BoardRun r = play_on_board(read_file(l.stream.string()), l.lod, seed);
    const std::string name = l.stream.filename().string() + " lod " + std::to_string(l.lod);
    if (!r.errors.empty() && r.errors[0].find(status_text(Status::kLimitExceeded)) != std::string::npos) {
      std::printf("board: %s is beyond the board's core (%s)\n", name.c_str(), r.errors[0].c_str());
      continue;
    }
    ++lists;
    EXPECT_TRUE(r.errors.empty()) << name << ": " << (r.errors.empty() ? "" : r.errors[0]);
    EXPECT_EQ(r.md5, test::slurp(l.md5)) << name;
  }
  EXPECT_GE(lists, 7);
}

// Real cowheavy frames at 65x65 (16 patches, local transforms and blends) through the firmware
// and the pins, equal to the model's, and the board's frame rate with the SPI traffic of each
// frame's coefficients and tables (the coefficients of a channel sent while the core predicts
// it; a second run in which the read-back costs nothing), and with the frame read back as well
// (a channel while the core predicts the next).
TEST(Board, RealCowheavyFramesAt65ThroughThePinsAt30FramesPerSecond) {
  const std::filesystem::path d = std::filesystem::path(GV_SOURCE_DIR) / ".." / "shared" / "data" / "cowheavy";
  if (!std::filesystem::exists(d)) GTEST_SKIP() << "../shared/data not present (a fresh clone has no shared data)";
  GV_SEEDED(seed, 55);
  std::vector<std::string> files = frame_files(d.string());
  files.resize(12);
  PrepareOptions opt;
  opt.gim.n = 65;
  EncodeConfig c;
  c.n = 65;
  c.frames = 12;
  c.gop = 6;
  c.bframes = 1;
  c.patches = 4;
  c.bpv = 4;
  c.vertices = 2904;
  const std::vector<uint8_t> s = encode_video(prepare(load_frames(files, "cowheavy"), opt).video, c).stream;
  std::string want;
  for (const auto& [disp, md5] : decode_frames("cowheavy", s).md5) want += std::to_string(disp) + " " + md5 + "\n";
  {  // the board's buffers for this sequence: the channel plan in the 128 KiB SPRAM
    PacketReader reader;
    const PacketEvent e = reader.next(s.data(), s.size(), true);
    SequenceHeader h{};
    ASSERT_EQ(e.kind, PacketEvent::kPacket);
    ASSERT_EQ(parse_sequence_header(e.packet.payload, e.packet.payload_len, &h), Status::kOk);
    const fw::CoreMemory p = fw::CoreDriver::memory_plan(h, 0, fw::CorePlan::kChannel, true);
    const fw::CoreMemory f = fw::CoreDriver::memory_plan(h, 0, fw::CorePlan::kFrame, true);
    std::printf("board: cowheavy 65x65, %d patches: the channel plan's buffers take %zu B of the SPRAM's 131072 "
                "(frames and a prediction plane %zu, a coefficient plane %zu, weights %zu, one channel's tables %zu, "
                "member list %zu); the frame plan's would take %zu\n",
                patch_count(h), p.total, p.frames, p.coefficients, p.weights, p.tables, p.list, f.total);
    EXPECT_LE(p.total, 128u * 1024);
  }
  const BoardRun r = play_on_board(s, 0, seed);
  ASSERT_TRUE(r.errors.empty()) << r.errors[0];
  EXPECT_EQ(r.md5, want);
  ASSERT_EQ(r.frames.size(), 12u);
  const std::vector<Planes> oracle = model_frames(s, 0);
  const BoardRun q = play_on_board(s, 0, seed, &oracle);  // the same without the read-back's traffic
  ASSERT_TRUE(q.errors.empty()) << q.errors[0];
  EXPECT_EQ(q.md5, want);
  ASSERT_EQ(q.frames.size(), 12u);
  std::map<char, std::pair<uint64_t, uint64_t>> worst;  // per type: the slowest frame, with and without its read-back
  for (size_t k = 1; k < r.frames.size(); ++k) {  // frame 0 carries the sequence's set-up
    std::printf("board: cowheavy frame %zu (%c): %llu clocks (%llu of them reading it back, some while the core "
                "predicts), %llu without the read-back, the core busy %llu\n", k, r.frames[k].type,
                static_cast<unsigned long long>(r.frames[k].clocks), static_cast<unsigned long long>(r.frames[k].read_back),
                static_cast<unsigned long long>(q.frames[k].clocks), static_cast<unsigned long long>(q.frames[k].core));
    auto& w = worst[r.frames[k].type];
    w.first = std::max(w.first, r.frames[k].clocks);
    w.second = std::max(w.second, q.frames[k].clocks);
  }
  for (const auto& [type, w] : worst) {
    std::printf("board: cowheavy 65x65 %c-frames through the firmware and the pins: %llu clocks with the "
                "coefficients' SPI traffic (%.1f frames/s at 24 MHz), %llu with the frame read back too (%.1f frames/s)\n",
                type, static_cast<unsigned long long>(w.second), 24e6 / static_cast<double>(w.second),
                static_cast<unsigned long long>(w.first), 24e6 / static_cast<double>(w.first));
    EXPECT_LE(w.second, 24'000'000u / 30) << type << "-frames: 30 frames/s at 24 MHz, the SPI traffic included";
  }
  EXPECT_EQ(worst.size(), 3u) << "I, P and B frames";
}

}  // namespace
}  // namespace gv
