// The firmware on RV32 under QEMU: `qemu-system-riscv32 -M virt -bios none -icount shift=0
// -semihosting-config enable=on,target=native,arg=STREAM[,arg=LOD] -kernel gv_fw_rv32.elf`.
//
// Reads STREAM over semihosting in 4 KiB pieces into a bounded buffer, as a device receives a
// stream, and decodes it with the firmware's player over the software core (firmware/
// soft_core.hpp) in place of the FPGA. Output, on semihosting's stdout:
//   <display> <md5>                  per decoded frame, the format of `gv decode --md5`
//   # frame K display D type T firmware N md5 N core N first 0|1
//                                    instructions retired (minstret, exact under -icount) by the
//                                    firmware (packet framing, CRC, parsing, side information,
//                                    entropy decoding, table and buffer set-up, driving the core),
//                                    by the frame's MD5, and by the software core (what the FPGA
//                                    does on a board); first = 1 on a sequence's first frame,
//                                    whose firmware count includes the sequence's set-up
//   # error AT STATUS                a packet that failed, or was skipped until the next I-frame
//   # stack B of S                   deepest stack use, bytes (the stack is painted at start)
//   # summary frames F errors E skipped K sequences Q
// Exit status 0 when the stream decoded without a failed packet, 1 otherwise, 2 on a usage or
// file error.
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/player.hpp"
#include "firmware/soft_core.hpp"

namespace {

using namespace gv;

inline uint32_t instret() {
  uint32_t v;
  // csrr v, minstret (0xB02), spelled out: Debian's GCC 12 multilibs have no _zicsr variant.
  __asm__ volatile(".insn i 0x73, 2, %0, x0, -1278" : "=r"(v));
  return v;
}

// The board's memory the core shares with the firmware (the UP5K's SPRAM on a board; large
// enough here for 257² sequences), the idwt's scratch, and the stream buffer: a packet must fit
// whole (a longer one is corrupt, kLimitExceeded), and bytes arrive 4 KiB at a time.
constexpr size_t kCoreMem = 12u << 20;
constexpr int kMaxGrid = 257;
constexpr size_t kMaxPacket = 1u << 20;
constexpr size_t kPiece = 4096;
alignas(8) uint8_t core_mem[kCoreMem];
Coef idwt_tmp[kMaxGrid * kMaxGrid];
uint8_t stream_buf[kMaxPacket + kPiece];

fw::SoftCore core(core_mem, kCoreMem, idwt_tmp, kMaxGrid * kMaxGrid);
uint32_t core_insns = 0;  // retired inside the software core since the last frame

const char* type_letter(FrameType t) { return t == FrameType::kI ? "I" : (t == FrameType::kP ? "P" : "B"); }

struct Run {
  fw::Player* player = nullptr;
  uint32_t frames = 0;
  uint32_t mark = 0;        // minstret at the end of the last frame's report
  bool first = true;        // the next frame is its sequence's first
};

extern "C" char __stack[];  // the stack's top (picolibc.ld)

// Paints the stack below the caller's frame; stack_used() finds the deepest word overwritten.
constexpr uint32_t kPaint = 0xA5A5A5A5u;
__attribute__((noinline)) void paint_stack() {
  volatile uint32_t* p = reinterpret_cast<uint32_t*>(__stack - GV_STACK_BYTES);
  uint32_t* sp = reinterpret_cast<uint32_t*>(__builtin_frame_address(0)) - 64;
  while (p < sp) *p++ = kPaint;
}
size_t stack_used() {
  const uint32_t* p = reinterpret_cast<uint32_t*>(__stack - GV_STACK_BYTES);
  const uint32_t* top = reinterpret_cast<uint32_t*>(__stack);
  while (p < top && *p == kPaint) ++p;
  return static_cast<size_t>(reinterpret_cast<const char*>(top) - reinterpret_cast<const char*>(p));
}

}  // namespace

