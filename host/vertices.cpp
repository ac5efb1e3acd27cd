// gv host: the encoder of the original-connectivity layer (see vertices.hpp).
#include "host/vertices.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <stdexcept>

#include <Eigen/Sparse>

#include "host/export.hpp"
#include "host/metric.hpp"
#include "host/parallel.hpp"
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

Places layer_places(const std::vector<Vec2>& uv, int n, int uv_frac) {
  if (uv_frac < 0) {  // about 1/1024 of the image's side: (n - 1) 2^U near 1024, U within 2..4
    uv_frac = 0;
    while ((static_cast<int64_t>(n - 1) << (uv_frac + 1)) <= 1024) ++uv_frac;
    uv_frac = std::clamp(uv_frac, 2, 4);
  }
  if (uv_frac > kMaxUvFrac) throw std::invalid_argument("vertex layer: places in 2^-" + std::to_string(uv_frac) + " sample, finer than the format's 2^-8");
  Places p;
  p.uv_frac = uv_frac;
  const double scale = std::ldexp(1.0, uv_frac), top = static_cast<double>(n - 1) * scale;
  for (const Vec2& q : uv) {
    p.u.push_back(static_cast<uint32_t>(std::clamp(std::round(q[0] * scale), 0.0, top)));
    p.v.push_back(static_cast<uint32_t>(std::clamp(std::round(q[1] * scale), 0.0, top)));
  }
  return p;
}

// Measured by gv eval, a fixed configuration per line (the size, one B-frame, the share), the
// weight, then L2 x 1e-4 (resampled: the images not fitted):
//   cowheavy 3 bpvf 513x513 (0.011 vertices a sample), share 0.35: resampled 7.35; 0.03 7.53,
//     0.1 6.87, 0.3 6.82, 1 6.95, 3 7.08, 30 7.16, 1000 7.22
//   cowheavy 3 bpvf 257x257 (0.044), 0.35: resampled 7.54; 1 6.82, 20 7.24
//   cowheavy 3 bpvf 129x129 (0.17), 0.35: resampled 7.79; 20 7.24, 1000 7.85
//   cowheavy 8 bpvf 33x33 (2.7), no B-frames, 0.62 at the shares: resampled 1.56; 1 1.89, 3 1.53,
//     10 1.39, 20 1.39, 40 1.42, 100 1.51, 1000 1.78
//   horse-gallop 2 bpvf 257x257 (0.13), 0.53 at the shares: resampled 2.84; 1 2.78, 5 2.61, 20 2.65
//   horse-gallop 4 bpvf 65x65 (2.0), 0.68: resampled 0.726; 3 0.709, 10 0.658, 30 0.649,
//     100 0.687, 1000 0.806
// 20 min(1, vertices a sample)^0.8 gives, at the same configurations: cowheavy 513x513 (0.54)
// 6.86, 257x257 (1.64) 6.92, 129x129 (4.95) 6.83, 33x33 (20) 1.39; horse-gallop 257x257 (3.86)
// 2.60, 65x65 (20) 0.652.
double fit_weight(int n, size_t vertices) {
  return 20 * std::pow(std::min(1.0, static_cast<double>(vertices) / (static_cast<double>(n) * n)), 0.8);
}

