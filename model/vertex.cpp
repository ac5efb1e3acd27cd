// gv reference model: the original-connectivity layer (docs/bitstream.md §17).
#include "vertex.hpp"

#include <draco/compression/decode.h>
#include <draco/mesh/mesh.h>

#include <algorithm>
#include <memory>

#include "bits.hpp"
#include "entropy.hpp"

namespace gv {

namespace {

// (x + 2^(k-1)) >> k: round half up of x / 2^k (§1's floor shift).
int64_t round_shift(int64_t x, int k) { return k == 0 ? x : (x + (int64_t{1} << (k - 1))) >> k; }

// floor(sqrt(x)), exact.
uint64_t isqrt(uint64_t x) {
  uint64_t r = 0, bit = uint64_t{1} << 62;
  while (bit > x) bit >>= 2;
  while (bit) {
    if (x >= r + bit) {
      x -= r + bit;
      r = (r >> 1) + bit;
    } else {
      r >>= 1;
    }
    bit >>= 2;
  }
  return r;
}

int64_t floor_div(int64_t a, int64_t b) {  // b > 0
  const int64_t q = a / b;
  return (a % b != 0 && a < 0) ? q - 1 : q;
}

// §17.3 unit(a): a scaled to length 2^14, each component rounded; false for a = 0.
bool unit(const int64_t a_in[3], int32_t out[3]) {
  int64_t a[3] = {a_in[0], a_in[1], a_in[2]};
  auto top = [&] {
    int64_t m = 0;
    for (int64_t x : a) m = std::max(m, x < 0 ? -x : x);
    return m;
  };
  if (top() == 0) return false;
  // Scaled to 2^29 <= max |a_c| < 2^30 first, so the length is exact to 2^-29 and a.a < 2^62.
  while (top() >= (int64_t{1} << 30))
    for (int64_t& x : a) x >>= 1;
  while (top() < (int64_t{1} << 29))
    for (int64_t& x : a) x *= 2;
  const uint64_t len = isqrt(static_cast<uint64_t>(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]));
  for (int c = 0; c < 3; ++c)
    out[c] = static_cast<int32_t>(floor_div(a[c] * (int64_t{1} << (kUnitFrac + 1)) + static_cast<int64_t>(len),
                                            2 * static_cast<int64_t>(len)));
  return true;
}

}  // namespace

Status parse_mesh_header(const uint8_t* payload, size_t len, int n, MeshHeader* out) {
  ByteReader r(payload, len);
  const uint8_t version = r.u8();
  const uint8_t uv_frac = r.u8();
  const uint32_t nv = r.u32(), nf = r.u32();
  if (!r.ok()) return Status::kTruncated;
  if (version != 1) return Status::kBadVersion;
  if (uv_frac > kMaxUvFrac || nv < 3 || nv > kMaxMeshVertices || nf < 1 || nf > kMaxMeshFaces) return Status::kBadMesh;
  draco::DecoderBuffer buf;
  buf.Init(reinterpret_cast<const char*>(r.here()), r.remaining());
  draco::Decoder dec;
  auto res = dec.DecodeMeshFromBuffer(&buf);
  if (!res.ok()) return Status::kBadMesh;
  const std::unique_ptr<draco::Mesh> m = std::move(res).value();
  if (!m || m->num_points() != nv || m->num_faces() != nf) return Status::kBadMesh;
  const draco::PointAttribute* id = m->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  const draco::PointAttribute* uv = m->GetNamedAttribute(draco::GeometryAttribute::TEX_COORD);
  if (!id || !uv || id->data_type() != draco::DT_INT32 || id->num_components() != 3 ||
      uv->data_type() != draco::DT_INT32 || uv->num_components() != 2)
    return Status::kBadMesh;
  const int64_t uv_max = static_cast<int64_t>(n - 1) << uv_frac;
  std::vector<uint32_t> index(nv);
  out->uv_frac = uv_frac;
  out->vertices = nv;
  out->u.assign(nv, 0);
  out->v.assign(nv, 0);
  std::vector<char> seen(nv, 0);
  for (uint32_t p = 0; p < nv; ++p) {
    int32_t a[3], t[2];
    if (!id->ConvertValue<int32_t>(id->mapped_index(draco::PointIndex(p)), 3, a) ||
        !uv->ConvertValue<int32_t>(uv->mapped_index(draco::PointIndex(p)), 2, t))
      return Status::kBadMesh;
    if (a[0] < 0 || static_cast<uint32_t>(a[0]) >= nv || seen[a[0]] || a[1] != 0 || a[2] != 0) return Status::kBadMesh;
    if (t[0] < 0 || t[0] > uv_max || t[1] < 0 || t[1] > uv_max) return Status::kBadMesh;
    seen[a[0]] = 1;
    index[p] = static_cast<uint32_t>(a[0]);
    out->u[a[0]] = static_cast<uint32_t>(t[0]);
    out->v[a[0]] = static_cast<uint32_t>(t[1]);
  }
  out->faces.resize(nf);
  for (uint32_t f = 0; f < nf; ++f) {
    const draco::Mesh::Face& fc = m->face(draco::FaceIndex(f));
    for (int k = 0; k < 3; ++k) {
      if (fc[k].value() >= nv) return Status::kBadMesh;
      out->faces[f][k] = index[fc[k].value()];
    }
  }
  return Status::kOk;
}