int main(int argc, char** argv) {
  paint_stack();
  if (argc < 2 || argc > 3) {
    printf("usage: gv_fw_rv32 STREAM [LOD] (semihosting arguments)\n");
    return 2;
  }
  const int lod = argc == 3 ? atoi(argv[2]) : 0;
  FILE* in = fopen(argv[1], "rb");
  if (!in) {
    printf("%s: cannot open\n", argv[1]);
    return 2;
  }

  // The core's bus, with the instructions of each START (the frame's work on the FPGA) counted
  // apart from the firmware's.
  fw::CoreBus bus = core.bus();
  bus.write = [](void*, uint32_t reg, uint32_t v) {
    const uint32_t t0 = instret();
    core.write(reg, v);
    if (reg == fw::kCtrl) core_insns += instret() - t0;
  };

  Run run;
  StreamSink sink;
  sink.ctx = &run;
  sink.sequence = [](void* c, const SequenceHeader&, size_t, size_t bytes, uint8_t** ws) {
    Run* r = static_cast<Run*>(c);
    const fw::CoreBus& b = r->player->decoder().bus();
    if (bytes > b.mem_len) return Status::kWorkspaceTooSmall;
    *ws = b.mem;
    r->first = true;
    return Status::kOk;
  };
  sink.frame = [](void* c, const DecodedFrame& f, size_t) {
    Run* r = static_cast<Run*>(c);
    const uint32_t t0 = instret();
    uint8_t d[16];
    fw::frame_md5(f, d);
    const uint32_t t1 = instret();
    char hex[33];
    fw::md5_hex(d, hex);
    const uint32_t firmware = t0 - r->mark - core_insns;
    printf("%u %s\n# frame %u display %u type %s firmware %lu md5 %lu core %lu first %d\n", static_cast<unsigned>(f.display),
           hex, static_cast<unsigned>(r->frames), static_cast<unsigned>(f.display), type_letter(f.type),
           static_cast<unsigned long>(firmware), static_cast<unsigned long>(t1 - t0),
           static_cast<unsigned long>(core_insns), r->first ? 1 : 0);
    ++r->frames;
    r->first = false;
    core_insns = 0;
    r->mark = instret();
  };
  sink.error = [](void* c, size_t at, Status s, bool skipped) {
    Run* r = static_cast<Run*>(c);
    printf("# error %lu %s%s\n", static_cast<unsigned long>(at), skipped ? "skipped: " : "", status_text(s));
    core_insns = 0;
    r->mark = instret();
  };

  static fw::Player player(lod, sink, kMaxPacket);
  run.player = &player;
  player.decoder().attach(bus);
  run.mark = instret();
  size_t have = 0;  // bytes in stream_buf, from player.offset() on
  bool eof = false;
  while (!player.ended()) {
    // Top the buffer up by a piece, unless the player is waiting for more than it can hold.
    if (!eof && have + kPiece <= sizeof stream_buf) {
      const size_t n = fread(stream_buf + have, 1, kPiece, in);
      have += n;
      eof = n < kPiece;
      if (n == kPiece && have < player.need()) continue;
    }
    const size_t used = player.feed(stream_buf, have, eof);
    memmove(stream_buf, stream_buf + used, have - used);
    have -= used;
    if (!eof && used == 0 && have + kPiece > sizeof stream_buf) {
      printf("# error %lu a packet longer than the device's buffer\n", static_cast<unsigned long>(player.offset()));
      break;  // cannot happen: the player's max_packet is the buffer's size
    }
  }
  fclose(in);
  const StreamSummary& s = player.summary();
  printf("# stack %lu of %lu\n", static_cast<unsigned long>(stack_used()), static_cast<unsigned long>(GV_STACK_BYTES));
  printf("# summary frames %lu errors %lu skipped %lu sequences %lu\n", static_cast<unsigned long>(s.frames),
         static_cast<unsigned long>(s.errors), static_cast<unsigned long>(s.skipped),
         static_cast<unsigned long>(s.sequences));
  return s.errors == 0 && s.sequences > 0 ? 0 : 1;
}
