// repeat_stream: a long one-sequence stream from a short one, for measuring that decoding memory
// does not grow with the number of frames (scripts/memory.sh). The frame packets are repeated K
// times with display indices and references moved on by the frame count each time (every GOP
// starts with an I-frame, so each copy decodes to the same frames); index packets and the footer
// are dropped and the header's frame_count is multiplied by K. Also prints the model decoder's
// workspace for the stream's header.
//   repeat_stream IN.gv K OUT.gv
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "host/io.hpp"
#include "model/bits.hpp"
#include "model/decoder.hpp"

namespace {

void put32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
uint32_t get32(const uint8_t* p) { return p[0] | p[1] << 8 | p[2] << 16 | static_cast<uint32_t>(p[3]) << 24; }

// Recomputes the CRC of the packet at the start of `pk` (type through the last payload byte).
void seal(std::vector<uint8_t>& pk) { put32(pk.data() + pk.size() - 4, gv::crc32(pk.data() + 4, pk.size() - 8)); }

}  // namespace

int main(int argc, char** argv) {
  using namespace gv;
  if (argc != 4) {
    std::fprintf(stderr, "usage: repeat_stream IN.gv K OUT.gv\n");
    return 2;
  }
  try {
    const std::vector<uint8_t> in = read_file(argv[1]);
    const long k = std::strtol(argv[2], nullptr, 10);
    if (k < 1 || k > 100000) throw std::runtime_error("K must be 1..100000");
    check_output(argv[3], {argv[1]}, false);
    std::vector<uint8_t> header;
    std::vector<std::vector<uint8_t>> frames;
    uint32_t count = 0;
    for (PacketReader rd;;) {
      const PacketEvent e = rd.next(in.data() + rd.offset(), in.size() - rd.offset(), true);
      if (e.kind == PacketEvent::kEnd) break;
      if (e.kind != PacketEvent::kPacket) throw std::runtime_error(std::string(argv[1]) + ": a corrupt packet");
      std::vector<uint8_t> pk(in.begin() + static_cast<std::ptrdiff_t>(e.at),
                              in.begin() + static_cast<std::ptrdiff_t>(e.at + e.packet.total_len));
      if (e.packet.type == PacketType::kSequence) {
        if (!header.empty()) throw std::runtime_error("one sequence only");
        SequenceHeader h;
        if (parse_sequence_header(e.packet.payload, e.packet.payload_len, &h) != Status::kOk) throw std::runtime_error("bad header");
        count = h.frame_count;
        const size_t ws = Decoder::workspace_bytes(h, 0);
        std::printf("decoder workspace at %dx%d: %zu bytes, %.1f bytes per grid sample\n", h.n, h.n, ws,
                    static_cast<double>(ws) / (static_cast<double>(h.n) * h.n));
        put32(pk.data() + kPacketHeaderBytes + 38 + h.levels, static_cast<uint32_t>(h.frame_count * k));  // frame_count (§4.1)
        seal(pk);
        header = pk;
      } else if (e.packet.type == PacketType::kFrame) {
        frames.push_back(pk);
      }
    }
    if (header.empty() || count == 0) throw std::runtime_error("no sequence header with a frame count");
    std::vector<uint8_t> out = header;
    for (long c = 0; c < k; ++c)
      for (std::vector<uint8_t> pk : frames) {
        uint8_t* p = pk.data() + kPacketHeaderBytes;  // display_index, ref_display[0], ref_display[1] (§6.1)
        const int fields = 1 + (p[0] >= 1) + (p[0] == 2);  // display, and the references a P or B names
        for (int f = 0; f < fields; ++f) put32(p + 4 + 4 * f, get32(p + 4 + 4 * f) + static_cast<uint32_t>(c) * count);
        seal(pk);
        out.insert(out.end(), pk.begin(), pk.end());
      }
    write_file_atomic(argv[3], out);
    std::printf("%s: %zu frames, %zu bytes\n", argv[3], frames.size() * static_cast<size_t>(k), out.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "repeat_stream: %s\n", e.what());
    return 1;
  }
  return 0;
}
