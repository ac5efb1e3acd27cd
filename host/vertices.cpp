// gv host: the encoder of the original-connectivity layer (see vertices.hpp).
#include "host/vertices.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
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
  int uv_frac = c.uv_frac;
  if (uv_frac < 0) {  // about 1/1024 of the image's side: (n - 1) 2^U near 1024, U within 2..4
    uv_frac = 0;
    while ((static_cast<int64_t>(sh.n - 1) << (uv_frac + 1)) <= 1024) ++uv_frac;
    uv_frac = std::clamp(uv_frac, 2, 4);
  }
  if (uv_frac > kMaxUvFrac) throw std::invalid_argument("vertex layer: places in 2^-" + std::to_string(uv_frac) + " sample, finer than the format's 2^-8");
  mh.uv_frac = static_cast<uint8_t>(uv_frac);
  mh.vertices = nv;
  const double scale = std::ldexp(1.0, uv_frac), top = static_cast<double>(sh.n - 1) * scale;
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
  auto attempt = [&](const Prepared& p, int bf, double share, bool slope) {
    const int n = p.param.n;
    EncodeConfig g = c.gim;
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
      std::snprintf(b, sizeof b, "%dx%d, %d B-frames, layer share %.2f%s: geometry images %zu bytes, layer %llu bytes, probe L2 %.4f, vertex RMS %.4f x 1e-4",
                    n, n, bf, share, slope ? ", constant slope" : "", r.stream.size(), static_cast<unsigned long long>(vl.mesh_bytes + vl.vertex_bytes), l2, rms);
      note(b);
    }
    best.tried.push_back({n, bf, share, slope, l2});
    coded.push_back({bf, share, l2, r.stream});
    if (best.stream.empty() || l2 < best.probe_l2_e4) {
      best.vertex_rms_e4 = rms;
      best.probe_l2_e4 = l2;
      best.n = n;
      best.bframes = bf;
      best.share = share;
      best.slope = slope;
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
    coded.clear();
    int bf = c.bframes[0];
    double l2 = attempt(p, bf, s0, false);
    for (size_t j = 1; j < c.bframes.size(); ++j) {
      const double e = attempt(p, c.bframes[j], s0, false);
      if (e < l2) l2 = e, bf = c.bframes[j];
    }
    if (!c.shares.empty()) {
      for (size_t j = 1; j < c.shares.size(); ++j) attempt(p, bf, c.shares[j], false);
    } else {
      for (const double dir : {+1.0, -1.0}) {
        bool moved = false;
        for (double s = s0 + 0.15 * dir; in_range(s); s += 0.15 * dir) {
          const double e = attempt(p, bf, s, false);
          if (!(e < l2)) break;
          l2 = e, moved = true;
        }
        if (moved) break;  // the other direction starts from a worse share
      }
    }
    if (best.n == n) kept = std::move(p);
  }
  if (best.stream.empty()) throw std::runtime_error(m.name + ": no grid size fits the cut, or no share holds the layer");
  // The nearest candidate again with the geometry images at constant slope (gim.slope), then
  // half steps of the share on either side of it, the same way (the first that is nearer ends
  // it). Measured by gv eval: horse-gallop at 4 bpvf 0.61 -> 0.68, L2 0.671 -> 0.647; cowheavy
  // at 3 bpvf 0.42 -> 0.34, 7.92 -> 7.99 (the probe's 24 frames misjudge it by 1%).
  coded.clear();
  const bool slope = c.gim.slope;
  if (slope) attempt(kept, best.bframes, best.share, true);
  if (c.shares.empty()) {
    const double at = best.share;
    for (const double s : {at + 0.075, at - 0.075}) {
      if (!in_range(s)) continue;
      attempt(kept, best.bframes, s, slope);
      if (best.share != at) break;  // nearer: the other side is not tried
    }
  }
  return best;
}

}  // namespace gv
