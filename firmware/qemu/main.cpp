// The firmware's device program on RV32 under QEMU: `qemu-system-riscv32 -M virt -bios none
// -icount shift=0 -semihosting-config enable=on,target=native,arg=STREAM[,arg=LOD[,arg=nomd5]]
// -kernel gv_fw_rv32.elf` (tests/qemu_test.cmake, scripts/mcu_bench.sh).
//
// The USB wire is replaced by semihosting: the main loop reads STREAM 64 bytes at a time into
// the device's bulk OUT whenever the endpoint takes a packet (END_STREAM at the end of the file),
// runs the device's poll() (firmware/device.hpp: one stream packet decoded through the player and
// the software core, firmware/soft_core.hpp, in place of the FPGA) and reads its bulk IN packets,
// reassembling the replies of docs/usb.md. LOD (default 0) and `nomd5` set the options. Output, on
// semihosting's stdout:
//   <display> <md5>                  per FRAME reply, the format of `gv decode --md5`
//   # frame K display D type T firmware N core N
//                                    instructions retired (minstret, exact under -icount) by the
//                                    poll() that decoded the frame: the firmware's (packet framing,
//                                    CRC, parsing, side information, entropy decoding, table and
//                                    buffer set-up, driving the core, the MD5 unless nomd5, the
//                                    replies) apart from the software core's (the FPGA's work)
//   # sequence firmware N core N     the same for a sequence header (weights, member list)
//   # error AT STATUS [skipped]      an ERROR reply
//   # stack B of S                   deepest stack use, bytes (the stack is painted at start)
//   # summary frames F failed E skipped K sequences Q
// Exit status 0 when the stream decoded without a failed packet, 1 otherwise, 2 on a usage or
// file error.
#include <stdio.h>
#include <string.h>

#include "firmware/device.hpp"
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
// enough here for 257² sequences) and the idwt's scratch: the software core's. The device's
// buffers: the stream (the longest packet it takes, 1 MiB, plus one USB packet) and the replies.
constexpr size_t kCoreMem = 12u << 20;
constexpr int kMaxGrid = 257;
constexpr uint16_t kUsbPacket = 64;  // full speed
alignas(8) uint8_t core_mem[kCoreMem];
Coef idwt_tmp[kMaxGrid * kMaxGrid];
uint8_t rx_buf[(1u << 20) + kUsbPacket];
uint8_t tx_buf[64u << 10];

fw::SoftCore core(core_mem, kCoreMem, idwt_tmp, kMaxGrid * kMaxGrid);
uint32_t core_insns = 0;  // retired inside the software core during this poll

const char* type_letter(uint8_t t) { return t == 0 ? "I" : (t == 1 ? "P" : "B"); }
uint32_t u16(const uint8_t* p) { return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8; }
uint32_t u32(const uint8_t* p) { return u16(p) | u16(p + 2) << 16; }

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

// The host side of bulk IN: replies reassembled from packets.
uint8_t in_buf[sizeof tx_buf + 512];
size_t in_have = 0;
bool ended = false;
uint32_t failed = 0, sequences = 0;

// Prints the replies complete in in_buf; `fw`/`hw`: the instructions of the poll before.
void replies(uint32_t fw, uint32_t hw) {
  size_t at = 0;
  while (in_have - at >= fw::usb::kReplyHeader && in_have - at >= fw::usb::kReplyHeader + u16(in_buf + at + 2)) {
    const uint8_t* b = in_buf + at + fw::usb::kReplyHeader;
    switch (in_buf[at]) {
      case fw::usb::kFrame: {
        char hex[33];
        fw::md5_hex(b + 32, hex);
        printf("%lu %s\n# frame %lu display %lu type %s firmware %lu core %lu\n", static_cast<unsigned long>(u32(b + 4)),
               hex, static_cast<unsigned long>(u32(b)), static_cast<unsigned long>(u32(b + 4)), type_letter(b[12]),
               static_cast<unsigned long>(fw), static_cast<unsigned long>(hw));
        break;
      }
      case fw::usb::kSequence:
        ++sequences;
        printf("# sequence firmware %lu core %lu\n", static_cast<unsigned long>(fw), static_cast<unsigned long>(hw));
        break;
      case fw::usb::kError:
        ++failed;
        printf("# error %lu %s%s\n", static_cast<unsigned long>(u32(b)), status_text(static_cast<Status>(b[4])),
               b[5] ? " skipped" : "");
        break;
      case fw::usb::kEnd:
        ended = true;
        printf("# summary frames %lu failed %lu skipped %lu sequences %lu\n", static_cast<unsigned long>(u32(b)),
               static_cast<unsigned long>(u32(b + 4)), static_cast<unsigned long>(u32(b + 8)),
               static_cast<unsigned long>(u32(b + 12)));
        break;
      default: break;
    }
    at += fw::usb::kReplyHeader + u16(in_buf + at + 2);
  }
  memmove(in_buf, in_buf + at, in_have - at);
  in_have -= at;
}

}  // namespace

int main(int argc, char** argv) {
  paint_stack();
  const int lod = argc >= 3 ? argv[2][0] - '0' : 0;
  if (argc < 2 || argc > 4 || (argc >= 3 && (lod < 0 || lod > 9 || argv[2][1] != 0)) ||
      (argc == 4 && strcmp(argv[3], "nomd5") != 0)) {
    printf("usage: gv_fw_rv32 STREAM [LOD [nomd5]] (semihosting arguments)\n");
    return 2;
  }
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
  static fw::Device dev(bus, rx_buf, sizeof rx_buf, tx_buf, sizeof tx_buf, kUsbPacket);
  uint8_t scratch[64];
  const uint16_t options = static_cast<uint16_t>((lod << fw::usb::kLodShift) | (argc == 4 ? fw::usb::kNoMd5 : 0));
  if (dev.control(fw::usb::Setup{fw::usb::kVendorOut, fw::usb::kSetOptions, options, 0, 0}, scratch, sizeof scratch) != 0) {
    printf("SET_OPTIONS stalled\n");
    return 2;
  }
  bool file_done = false;
  for (uint32_t idle = 0; !ended && idle < 1000;) {
    if (!file_done && dev.out_ready()) {
      uint8_t pkt[kUsbPacket];
      const size_t n = fread(pkt, 1, sizeof pkt, in);
      if (n > 0) dev.out(pkt, n);
      if (n < sizeof pkt) {
        file_done = true;
        dev.control(fw::usb::Setup{fw::usb::kVendorOut, fw::usb::kEndStream, 0, 0, 0}, scratch, sizeof scratch);
      }
    }
    core_insns = 0;
    const uint32_t t0 = instret();
    const bool worked = dev.poll();
    const uint32_t spent = instret() - t0;
    for (int n; (n = dev.in(in_buf + in_have)) >= 0;) in_have += static_cast<size_t>(n);
    replies(spent - core_insns, core_insns);
    idle = worked || !file_done ? 0 : idle + 1;  // the device has nothing more to do: a bug
  }
  fclose(in);
  printf("# stack %lu of %lu\n", static_cast<unsigned long>(stack_used()), static_cast<unsigned long>(GV_STACK_BYTES));
  if (!ended) printf("# error: the device stopped before END\n");
  return ended && failed == 0 && sequences > 0 ? 0 : 1;
}