// Each frame is fitted once, before coding. Three ways of moving a P- or B-frame's target
// towards its prediction once the predictor is chosen, then coding it again, each measured
// further (gv eval, the same configurations: cowheavy 3 bpvf 513x513 share 0.35, 6.86;
// horse-gallop 4 bpvf 65x65 0.68, 0.652): the prediction plus the correction this fit makes of
// its misses at the vertices (d in x's place: away from the vertices the target follows the
// prediction), 6.97 and 0.762; the target within two samples of a vertex's cell, the prediction
// beyond and a ramp between, 0.673 on horse-gallop; 0.3 of the residual's part along the surface
// kept, 13.5 on horse-gallop (none: 30.0; the samples drift along the surface frame by frame). What
// the references left wrong near the vertices is then the layer's to mend, at its coarser steps.
void fit_images(GeometryVideo& video, const MeshAnimation& m, const Places& places, double weight) {
  const int n = video.n;
  if (n < 3 || weight <= 0) return;
  if (places.u.size() != m.vertex_count() || video.frames.size() != m.frame_count())
    throw std::invalid_argument("fit_images: the places or frames do not match the animation");
  // Each sample: its unknown (interior, >= 0) or -1 - its index among the perimeter's (held).
  const int ni = n - 2, unknowns = ni * ni;
  std::vector<int> index(static_cast<size_t>(n) * n);
  std::vector<int> perimeter;
  for (int r = 0; r < n; ++r)
    for (int col = 0; col < n; ++col) {
      const size_t s = static_cast<size_t>(r) * n + col;
      if (r == 0 || col == 0 || r == n - 1 || col == n - 1) {
        index[s] = -1 - static_cast<int>(perimeter.size());
        perimeter.push_back(static_cast<int>(s));
      } else {
        index[s] = (r - 1) * ni + (col - 1);
      }
    }
  // Rows of the Laplacian (one per interior sample) and of the bilinear samples (one per vertex),
  // split into the unknowns' columns and the perimeter's.
  using Sparse = Eigen::SparseMatrix<double>;
  using Triplet = Eigen::Triplet<double>;
  std::vector<Triplet> li, lp, bi, bp;
  auto put = [&](std::vector<Triplet>& in, std::vector<Triplet>& held, int row, size_t s, double w) {
    if (index[s] >= 0) in.emplace_back(row, index[s], w);
    else held.emplace_back(row, -1 - index[s], w);
  };
  for (int r = 1; r < n - 1; ++r)
    for (int col = 1; col < n - 1; ++col) {
      const size_t s = static_cast<size_t>(r) * n + col;
      const int row = index[s];
      put(li, lp, row, s, 4);
      for (const size_t t : {s - 1, s + 1, s - n, s + n}) put(li, lp, row, t, -1);
    }
  const size_t nv = places.u.size();
  const double unit = std::ldexp(1.0, -places.uv_frac);
  for (size_t i = 0; i < nv; ++i) {
    const double u = places.u[i] * unit, v = places.v[i] * unit;  // (column, row)
    const int c0 = std::min(static_cast<int>(u), n - 2), r0 = std::min(static_cast<int>(v), n - 2);
    const double fc = u - c0, fr = v - r0;
    const size_t s = static_cast<size_t>(r0) * n + c0;
    const int row = static_cast<int>(i);
    const std::pair<size_t, double> corner[4] = {{s, (1 - fc) * (1 - fr)}, {s + 1, fc * (1 - fr)}, {s + n, (1 - fc) * fr}, {s + n + 1, fc * fr}};
    for (const auto& [t, w] : corner)
      if (w != 0) put(bi, bp, row, t, w);
  }
  const int held = static_cast<int>(perimeter.size()), rows = static_cast<int>(nv);
  Sparse Li(unknowns, unknowns), Lp(unknowns, held), Bi(rows, unknowns), Bp(rows, held);
  Li.setFromTriplets(li.begin(), li.end());
  Lp.setFromTriplets(lp.begin(), lp.end());
  Bi.setFromTriplets(bi.begin(), bi.end());
  Bp.setFromTriplets(bp.begin(), bp.end());
  const Sparse normal = Sparse(Li.transpose() * Li) + weight * Sparse(Bi.transpose() * Bi);
  Eigen::SimplicialLDLT<Sparse> ldlt(normal);
  if (ldlt.info() != Eigen::Success) throw std::runtime_error("fit_images: the " + std::to_string(n) + "x" + std::to_string(n) + " system did not factor");
  const Sparse lt = Li.transpose(), bt = weight * Sparse(Bi.transpose());
  for_chunks(video.frames.size(), 1, [&](size_t f, size_t, size_t) {
    GeometryImage& img = video.frames[f];
    Eigen::MatrixXd ip(held, kChannels), x(rows, kChannels);
    for (int k = 0; k < held; ++k)
      for (int ch = 0; ch < kChannels; ++ch) ip(k, ch) = img.c[ch][static_cast<size_t>(perimeter[k])];
    for (int i = 0; i < rows; ++i)
      for (int ch = 0; ch < kChannels; ++ch) x(i, ch) = m.positions[f][static_cast<size_t>(i)][ch];
    const Eigen::MatrixXd rhs = bt * (x - Bp * ip) - lt * (Lp * ip);
    const Eigen::MatrixXd sol = ldlt.solve(rhs);
    for (size_t s = 0; s < index.size(); ++s)
      if (index[s] >= 0)
        for (int ch = 0; ch < kChannels; ++ch) img.c[ch][s] = static_cast<float>(sol(index[s], ch));
  });
}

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
  Places places = layer_places(uv, sh.n, c.uv_frac);
  mh.uv_frac = static_cast<uint8_t>(places.uv_frac);
  mh.vertices = nv;
  mh.u = std::move(places.u);
  mh.v = std::move(places.v);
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
  // With `out`, also the packets, the decoded vertices' squared error (coordinates) into *sq and
  // the decoded vertices of the probe's frames into *probe.
  std::vector<size_t> probe_at;  // the probe's frames: the middles of probe_frames equal spans of the decode order
  for (int k = 0; k < c.probe_frames; ++k) {
    const size_t f = (frames.size() * (2 * static_cast<size_t>(k) + 1)) / (2 * static_cast<size_t>(c.probe_frames));
    if (probe_at.empty() || probe_at.back() != f) probe_at.push_back(f);
  }
  auto code = [&](uint32_t st, uint32_t sn, double rounding, std::vector<std::vector<uint8_t>>* out, double* sq,
                  std::vector<std::vector<Vec3>>* probe) {
    std::map<uint32_t, std::vector<int32_t>> layers;  // reference frames' q, by display
    uint64_t bytes = 0;
    std::vector<int32_t> q(3 * size_t{nv}), tq(q.size()), d(q.size());
    size_t next_probe = 0;
    for (size_t fi = 0; fi < frames.size(); ++fi) {
      const CodedFrame& f = frames[fi];
      VertexPacket vp{};
      vp.display = f.fh.display;
      vp.step_t = st;
      vp.step_n = sn;
      // The packet predicted from each reference layer held (none for an I-frame), the one of
      // fewest bytes kept: a B-frame's images are often nearer its second reference's, and a
      // P-frame's now and then nearer the older layer's. Measured by gv eval on cowheavy at 3 bpvf
      // (513x513, share 0.34): L2 8.03 -> 7.65 at the same rate.
      std::vector<uint8_t> pk;
      std::vector<std::pair<uint32_t, const std::vector<int32_t>*>> refs;
      if (f.fh.type != FrameType::kI)
        for (const auto& [disp, lq] : layers) refs.push_back({disp, &lq});
      if (refs.empty()) refs.push_back({0, nullptr});
      for (size_t k = 0; k < refs.size(); ++k) {
        VertexPacket tv = vp;
        tv.temporal = refs[k].second != nullptr;
        tv.ref = refs[k].first;
        for (size_t i = 0; i < q.size(); ++i) {
          // Rounded towards the prediction (a dead zone, wider for a B-frame): fewer bits for a
          // little more error.
          const double step = (i % 3 == 2) ? sn : st;
          const int32_t p = tv.temporal ? (*refs[k].second)[i] : 0;
          const double x = f.local[i] / step - p;
          const double m = std::max(0.0, std::floor(std::fabs(x) + (f.fh.type == FrameType::kB ? rounding - c.b_widen : rounding)));
          tq[i] = static_cast<int32_t>(std::clamp(p + (x < 0 ? -m : m), -double(kMaxResidual), double(kMaxResidual)));
          d[i] = tq[i] - p;
        }
        std::vector<uint8_t> tp;
        append_packet(tp, PacketType::kVertices, write_vertex_payload(tv, d));
        if (k == 0 || tp.size() < pk.size()) pk = std::move(tp), q.swap(tq);
      }
      bytes += pk.size();
      if (out) {
        out->push_back(std::move(pk));
        const std::vector<Vec3>& pos = m.positions[f.fh.display];
        const bool probed = next_probe < probe_at.size() && probe_at[next_probe] == fi;
        if (probed) probe->emplace_back(nv);
        for (uint32_t i = 0; i < nv; ++i) {
          int64_t x[kChannels];
          vertex_apply(f.basis[i], &q[3 * i], st, sn, x);
          for (int ch = 0; ch < kChannels; ++ch) {
            const double y = std::ldexp(static_cast<double>(sh.origin[ch]) * (1 << kVertexFrac) + static_cast<double>(x[ch]) * sh.step[ch],
                                        -(sh.exponent + kVertexFrac));
            *sq += (y - pos[i][ch]) * (y - pos[i][ch]);
            if (probed) probe->back()[i][ch] = y;
          }
        }
        next_probe += probed;
      }
      if (f.fh.type != FrameType::kB) {
        layers[f.fh.display] = q;
        if (layers.size() > 2) layers.erase(layers.begin());  // references come in display order: the oldest goes
      }
    }
    return bytes;
  };
  auto steps = [&](double sn, double ratio) {
    const uint32_t n = static_cast<uint32_t>(std::clamp(std::round(sn), 1.0, double(kMaxVertexStep)));
    const uint32_t t = static_cast<uint32_t>(std::clamp(std::round(sn * ratio), 1.0, double(kMaxVertexStep)));
    return std::pair<uint32_t, uint32_t>{t, n};
  };
  if (c.budget <= mesh_packet.size()) throw std::runtime_error("vertex layer: a budget of " + std::to_string(c.budget) + " bytes does not hold the mesh header (" + std::to_string(mesh_packet.size()) + " bytes)");
  const uint64_t want = c.budget - mesh_packet.size();
  if (c.roundings.empty() || c.tangent_ratios.empty()) throw std::invalid_argument("vertex layer: no rounding or tangent ratio to try");
  const double diag = bbox_diagonal(m.positions[0]);
  std::vector<std::vector<uint8_t>> packets;
  VertexLayerResult r;
  std::vector<std::pair<double, double>> trials;  // tangent ratio, rounding
  for (const double ratio : c.tangent_ratios)
    for (const double rounding : c.roundings) trials.push_back({ratio, rounding});
  for (const auto& [ratio, rounding] : trials) {
    // Bisection on log(step): the bytes fall as the step grows.
    double lo = 0, hi = std::log(double(kMaxVertexStep) / std::max(1.0, ratio));
    if (note) note("vertex layer: choosing the steps for " + std::to_string(want) + " bytes, tangent ratio " + std::to_string(ratio).substr(0, 3) + ", rounding " + std::to_string(rounding).substr(0, 4));
    for (int it = 0; it < 24; ++it) {
      const double mid = 0.5 * (lo + hi);
      const auto [t, n] = steps(std::exp(mid), ratio);
      (code(t, n, rounding, nullptr, nullptr, nullptr) > want ? lo : hi) = mid;
    }
    const auto [st, sn] = steps(std::exp(hi), ratio);
    std::vector<std::vector<uint8_t>> pk;
    std::vector<std::vector<Vec3>> probe;
    double sq = 0;
    const uint64_t bytes = code(st, sn, rounding, &pk, &sq, &probe);
    if (bytes > want) {  // the coarsest steps overrun the budget
      if (note) note("vertex layer: " + std::to_string(bytes) + " bytes at the coarsest steps, over the " + std::to_string(want) + " left");
      continue;
    }
    double l2 = 0;
    for (size_t k = 0; k < probe.size(); ++k) {
      const uint32_t d = frames[probe_at[k]].fh.display;
      l2 += surface_distance(TriMesh{m.positions[d], m.faces}, TriMesh{std::move(probe[k]), m.faces}, c.probe_samples).rms();
    }
    l2 = probe.empty() ? 0 : l2 / static_cast<double>(probe.size()) / diag * 1e4;
    if (!packets.empty() && l2 >= r.probe_l2_e4) continue;
    packets = std::move(pk);
    r.vertex_bytes = bytes;
    r.vertex_rms = std::sqrt(sq / (static_cast<double>(nv) * static_cast<double>(frames.size())));
    r.probe_l2_e4 = l2;
    r.rounding = rounding;
    r.tangent_ratio = ratio;
    r.step_t = st;
    r.step_n = sn;
    if (c.probe_frames <= 0) break;
  }
  if (packets.empty())
    throw std::runtime_error("vertex layer: a budget of " + std::to_string(c.budget) + " bytes does not hold the mesh header (" + std::to_string(mesh_packet.size()) + " bytes) and the packets at the coarsest steps");
  r.mesh_bytes = mesh_packet.size();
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