Status parse_vertex_packet(const uint8_t* payload, size_t len, VertexPacket* out) {
  ByteReader r(payload, len);
  out->display = r.u32();
  const uint8_t flags = r.u8();
  out->ref = r.u32();
  out->step_t = r.u32();
  out->step_n = r.u32();
  out->payload_len = r.u32();
  out->payload = r.bytes(out->payload_len);
  if (!r.ok()) return Status::kTruncated;
  if (r.remaining() != 0) return Status::kBadPayloadLength;
  out->temporal = flags & 1;
  if ((flags & ~1u) != 0 || out->step_t < 1 || out->step_t > kMaxVertexStep || out->step_n < 1 ||
      out->step_n > kMaxVertexStep)
    return Status::kBadVertices;
  return Status::kOk;
}

VertexBasis vertex_basis(const Sample* const* plane, int m, int lod, uint32_t u, uint32_t v, int uv_frac) {
  const int s = uv_frac + lod;
  const int64_t w = int64_t{1} << s;
  const int c0 = static_cast<int>(std::min<int64_t>(u >> s, m - 2));
  const int r0 = static_cast<int>(std::min<int64_t>(v >> s, m - 2));
  const int64_t fc = static_cast<int64_t>(u) - (static_cast<int64_t>(c0) << s);
  const int64_t fr = static_cast<int64_t>(v) - (static_cast<int64_t>(r0) << s);
  VertexBasis b{};
  int64_t du[3], dv[3];
  for (int c = 0; c < kChannels; ++c) {
    const Sample* x = plane[c] + static_cast<size_t>(r0) * m + c0;
    const int64_t x00 = x[0], x01 = x[1], x10 = x[m], x11 = x[m + 1];
    const int64_t sum = x00 * (w - fc) * (w - fr) + x01 * fc * (w - fr) + x10 * (w - fc) * fr + x11 * fc * fr;
    b.p[c] = round_shift(sum * (int64_t{1} << kVertexFrac), 2 * s);
    du[c] = x01 - x00;
    dv[c] = x10 - x00;
  }
  const int64_t nrm[3] = {du[1] * dv[2] - du[2] * dv[1], du[2] * dv[0] - du[0] * dv[2], du[0] * dv[1] - du[1] * dv[0]};
  int32_t nn[3];
  if (!unit(nrm, nn)) {  // a degenerate cell: the axes
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 3; ++c) b.e[i][c] = i == c ? (1 << kUnitFrac) : 0;
    return b;
  }
  unit(du, b.e[0]);  // du != 0 since du x dv != 0
  const int64_t e2[3] = {int64_t{nn[1]} * b.e[0][2] - int64_t{nn[2]} * b.e[0][1],
                         int64_t{nn[2]} * b.e[0][0] - int64_t{nn[0]} * b.e[0][2],
                         int64_t{nn[0]} * b.e[0][1] - int64_t{nn[1]} * b.e[0][0]};
  for (int c = 0; c < 3; ++c) {
    b.e[1][c] = static_cast<int32_t>(round_shift(e2[c], kUnitFrac));
    b.e[2][c] = nn[c];
  }
  return b;
}

void vertex_apply(const VertexBasis& b, const int32_t q[3], uint32_t step_t, uint32_t step_n, int64_t out[kChannels]) {
  const int64_t a0 = int64_t{q[0]} * step_t, a1 = int64_t{q[1]} * step_t, a2 = int64_t{q[2]} * step_n;
  for (int c = 0; c < kChannels; ++c) out[c] = b.p[c] + round_shift(a0 * b.e[0][c] + a1 * b.e[1][c] + a2 * b.e[2][c], kUnitFrac);
}

int32_t vertex_predict(int32_t q_ref, uint32_t step_ref, uint32_t step) {
  if (step_ref == step) return q_ref;
  const int64_t p = floor_div(2 * int64_t{q_ref} * step_ref + step, 2 * int64_t{step});
  return static_cast<int32_t>(std::clamp<int64_t>(p, -kMaxResidual, kMaxResidual));
}

void VertexContexts::reset() {
  uint16_t* p = &zero[0][0];
  for (size_t i = 0; i < sizeof(*this) / sizeof(uint16_t); ++i) p[i] = kProbInit;
}

