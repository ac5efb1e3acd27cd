// gv reference model: the original-connectivity layer (docs/bitstream.md §17). A mesh header
// carries the original faces and each original vertex's fixed place in the geometry image; a
// vertex packet after each frame carries every vertex's residual against that frame, in a local
// frame taken from the decoded samples (kernel `vertex`). Everything but the connectivity, which
// Draco's edgebreaker codes, is integer arithmetic on the decoded frame, so every decoder that
// has the frame's samples returns the same vertices.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "decoder.hpp"
#include "syntax.hpp"

namespace gv {

inline constexpr int kMaxUvFrac = 8;                     // vertex places in 2^-U sample, U <= 8
inline constexpr uint32_t kMaxMeshVertices = 1u << 24;
inline constexpr uint32_t kMaxMeshFaces = 1u << 25;
inline constexpr int kUnitFrac = 14;                     // unit vectors of the local frame, Q14
inline constexpr int kVertexFrac = 4;                    // vertex positions, Q4 sample units
inline constexpr uint32_t kMaxVertexStep = 1u << 20;     // residual steps, Q4 sample units
inline constexpr int32_t kMaxResidual = (1 << 20) - 1;   // |quantized residual component|
inline constexpr int kMaxVertexPrefix = 21;              // Exp-Golomb prefix bins of one value

struct MeshHeader {
  uint8_t uv_frac = 4;    // U
  uint32_t vertices = 0;  // V
  std::vector<std::array<uint32_t, 3>> faces;  // original vertex indices, counter-clockwise as given
  std::vector<uint32_t> u, v;  // per vertex: column and row, in units of 2^-U of a full-grid sample
};
// Parses and validates a mesh header payload (§17.1) for a sequence of grid side n.
Status parse_mesh_header(const uint8_t* payload, size_t len, int n, MeshHeader* out);

struct VertexPacket {
  uint32_t display;      // the frame it refines
  bool temporal;         // residuals predicted from the layer of frame `ref`
  uint32_t ref;
  uint32_t step_t;       // tangential step, Q4 sample units
  uint32_t step_n;       // normal step, Q4 sample units
  const uint8_t* payload;
  uint32_t payload_len;
};
Status parse_vertex_packet(const uint8_t* payload, size_t len, VertexPacket* out);

// Kernel `vertex`, first half (§17.3): a vertex's prediction from the decoded frame (bilinear,
// Q4 sample units) and its local frame (Q14 unit vectors: two tangents, then the normal).
struct VertexBasis {
  int64_t p[kChannels];
  int32_t e[3][kChannels];
};
// `plane` is a decoded frame at level of detail `lod`, m x m samples.
VertexBasis vertex_basis(const Sample* const* plane, int m, int lod, uint32_t u, uint32_t v, int uv_frac);
// Second half: the vertex, Q4 sample units, from its basis and quantized local residual q.
void vertex_apply(const VertexBasis& b, const int32_t q[3], uint32_t step_t, uint32_t step_n, int64_t out[kChannels]);
// The prediction of a quantized residual component from the reference layer's (§17.4).
int32_t vertex_predict(int32_t q_ref, uint32_t step_ref, uint32_t step);

// Contexts of the residual coder (§17.4), reset at the start of each vertex packet.
struct VertexContexts {
  uint16_t zero[2][3], sign[2], prefix[2][16], suffix[2][16];
  void reset();
};
// Decodes the 3V quantized residuals of a packet; pred: the 3V predictions (nullptr: zeros).
Status decode_vertex_residuals(const VertexPacket& vp, uint32_t vertices, const int32_t* pred, int32_t* q);

// One frame's original vertices.
struct VertexFrame {
  uint32_t display;
  FrameType type;
  const int64_t* pos;  // 3V, x y z per vertex, Q4 sample units: coordinate (§4.3) of channel c is
                       // (16 origin[c] + pos step[c]) 2^-(exponent + 4)
  uint32_t vertices;
};

// The layer's decoding state for one sequence: the mesh header, the frame awaiting its vertex
// packet, and the layers of the two reference frames (mirroring §12.1's buffer).
class MeshLayer {
 public:
  // A new sequence (no mesh header yet).
  void start(const SequenceHeader& h, int lod);
  Status header(const uint8_t* payload, size_t len);
  bool active() const { return have_; }
  const MeshHeader& mesh() const { return mesh_; }
  // A frame decoded (its planes are needed during this call only).
  void frame(const DecodedFrame& f);
  // A frame decoded without its vertex packet following: display index, or -1.
  long long pending() const { return pending_ ? static_cast<long long>(pdisplay_) : -1; }
  // Gives up waiting for the pending frame's vertex packet (its layer is then missing).
  void clear_pending();
  // The frame's vertex packet. `out` is valid until the next call.
  Status vertices(const uint8_t* payload, size_t len, VertexFrame* out);
  // After a decoding error: no reference layer is trusted until the next I-frame's.
  void drop_references();

 private:
  struct Ref {
    bool valid = false;
    uint32_t display = 0, step_t = 0, step_n = 0;
    std::vector<int32_t> q;
  };
  SequenceHeader seq_{};
  int lod_ = 0;
  MeshHeader mesh_;
  bool have_ = false, pending_ = false;
  uint32_t pdisplay_ = 0;
  FrameType ptype_ = FrameType::kI;
  std::vector<VertexBasis> basis_;
  Ref ref_[2];  // older, newer
  std::vector<int32_t> q_, pred_;
  std::vector<int64_t> pos_;
};

}  // namespace gv
