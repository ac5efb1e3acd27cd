// Fuzz target: a whole stream through the host's decoder (the model's StreamDecoder under the
// decoding limits), every output sample touched. The level of detail, 0 to 3, is the input's
// length modulo 4, so the corpus covers every level without decoding each input four times.
#include <stdexcept>

#include "tests/fuzz/fuzz.hpp"

namespace {

struct Touch : gv::FrameConsumer {
  uint64_t sum = 0;
  void frame(const gv::SequenceInfo&, const gv::DecodedFrame& f) override { sum += gv::fuzz::touch(f); }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gv;
  const int lod = static_cast<int>(size % 4);
  Touch t;
  try {
    decode_bytes("fuzz", data, size, lod, fuzz::limits(), t);
  } catch (const std::runtime_error&) {
    // a bad first packet, lod past the levels, or a limit: refused with a message
  }
  return 0;
}