Status decode_vertex_residuals(const VertexPacket& vp, uint32_t vertices, const int32_t* pred, int32_t* q) {
  RangeDecoder rd(vp.payload, vp.payload_len);
  VertexContexts cx;
  cx.reset();
  int32_t prev[3] = {0, 0, 0};
  auto bin = [&](uint16_t* p, int* bit) {
    if (!rd.live()) return false;
    *bit = rd.bin(p);
    return true;
  };
  for (uint32_t i = 0; i < vertices; ++i)
    for (int c = 0; c < 3; ++c) {
      const int k = c < 2 ? 0 : 1;
      const int ctx = static_cast<int>(std::min<int64_t>(prev[c] < 0 ? -int64_t{prev[c]} : prev[c], 2));
      int bit;
      if (!bin(&cx.zero[k][ctx], &bit)) return Status::kBadVertices;
      int64_t d = 0;
      if (bit) {
        int neg;
        if (!bin(&cx.sign[k], &neg)) return Status::kBadVertices;
        int z = 0;
        for (;;) {
          if (!bin(&cx.prefix[k][std::min(z, 15)], &bit)) return Status::kBadVertices;
          if (!bit) break;
          if (++z > kMaxVertexPrefix) return Status::kBadVertices;
        }
        int64_t rest = 0;
        for (int j = 0; j < z; ++j) {
          if (!bin(&cx.suffix[k][std::min(z, 15)], &bit)) return Status::kBadVertices;
          rest = rest << 1 | bit;
        }
        d = (int64_t{1} << z) + rest;  // |d| = 2^z - 1 + rest + 1
        if (neg) d = -d;
      }
      const int64_t v = (pred ? pred[3 * i + c] : 0) + d;
      if (v > kMaxResidual || v < -kMaxResidual) return Status::kBadVertices;
      q[3 * i + c] = static_cast<int32_t>(v);
      prev[c] = static_cast<int32_t>(d);
    }
  return Status::kOk;
}

void MeshLayer::start(const SequenceHeader& h, int lod) {
  seq_ = h;
  seq_.stitch_groups = seq_.stitch_runs = nullptr;
  lod_ = lod;
  have_ = pending_ = false;
  drop_references();
}

Status MeshLayer::header(const uint8_t* payload, size_t len) {
  have_ = pending_ = false;
  drop_references();
  const Status s = parse_mesh_header(payload, len, seq_.n, &mesh_);
  if (s != Status::kOk) return s;
  have_ = true;
  basis_.resize(mesh_.vertices);
  q_.resize(3 * size_t{mesh_.vertices});
  pred_.resize(q_.size());
  pos_.resize(q_.size());
  return Status::kOk;
}

void MeshLayer::drop_references() {
  for (Ref& r : ref_) r.valid = false;
}

void MeshLayer::clear_pending() {
  if (!pending_) return;
  pending_ = false;
  if (ptype_ != FrameType::kB) {  // the frame is a reference whose layer is missing
    std::swap(ref_[0], ref_[1]);
    ref_[1].valid = false;
    ref_[1].display = pdisplay_;
  }
}

void MeshLayer::frame(const DecodedFrame& f) {
  if (!have_) return;
  clear_pending();
  pending_ = true;
  pdisplay_ = f.display;
  ptype_ = f.type;
  for (uint32_t i = 0; i < mesh_.vertices; ++i)
    basis_[i] = vertex_basis(f.plane, f.n, lod_, mesh_.u[i], mesh_.v[i], mesh_.uv_frac);
}

Status MeshLayer::vertices(const uint8_t* payload, size_t len, VertexFrame* out) {
  VertexPacket vp;
  Status s = parse_vertex_packet(payload, len, &vp);
  if (s != Status::kOk) return s;
  if (!have_ || !pending_ || vp.display != pdisplay_) return Status::kBadVertices;
  const int32_t* pred = nullptr;
  if (vp.temporal) {
    const Ref* r = nullptr;
    for (int k = 1; k >= 0 && !r; --k)
      if (ref_[k].valid && ref_[k].display == vp.ref) r = &ref_[k];
    if (!r || ptype_ == FrameType::kI) {
      clear_pending();
      return Status::kBadVertices;
    }
    for (size_t i = 0; i < q_.size(); i += 3) {
      pred_[i] = vertex_predict(r->q[i], r->step_t, vp.step_t);
      pred_[i + 1] = vertex_predict(r->q[i + 1], r->step_t, vp.step_t);
      pred_[i + 2] = vertex_predict(r->q[i + 2], r->step_n, vp.step_n);
    }
    pred = pred_.data();
  }
  s = decode_vertex_residuals(vp, mesh_.vertices, pred, q_.data());
  if (s != Status::kOk) {
    clear_pending();
    return s;
  }
  for (uint32_t i = 0; i < mesh_.vertices; ++i) vertex_apply(basis_[i], &q_[3 * i], vp.step_t, vp.step_n, &pos_[3 * i]);
  pending_ = false;
  if (ptype_ != FrameType::kB) {
    std::swap(ref_[0], ref_[1]);
    ref_[1].valid = true;
    ref_[1].display = pdisplay_;
    ref_[1].step_t = vp.step_t;
    ref_[1].step_n = vp.step_n;
    ref_[1].q = q_;
  }
  *out = {pdisplay_, ptype_, pos_.data(), mesh_.vertices};
  return Status::kOk;
}

}  // namespace gv
