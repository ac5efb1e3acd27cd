// Fuzz target: packet framing (§3, §13): parse_packet at every offset and the incremental
// PacketReader fed in chunks whose sizes come from the input, against the whole-buffer reader.
#include <cstdlib>
#include <vector>

#include "model/decoder.hpp"
#include "model/syntax.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gv;
  for (size_t i = 0; i < size; ++i) {
    Packet p;
    if (parse_packet(data + i, size - i, &p) == Status::kOk &&
        (p.payload < data + i || p.payload + p.payload_len > data + size || p.total_len > size - i))
      std::abort();
  }
  std::vector<size_t> whole;
  PacketReader a(1u << 16);
  for (;;) {
    const PacketEvent e = a.next(data + a.offset(), size - a.offset(), true);
    if (e.kind == PacketEvent::kEnd) break;
    whole.push_back(e.at * 4 + e.kind);
  }
  PacketReader b(1u << 16);
  std::vector<size_t> chunked;
  size_t have = 0;  // bytes handed over so far
  for (size_t k = 0;; ++k) {
    const size_t step = 1 + (size ? data[k % size] % 17 : 0);
    have = std::min(size, std::max(have + step, b.offset() + (b.need() > 64 ? b.need() : 0)));
    const PacketEvent e = b.next(data + b.offset(), have - b.offset(), have == size);
    if (e.kind == PacketEvent::kEnd) break;
    if (e.kind != PacketEvent::kNeedMore) chunked.push_back(e.at * 4 + e.kind);
    if (b.offset() > size) std::abort();
  }
  if (whole != chunked) std::abort();
  return 0;
}
