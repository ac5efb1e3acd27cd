// gv encoder half of the original-connectivity layer (docs/bitstream.md §17): the mesh header
// (Draco's edgebreaker for the faces) and the vertex packet's residual coder, the exact dual of
// decode_vertex_residuals.
#pragma once

#include <vector>

#include "vertex.hpp"

namespace gv {

// The mesh header payload of `h` (faces, places, U). Throws std::runtime_error if Draco fails.
std::vector<uint8_t> write_mesh_payload(const MeshHeader& h);

// A vertex packet payload: the 3V residuals d = q - prediction, coded as §17.4 reads them.
std::vector<uint8_t> write_vertex_payload(const VertexPacket& fields, const std::vector<int32_t>& d);

}  // namespace gv
