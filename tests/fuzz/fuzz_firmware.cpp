// Fuzz target: the firmware's frame path (firmware/core_driver): every sequence header and frame
// packet of the input through CoreDriver over a bus whose core finishes at once, so the
// firmware's parsing, entropy decoding, table writes and buffer plan see hostile input.
#include <vector>

#include "firmware/core_driver.hpp"
#include "model/decoder.hpp"
#include "tests/fuzz/fuzz.hpp"

namespace {

struct Bus {
  std::vector<uint8_t> mem;
  uint32_t reg[64] = {};
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gv;
  static Bus bus;
  fw::CoreBus b;
  b.ctx = &bus;
  b.write = [](void* c, uint32_t r, uint32_t v) {
    if (r / 4 < 64) static_cast<Bus*>(c)->reg[r / 4] = v;
  };
  // The core answers its ID, is never busy and reports no error or cycles.
  b.read = [](void*, uint32_t r) -> uint32_t { return r == fw::kId ? fw::kCoreId : 0; };
  b.wait = [](void*) { return true; };
  fw::CoreDriver drv;
  PacketReader rd;
  const DecodeLimits l = fuzz::limits();
  int frames = 0;
  for (int packets = 0; packets < 64 && frames < static_cast<int>(l.max_frames); ++packets) {
    const PacketEvent e = rd.next(data + rd.offset(), size - rd.offset(), true);
    if (e.kind == PacketEvent::kEnd) break;
    if (e.kind != PacketEvent::kPacket) {
      drv.reset_references();
      continue;
    }
    if (e.packet.type == PacketType::kSequence) {
      SequenceHeader h;
      if (parse_sequence_header(e.packet.payload, e.packet.payload_len, &h) != Status::kOk || h.n > l.max_grid ||
          setup_work(h) > l.max_setup)
        continue;
      const int lod = static_cast<int>(size % (h.levels + 1));
      const size_t bytes = fw::CoreDriver::memory_bytes(h, lod);
      if (bus.mem.size() < bytes) bus.mem.resize(bytes);
      b.mem = bus.mem.data();
      b.mem_len = bytes;
      drv.start(h, lod, b);
    } else if (e.packet.type == PacketType::kFrame && drv.started()) {
      DecodedFrame f;
      ++frames;
      if (drv.decode_frame(e.packet.payload, e.packet.payload_len, &f) == Status::kOk) fuzz::touch(f);
    }
  }
  return 0;
}