double first_share(double bpv) { return std::clamp(0.3 + 0.04 * bpv, 0.3, 0.65); }

OriginalResult encode_original(const MeshAnimation& m, const OriginalConfig& c, const std::function<void(const std::string&)>& note) {
  const double total = c.bpv * static_cast<double>(m.vertex_count()) * static_cast<double>(m.frame_count()) / 8;
  if (c.bframes.empty()) throw std::invalid_argument("encode_original: no B-frame count to try");
  const double diag = bbox_diagonal(m.positions[0]);
  OriginalResult best;
  struct Coded {
    int bf;
    double share, l2;
    std::vector<uint8_t> stream;  // the geometry images
  };
  std::vector<Coded> coded;  // the candidates of one size
  auto in_range = [](double share) { return share >= 0.15 - 1e-9 && share <= 0.8 + 1e-9; };
  // One candidate: the geometry images at (1 - share) of the rate, the layer filling the rest;
  // kept if its probe L2 is the least yet. Returns the probe L2 (infinite: the layer does not fit).
  auto attempt = [&](const Prepared& p, int bf, double share, bool slope, double p_share) {
    const int n = p.param.n;
    EncodeConfig g = c.gim;
    g.p_share = p_share;
    g.bpv = c.bpv * (1 - share);
    g.bframes = bf;
    g.slope = slope;
    const EncodeResult r = encode_prepared(p.video, g, static_cast<double>(m.vertex_count()), false);
    // The same geometry images (another B-frame count that codes no B-frame, as where every
    // other frame repeats): the same layer and L2, not coded again.
    for (const Coded& k : coded)
      if (k.share == share && k.stream == r.stream) {
        if (note) note(std::to_string(n) + "x" + std::to_string(n) + ", " + std::to_string(bf) + " B-frames: the same geometry images as with " + std::to_string(k.bf));
        return k.l2;
      }
    VertexLayerConfig lc = c.layer;
    lc.budget = total > static_cast<double>(r.stream.size()) ? static_cast<uint64_t>(total) - r.stream.size() : 0;
    VertexLayerResult vl;
    try {
      vl = add_vertex_layer(r.stream, m, original_uv(p.param), lc, note);
    } catch (const std::runtime_error& e) {  // a share too small for the layer (its mesh header alone)
      if (note) note(std::to_string(n) + "x" + std::to_string(n) + ", layer share " + std::to_string(share).substr(0, 4) + ": skipped (" + e.what() + ")");
      return std::numeric_limits<double>::infinity();
    }
    const double rms = vl.vertex_rms / diag * 1e4, l2 = vl.probe_l2_e4;
    if (note) {
      char b[256];
      std::snprintf(b, sizeof b, "%dx%d, %d B-frames, layer share %.2f%s, P-frame share %.2f: geometry images %zu bytes, layer %llu bytes, probe L2 %.4f, vertex RMS %.4f x 1e-4",
                    n, n, bf, share, slope ? ", constant slope" : "", p_share, r.stream.size(), static_cast<unsigned long long>(vl.mesh_bytes + vl.vertex_bytes), l2, rms);
      note(b);
    }
    best.tried.push_back({n, bf, share, slope, l2, p_share});
    coded.push_back({bf, share, l2, r.stream});
    if (best.stream.empty() || l2 < best.probe_l2_e4) {
      best.vertex_rms_e4 = rms;
      best.probe_l2_e4 = l2;
      best.n = n;
      best.bframes = bf;
      best.share = share;
      best.slope = slope;
      best.p_share = p_share;
      best.fit_weight = c.fit ? fit_weight(n, m.vertex_count()) : 0;
      best.stretch_all_frames = p.stretch_all_frames;
      best.gim_bytes = r.stream.size();
      best.frames = r.info;
      best.stream = std::move(vl.stream);
      vl.stream.clear();
      best.layer = std::move(vl);
    }
    return l2;
  };
  // Every size the cut fits: at the first share with each B-frame count, then the other shares
  // at its better count. The small grids want more of the bits in the layer than the large, so
  // each size is ranked at its own share. The size holding the nearest candidate is kept.
  const double s0 = c.shares.empty() ? first_share(c.bpv) : c.shares[0];
  bool choose = c.choose_stretch, all_frames = c.stretch_all_frames;
  // The two sizes with the nearest candidates at the shares, nearest first: each is coded again
  // at constant slope, which can rank them the other way (cowheavy at 3 bpvf: 65x65 at 0.42
  // probe L2 8.07 and 513x513 at 0.27 8.08 at the shares; at constant slope and a half step,
  // 7.51 and 6.9).
  struct SizeBest {
    double l2;
    int bf;
    double share;
    Prepared p;
  };
  std::vector<SizeBest> top;
  for (const int n : c.sizes) {
    PrepareOptions opt;
    opt.gim.n = n;
    opt.choose_stretch = choose;
    opt.gim.stretch.all_frames = all_frames;
    Prepared p;
    try {
      p = prepare(m, opt, [&](const std::string& st) { if (note) note("prepare " + std::to_string(n) + ": " + st); });
      if (c.fit) {
        if (note) note(std::to_string(n) + "x" + std::to_string(n) + ": fitting the geometry images to the vertices");
        fit_images(p.video, m, layer_places(original_uv(p.param), n, c.layer.uv_frac), fit_weight(n, m.vertex_count()));
      }
      choose = false;  // the first size's choice holds for the others
      all_frames = p.stretch_all_frames;
    } catch (const std::runtime_error& e) {
      if (c.sizes.size() == 1) throw;
      if (note) note(std::to_string(n) + "x" + std::to_string(n) + ": skipped (" + e.what() + ")");
      continue;
    }
    coded.clear();
    int bf = c.bframes[0];
    double l2 = attempt(p, bf, s0, false, c.gim.p_share);
    for (size_t j = 1; j < c.bframes.size(); ++j) {
      const double e = attempt(p, c.bframes[j], s0, false, c.gim.p_share);
      if (e < l2) l2 = e, bf = c.bframes[j];
    }
    if (!c.shares.empty()) {
      for (size_t j = 1; j < c.shares.size(); ++j) attempt(p, bf, c.shares[j], false, c.gim.p_share);
    } else {
      for (const double dir : {+1.0, -1.0}) {
        bool moved = false;
        for (double s = s0 + 0.15 * dir; in_range(s); s += 0.15 * dir) {
          const double e = attempt(p, bf, s, false, c.gim.p_share);
          if (!(e < l2)) break;
          l2 = e, moved = true;
        }
        if (moved) break;  // the other direction starts from a worse share
      }
    }
    SizeBest here{std::numeric_limits<double>::infinity(), 0, 0, {}};
    for (const auto& t : best.tried)
      if (t.n == n && t.probe_l2_e4 < here.l2) here.l2 = t.probe_l2_e4, here.bf = t.bframes, here.share = t.share;
    if (here.l2 < std::numeric_limits<double>::infinity() && (top.size() < 2 || here.l2 < top.back().l2)) {
      here.p = std::move(p);
      top.push_back(std::move(here));
      std::stable_sort(top.begin(), top.end(), [](const SizeBest& a, const SizeBest& b) { return a.l2 < b.l2; });
      if (top.size() > 2) top.pop_back();
    }
  }
  if (best.stream.empty()) throw std::runtime_error(m.name + ": no grid size fits the cut, or no share holds the layer");
  // The two sizes' nearest candidates again with the geometry images at constant slope
  // (gim.slope), then half steps of the share on either side of the nearest, the same way (the
  // first that is nearer ends it). Measured by gv eval: horse-gallop at 4 bpvf 0.61 -> 0.68,
  // L2 0.671 -> 0.647; cowheavy at 3 bpvf 0.42 -> 0.34, 7.92 -> 7.99 (the probe's 24 frames
  // misjudge it by 1%).
  const bool slope = c.gim.slope;
  if (slope)
    for (SizeBest& t : top) {
      coded.clear();
      attempt(t.p, t.bf, t.share, true, c.gim.p_share);
    }
  coded.clear();
  const Prepared& kept = top[0].p.param.n == best.n || top.size() == 1 ? top[0].p : top[1].p;
  if (c.shares.empty()) {
    const double at = best.share;
    for (const double s : {at + 0.075, at - 0.075}) {
      if (!in_range(s)) continue;
      attempt(kept, best.bframes, s, slope, c.gim.p_share);
      if (best.share != at) break;  // nearer: the other side is not tried
    }
  }
  // The candidate kept, at each other P-frame share (the I-frame's bits against the P- and
  // B-frames' at the shares, which the slope pass then spends by).
  const int at_bf = best.bframes;
  const double at_share = best.share;
  const bool at_slope = best.slope;
  for (const double ps : c.p_shares)
    if (ps != c.gim.p_share) attempt(kept, at_bf, at_share, at_slope, ps);
  return best;
}

}  // namespace gv
