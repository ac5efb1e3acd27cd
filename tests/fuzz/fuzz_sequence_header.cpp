// Fuzz target: the sequence header (§4): parsing, then, for a header within the fuzz limits,
// the decoder's start (stitch plans and patch weights derived from the sideband) at every level
// of detail.
#include <vector>

#include "model/decoder.hpp"
#include "tests/fuzz/fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gv;
  SequenceHeader h;
  if (parse_sequence_header(data, size, &h) != Status::kOk) return 0;
  const DecodeLimits l = fuzz::limits();
  if (h.n > l.max_grid || setup_work(h) > l.max_setup) return 0;
  static std::vector<uint8_t> ws;
  for (int lod = 0; lod <= h.levels; ++lod) {
    const size_t bytes = Decoder::workspace_bytes(h, lod);
    if (ws.size() < bytes) ws.resize(bytes);
    Decoder d;
    d.start(h, lod, ws.data(), bytes);
  }
  return 0;
}
