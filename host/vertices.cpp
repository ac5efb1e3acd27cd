// gv host: the encoder of the original-connectivity layer (see vertices.hpp).
#include "host/vertices.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "host/export.hpp"
#include "host/metric.hpp"
#include "host/prepare.hpp"
#include "model/vertex_enc.hpp"
#include "model/syntax_enc.hpp"

namespace gv {

namespace {

struct CodedFrame {
  Packet packet;
  size_t at = 0;
  FrameHeader fh{};
  std::vector<double> local;  // 3V: the residual in each vertex's local frame, Q4 sample units
  std::vector<VertexBasis> basis;
};

}  // namespace

VertexLayerResult add_vertex_layer(const std::vector<uint8_t>& gim, const MeshAnimation& m, const std::vector<Vec2>& uv,
                                   const VertexLayerConfig& c, const std::function<void(const std::string&)>& note) {
  const uint32_t nv = static_cast<uint32_t>(m.vertex_count());
  if (uv.size() != nv) throw std::runtime_error("vertex layer: " + std::to_string(uv.size()) + " places for " + std::to_string(nv) + " vertices");
  // The stream's packets, in order.
  PacketReader reader;
  std::vector<uint8_t> seq_packet;
  SequenceHeader sh{};
  std::vector<CodedFrame> frames;
  for (;;) {
    const PacketEvent e = reader.next(gim.data() + reader.offset(), gim.size() - reader.offset(), true);
    if (e.kind == PacketEvent::kEnd) break;
    if (e.kind != PacketEvent::kPacket) throw std::runtime_error("vertex layer: the geometry stream is damaged at byte " + std::to_string(e.at));
    if (e.packet.type == PacketType::kSequence) {
      if (!seq_packet.empty()) throw std::runtime_error("vertex layer: the geometry stream has more than one sequence");
      if (parse_sequence_header(e.packet.payload, e.packet.payload_len, &sh) != Status::kOk)
        throw std::runtime_error("vertex layer: bad sequence header");
      seq_packet.assign(gim.begin() + static_cast<std::ptrdiff_t>(e.at), gim.begin() + static_cast<std::ptrdiff_t>(e.at + e.packet.total_len));
    } else if (e.packet.type == PacketType::kFrame) {
      CodedFrame f;
      f.packet = e.packet;
      f.at = e.at;
      if (parse_frame_header(e.packet.payload, e.packet.payload_len, &f.fh) != Status::kOk)
        throw std::runtime_error("vertex layer: bad frame header at byte " + std::to_string(e.at));
      frames.push_back(std::move(f));
    }
  }
  if (seq_packet.empty() || frames.empty()) throw std::runtime_error("vertex layer: the geometry stream has no sequence or no frames");
  if (frames.size() != m.frame_count()) throw std::runtime_error("vertex layer: the geometry stream's frame count differs from the animation's");

  // Each vertex's place, and the mesh header.
  MeshHeader mh;
  mh.uv_frac = static_cast<uint8_t>(c.uv_frac);
  mh.vertices = nv;
  const double scale = std::ldexp(1.0, c.uv_frac), top = static_cast<double>(sh.n - 1) * scale;
  for (const Vec2& p : uv) {
    mh.u.push_back(static_cast<uint32_t>(std::clamp(std::round(p[0] * scale), 0.0, top)));
    mh.v.push_back(static_cast<uint32_t>(std::clamp(std::round(p[1] * scale), 0.0, top)));
  }
  for (const Tri& t : m.faces) mh.faces.push_back({static_cast<uint32_t>(t[0]), static_cast<uint32_t>(t[1]), static_cast<uint32_t>(t[2])});
  std::vector<uint8_t> mesh_packet;
  append_packet(mesh_packet, PacketType::kMesh, write_mesh_payload(mh));

  // The decoded frames, as every decoder has them, and each vertex's residual in its local frame.
  if (note) note("vertex layer: decoding the geometry images");
  const StreamFrames dec = decode_frames("geometry stream", gim);
  for (CodedFrame& f : frames) {
    const auto it = dec.frames.find(f.fh.display);
    if (it == dec.frames.end() || f.fh.display >= m.frame_count()) throw std::runtime_error("vertex layer: frame " + std::to_string(f.fh.display) + " did not decode");
    const Frame& fr = it->second;
    const Sample* planes[kChannels] = {fr.plane(0), fr.plane(1), fr.plane(2)};
    const std::vector<Vec3>& pos = m.positions[f.fh.display];
    f.local.resize(3 * size_t{nv});
    f.basis.resize(nv);
    for (uint32_t i = 0; i < nv; ++i) {
      const VertexBasis& b = f.basis[i] = vertex_basis(planes, fr.n, 0, mh.u[i], mh.v[i], mh.uv_frac);
      double r[3];
      for (int ch = 0; ch < kChannels; ++ch) {
        const double s = (std::ldexp(pos[i][ch], sh.exponent) - sh.origin[ch]) / sh.step[ch];  // §4.3 inverted
        r[ch] = s * (1 << kVertexFrac) - static_cast<double>(b.p[ch]);
      }
      for (int j = 0; j < 3; ++j)
        f.local[3 * i + j] = (r[0] * b.e[j][0] + r[1] * b.e[j][1] + r[2] * b.e[j][2]) / (1 << kUnitFrac);
    }
  }

  // The vertex packets at normal step sn: q = round(local / step), coded against the reference's.
  // With `out`, also the packets and the decoded vertices' squared error (coordinates) into *sq.
  auto code = [&](uint32_t st, uint32_t sn, std::vector<std::vector<uint8_t>>* out, double* sq) {
    std::map<uint32_t, std::vector<int32_t>> layers;  // reference frames' q, by display
    uint64_t bytes = 0;
    std::vector<int32_t> q(3 * size_t{nv}), d(q.size());
    for (const CodedFrame& f : frames) {
      VertexPacket vp{};
      vp.display = f.fh.display;
      vp.step_t = st;
      vp.step_n = sn;
      const auto ref = f.fh.type == FrameType::kI ? layers.end() : layers.find(f.fh.ref[0]);
      vp.temporal = ref != layers.end();
      vp.ref = vp.temporal ? f.fh.ref[0] : 0;
      for (size_t i = 0; i < q.size(); ++i) {
        // Rounded towards the prediction (a dead zone): fewer bits for a little more error.
        const double step = (i % 3 == 2) ? sn : st;
        const int32_t p = vp.temporal ? ref->second[i] : 0;
        const double x = f.local[i] / step - p;
        const double m = std::floor(std::fabs(x) + c.rounding);
        q[i] = static_cast<int32_t>(std::clamp(p + (x < 0 ? -m : m), -double(kMaxResidual), double(kMaxResidual)));
        d[i] = q[i] - p;
      }
      std::vector<uint8_t> pk;
      append_packet(pk, PacketType::kVertices, write_vertex_payload(vp, d));
      bytes += pk.size();
      if (out) {
        out->push_back(std::move(pk));
        const std::vector<Vec3>& pos = m.positions[f.fh.display];
        for (uint32_t i = 0; i < nv; ++i) {
          int64_t x[kChannels];
          vertex_apply(f.basis[i], &q[3 * i], st, sn, x);
          for (int ch = 0; ch < kChannels; ++ch) {
            const double e = std::ldexp(static_cast<double>(sh.origin[ch]) * (1 << kVertexFrac) + static_cast<double>(x[ch]) * sh.step[ch],
                                        -(sh.exponent + kVertexFrac)) - pos[i][ch];
            *sq += e * e;
          }
        }
      }
      if (f.fh.type != FrameType::kB) {
        layers[f.fh.display] = q;
        if (layers.size() > 2) layers.erase(layers.begin());  // references come in display order: the oldest goes
      }
    }
    return bytes;
  };
  auto steps = [&](double sn) {
    const uint32_t n = static_cast<uint32_t>(std::clamp(std::round(sn), 1.0, double(kMaxVertexStep)));
    const uint32_t t = static_cast<uint32_t>(std::clamp(std::round(sn * c.tangent_ratio), 1.0, double(kMaxVertexStep)));
    return std::pair<uint32_t, uint32_t>{t, n};
  };
  if (c.budget <= mesh_packet.size()) throw std::runtime_error("vertex layer: a budget of " + std::to_string(c.budget) + " bytes does not hold the mesh header (" + std::to_string(mesh_packet.size()) + " bytes)");
  const uint64_t want = c.budget - mesh_packet.size();
  // Bisection on log(step): the bytes fall as the step grows.
  double lo = 0, hi = std::log(double(kMaxVertexStep) / std::max(1.0, c.tangent_ratio));
  if (note) note("vertex layer: choosing the steps for " + std::to_string(want) + " bytes");
  for (int it = 0; it < 24; ++it) {
    const double mid = 0.5 * (lo + hi);
    const auto [t, n] = steps(std::exp(mid));
    (code(t, n, nullptr, nullptr) > want ? lo : hi) = mid;
  }
  const auto [st, sn] = steps(std::exp(hi));
  std::vector<std::vector<uint8_t>> packets;
  VertexLayerResult r;
  double sq = 0;
  r.vertex_bytes = code(st, sn, &packets, &sq);
  r.vertex_rms = std::sqrt(sq / (static_cast<double>(nv) * static_cast<double>(frames.size())));
  r.mesh_bytes = mesh_packet.size();
  r.step_t = st;
  r.step_n = sn;
  // The stream: the sequence header, the mesh header, each frame followed by its vertex packet.
  std::vector<IndexEntry> index;
  r.stream = seq_packet;
  r.stream.insert(r.stream.end(), mesh_packet.begin(), mesh_packet.end());
  for (size_t k = 0; k < frames.size(); ++k) {
    const CodedFrame& f = frames[k];
    index.push_back({f.fh.display, f.fh.type, r.stream.size()});
    r.stream.insert(r.stream.end(), gim.begin() + static_cast<std::ptrdiff_t>(f.at),
                    gim.begin() + static_cast<std::ptrdiff_t>(f.at + f.packet.total_len));
    r.stream.insert(r.stream.end(), packets[k].begin(), packets[k].end());
  }
  append_index(r.stream, index);
  return r;
}

OriginalResult encode_original(const MeshAnimation& m, const OriginalConfig& c, const std::function<void(const std::string&)>& note) {
  const double total = c.bpv * static_cast<double>(m.vertex_count()) * static_cast<double>(m.frame_count()) / 8;
  if (c.shares.empty() || c.bframes.empty()) throw std::invalid_argument("encode_original: no layer share or B-frame count to try");
  OriginalResult best;
  // One candidate: the geometry images at (1 - share) of the rate, the layer filling the rest;
  // kept if its vertices are the nearest yet.
  auto attempt = [&](const Prepared& p, int bf, double share) {
    const int n = p.param.n;
    EncodeConfig g = c.gim;
    g.n = n;
    g.frames = static_cast<int>(m.frame_count());
    g.vertices = static_cast<double>(m.vertex_count());
    g.bpv = c.bpv * (1 - share);
    g.patches = std::min(g.patches, n);
    g.bframes = bf;
    g.slope = false;  // encode_video alone: every frame at its share (the slope pass is encode_prepared's)
    const EncodeResult r = encode_video(p.video, g);
    VertexLayerConfig lc = c.layer;
    lc.budget = total > static_cast<double>(r.stream.size()) ? static_cast<uint64_t>(total) - r.stream.size() : 0;
    VertexLayerResult vl = add_vertex_layer(r.stream, m, original_uv(p.param), lc, note);
    const double rms = vl.vertex_rms / bbox_diagonal(m.positions[0]) * 1e4;
    if (note) {
      char b[224];
      std::snprintf(b, sizeof b, "%dx%d, %d B-frames, layer share %.2f: geometry images %zu bytes, layer %llu bytes, vertex RMS %.4f x 1e-4",
                    n, n, bf, share, r.stream.size(), static_cast<unsigned long long>(vl.mesh_bytes + vl.vertex_bytes), rms);
      note(b);
    }
    best.tried.push_back({n, rms});
    if (best.stream.empty() || rms < best.vertex_rms_e4) {
      best.vertex_rms_e4 = rms;
      best.n = n;
      best.bframes = bf;
      best.share = share;
      best.stretch_all_frames = p.stretch_all_frames;
      best.gim_bytes = r.stream.size();
      best.frames = r.info;
      best.stream = std::move(vl.stream);
      vl.stream.clear();
      best.layer = std::move(vl);
      return true;
    }
    return false;
  };
  // The grid and the B-frames at the first share, then the other shares on the grid kept.
  bool choose = c.choose_stretch, all_frames = c.stretch_all_frames;
  Prepared kept;
  for (const int n : c.sizes) {
    PrepareOptions opt;
    opt.gim.n = n;
    opt.choose_stretch = choose;
    opt.gim.stretch.all_frames = all_frames;
    Prepared p;
    try {
      p = prepare(m, opt, [&](const std::string& st) { if (note) note("prepare " + std::to_string(n) + ": " + st); });
      choose = false;  // the first size's choice holds for the others
      all_frames = p.stretch_all_frames;
    } catch (const std::runtime_error& e) {
      if (c.sizes.size() == 1) throw;
      if (note) note(std::to_string(n) + "x" + std::to_string(n) + ": skipped (" + e.what() + ")");
      continue;
    }
    bool better = false;
    for (const int bf : c.bframes) better |= attempt(p, bf, c.shares[0]);
    if (better) kept = std::move(p);
  }
  if (best.stream.empty()) throw std::runtime_error(m.name + ": no grid size fits the cut");
  const int bf = best.bframes;
  for (size_t k = 1; k < c.shares.size(); ++k) {
    try {
      attempt(kept, bf, c.shares[k]);
    } catch (const std::runtime_error& e) {  // a share too small for the layer (its mesh header alone)
      if (note) note("layer share " + std::to_string(c.shares[k]).substr(0, 4) + ": skipped (" + e.what() + ")");
    }
  }
  return best;
}

}  // namespace gv
