// Fuzz target: the original-connectivity layer (docs/bitstream.md §17) without the packets' CRCs
// in the way. The input is a mesh header payload (its length in the first two bytes) and then
// vertex packet payloads (each after a two-byte length), decoded against a fixed smooth 33x33
// frame at the level of detail the third byte picks: Draco's decoder, the places, the residual
// coder, the references and kernel `vertex` all see hostile bytes.
#include <cmath>
#include <vector>

#include "model/vertex.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gv;
  if (size < 3) return 0;
  const size_t mlen = std::min<size_t>(size - 3, data[0] | (size_t{data[1]} << 8));
  const int lod = data[2] % 3;
  SequenceHeader h{};
  h.n = 33;
  h.levels = 4;
  MeshLayer layer;
  layer.start(h, lod);
  if (layer.header(data + 3, mlen) != Status::kOk) return 0;
  const int m = (33 - 1) / (1 << lod) + 1;
  std::vector<Sample> plane[kChannels];
  for (int c = 0; c < kChannels; ++c) {
    plane[c].resize(static_cast<size_t>(m) * m);
    for (int r = 0; r < m; ++r)
      for (int k = 0; k < m; ++k)
        plane[c][static_cast<size_t>(r) * m + k] =
            static_cast<Sample>(20000 * std::sin(0.1 * (r + 2 * c) + 0.05 * k * (c + 1)));
  }
  size_t at = 3 + mlen;
  uint64_t sum = 0;
  for (uint32_t f = 0; at + 2 <= size && f < 8; ++f) {
    const size_t len = std::min<size_t>(size - at - 2, data[at] | (size_t{data[at + 1]} << 8));
    const uint8_t* p = data + at + 2;
    at += 2 + len;
    DecodedFrame df{};
    df.display = len >= 4 ? (p[0] | (uint32_t{p[1]} << 8) | (uint32_t{p[2]} << 16) | (uint32_t{p[3]} << 24)) : f;
    df.type = f == 0 ? FrameType::kI : (f % 3 == 2 ? FrameType::kB : FrameType::kP);
    df.n = m;
    for (int c = 0; c < kChannels; ++c) df.plane[c] = plane[c].data();
    layer.frame(df);
    VertexFrame v;
    if (layer.vertices(p, len, &v) == Status::kOk)
      for (size_t i = 0; i < size_t{v.vertices} * 3; ++i) sum += static_cast<uint64_t>(v.pos[i]);
  }
  return static_cast<int>(sum & 0);
}
