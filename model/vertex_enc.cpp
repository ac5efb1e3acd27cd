// gv encoder half of the original-connectivity layer (docs/bitstream.md §17).
#include "vertex_enc.hpp"

#include <draco/compression/encode.h>
#include <draco/core/encoder_buffer.h>
#include <draco/mesh/mesh.h>

#include <stdexcept>

#include "bits_enc.hpp"
#include "entropy_enc.hpp"

namespace gv {

std::vector<uint8_t> write_mesh_payload(const MeshHeader& h) {
  draco::Mesh m;
  m.set_num_points(h.vertices);
  // The original index rides as the position, so the decoder recovers the order edgebreaker
  // changes; the place in the plane as texture coordinates, predicted across the mesh.
  draco::GeometryAttribute id, uv;
  id.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_INT32, false, 12, 0);
  uv.Init(draco::GeometryAttribute::TEX_COORD, nullptr, 2, draco::DT_INT32, false, 8, 0);
  const int ia = m.AddAttribute(id, true, h.vertices), ua = m.AddAttribute(uv, true, h.vertices);
  for (uint32_t i = 0; i < h.vertices; ++i) {
    const int32_t a[3] = {static_cast<int32_t>(i), 0, 0};
    const int32_t t[2] = {static_cast<int32_t>(h.u[i]), static_cast<int32_t>(h.v[i])};
    m.attribute(ia)->SetAttributeValue(draco::AttributeValueIndex(i), a);
    m.attribute(ua)->SetAttributeValue(draco::AttributeValueIndex(i), t);
  }
  for (const auto& f : h.faces) m.AddFace({draco::PointIndex(f[0]), draco::PointIndex(f[1]), draco::PointIndex(f[2])});
  draco::Encoder e;
  e.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
  e.SetSpeedOptions(0, 0);
  draco::EncoderBuffer b;
  const draco::Status st = e.EncodeMeshToBuffer(m, &b);
  if (!st.ok()) throw std::runtime_error(std::string("mesh header: Draco: ") + st.error_msg());
  ByteWriter w;
  w.u8(1);
  w.u8(h.uv_frac);
  w.u32(h.vertices);
  w.u32(static_cast<uint32_t>(h.faces.size()));
  std::vector<uint8_t> out = w.data();
  out.insert(out.end(), reinterpret_cast<const uint8_t*>(b.data()), reinterpret_cast<const uint8_t*>(b.data()) + b.size());
  return out;
}

std::vector<uint8_t> write_vertex_payload(const VertexPacket& f, const std::vector<int32_t>& d) {
  RangeEncoder re;
  VertexContexts cx;
  cx.reset();
  int32_t prev[3] = {0, 0, 0};
  for (size_t i = 0; i < d.size(); i += 3)
    for (int c = 0; c < 3; ++c) {
      const int k = c < 2 ? 0 : 1;
      const int64_t v = d[i + c];
      const int ctx = static_cast<int>(std::min<int64_t>(prev[c] < 0 ? -int64_t{prev[c]} : prev[c], 2));
      re.bin(&cx.zero[k][ctx], v != 0);
      if (v != 0) {
        re.bin(&cx.sign[k], v < 0);
        const int64_t a = (v < 0 ? -v : v) - 1;  // Exp-Golomb order 0 of |d| - 1
        int z = 0;
        while ((a + 1) >> (z + 1)) ++z;
        if (z > kMaxVertexPrefix) throw std::runtime_error("vertex packet: residual out of range");
        for (int j = 0; j < z; ++j) re.bin(&cx.prefix[k][std::min(j, 15)], 1);
        re.bin(&cx.prefix[k][std::min(z, 15)], 0);
        const int64_t rest = a + 1 - (int64_t{1} << z);
        for (int j = z - 1; j >= 0; --j) re.bin(&cx.suffix[k][std::min(z, 15)], (rest >> j) & 1);
      }
      prev[c] = d[i + c];
    }
  const std::vector<uint8_t> pay = re.finish();
  ByteWriter w;
  w.u32(f.display);
  w.u8(f.temporal ? 1 : 0);
  w.u32(f.ref);
  w.u32(f.step_t);
  w.u32(f.step_n);
  w.u32(static_cast<uint32_t>(pay.size()));
  std::vector<uint8_t> out = w.data();
  out.insert(out.end(), pay.begin(), pay.end());
  return out;
}

}  // namespace gv
