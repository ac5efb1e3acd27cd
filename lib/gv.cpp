// libgv: the public interface (lib/gv/gv.hpp) over the host's stream decoding (host/decode), the
// pre-process (host/prepare), the encoder (host/encoder) and the metric (host/metric).
#include "gv/gv.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <utility>

#include "host/decode.hpp"
#include "host/encoder.hpp"
#include "host/export.hpp"
#include "host/gim.hpp"
#include "host/mesh.hpp"
#include "host/metric.hpp"
#include "host/prepare.hpp"
#include "model/syntax.hpp"

namespace gv {

namespace {

// Every failure leaves the library as gv::Error.
template <class F>
auto guarded(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(e.what());
  }
}

DecodeLimits internal_limits(const Limits& l) {
  DecodeLimits d;
  d.max_grid = l.max_grid;
  d.max_patch_grid = l.max_patches;
  d.max_overlap = l.max_overlap;
  d.max_setup = l.max_setup;
  d.max_frames = l.max_frames;
  d.max_samples = l.max_samples;
  d.max_packet = l.max_packet;
  return d;
}

MeshAnimation internal_animation(const Animation& a) {
  MeshAnimation m;
  m.name = "animation";
  for (const auto& t : a.faces) m.faces.push_back({t[0], t[1], t[2]});
  for (const auto& f : a.frames) m.positions.emplace_back(f.begin(), f.end());
  for (size_t k = 0; k < m.positions.size(); ++k) m.frame_files.push_back("frame " + std::to_string(k + 1));
  if (m.positions.empty()) throw Error("animation: no frames");
  for (size_t k = 0; k < m.positions.size(); ++k)
    if (m.positions[k].size() != m.positions[0].size())
      throw Error("animation: frame " + std::to_string(k + 1) + " has " + std::to_string(m.positions[k].size()) +
                  " vertices, frame 1 has " + std::to_string(m.positions[0].size()));
  for (size_t i = 0; i < m.faces.size(); ++i)
    for (int v : m.faces[i])
      if (v < 0 || static_cast<size_t>(v) >= m.positions[0].size())
        throw Error("animation: face " + std::to_string(i) + " names vertex " + std::to_string(v) + " of " +
                    std::to_string(m.positions[0].size()));
  drop_unused_vertices(m);
  return m;
}

}  // namespace

const char* version() { return GV_VERSION; }
int bitstream_version() { return kVersion; }

std::vector<float> VideoFrame::positions() const {
  const size_t area = static_cast<size_t>(n) * static_cast<size_t>(n);
  if (samples.size() != 3 * area) throw Error("frame " + std::to_string(display) + ": holds no samples");
  std::vector<float> p(3 * area);
  for (size_t i = 0; i < area; ++i)
    for (int c = 0; c < 3; ++c) p[3 * i + c] = static_cast<float>(origin[c] + samples[c * area + i] * scale[c]);
  return p;
}

std::string VideoFrame::md5() const {
  std::vector<uint8_t> b;
  b.reserve(samples.size() * 2);
  for (int16_t s : samples) {
    b.push_back(static_cast<uint8_t>(static_cast<uint16_t>(s)));
    b.push_back(static_cast<uint8_t>(static_cast<uint16_t>(s) >> 8));
  }
  return md5_hex(b.data(), b.size());
}

struct Reader::Impl : FrameConsumer {
  std::vector<uint8_t> bytes;  // from_bytes: the stream
  std::unique_ptr<StreamPump> pump;
  std::deque<VideoFrame> ready;
  std::vector<Sequence> sequences;
  std::vector<Damage> damage;

  void sequence(const SequenceInfo& s) override {
    Sequence q;
    q.index = s.index;
    q.offset = s.offset;
    q.grid = s.header.n;
    q.levels = s.header.levels;
    q.filter = filter_name(s.header.filter);
    q.bit_depth = s.header.bit_depth;
    q.patch_grid = s.header.patch_grid;
    q.overlap = s.header.overlap;
    q.frame_count = s.header.frame_count;
    q.fps_num = s.header.fps_num;
    q.fps_den = s.header.fps_den;
    for (int c = 0; c < 3; ++c) {
      q.origin[c] = s.header.origin[c];
      q.step[c] = s.header.step[c];
    }
    q.exponent = s.header.exponent;
    sequences.push_back(q);
  }
  void frame(const SequenceInfo& s, const DecodedFrame& f) override {
    Sequence& q = sequences.back();
    q.decoded_grid = f.n;
    VideoFrame v;
    v.sequence = s.index;
    v.display = f.display;
    v.type = f.type == FrameType::kI ? 'I' : f.type == FrameType::kP ? 'P' : 'B';
    v.n = f.n;
    const size_t area = static_cast<size_t>(f.n) * static_cast<size_t>(f.n);
    v.samples.resize(3 * area);
    for (int c = 0; c < 3; ++c) {
      std::copy(f.plane[c], f.plane[c] + area, v.samples.begin() + static_cast<std::ptrdiff_t>(c * area));
      v.scale[c] = std::ldexp(static_cast<double>(q.step[c]), -q.exponent);
      v.origin[c] = std::ldexp(static_cast<double>(q.origin[c]), -q.exponent);
    }
    ready.push_back(std::move(v));
  }
  void sync_damage() {
    const auto& e = pump->report().errors;
    for (size_t i = damage.size(); i < e.size(); ++i) damage.push_back({e[i].offset, e[i].skipped, e[i].text});
  }
};

Reader::Reader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Reader::Reader(Reader&&) noexcept = default;
Reader& Reader::operator=(Reader&&) noexcept = default;
Reader::~Reader() = default;

Reader Reader::open(const std::string& path, int lod, const Limits& limits) {
  return guarded([&] {
    auto impl = std::make_unique<Impl>();
    impl->pump = std::make_unique<StreamPump>(path, lod, internal_limits(limits), *impl);
    return Reader(std::move(impl));
  });
}

Reader Reader::from_bytes(std::vector<uint8_t> bytes, int lod, const Limits& limits, const std::string& name) {
  return guarded([&] {
    auto impl = std::make_unique<Impl>();
    impl->bytes = std::move(bytes);
    impl->pump = std::make_unique<StreamPump>(name, impl->bytes.data(), impl->bytes.size(), lod, internal_limits(limits), *impl);
    return Reader(std::move(impl));
  });
}

bool Reader::next(VideoFrame& frame) {
  return guarded([&] {
    Impl& s = *impl_;
    while (s.ready.empty() && s.pump->step()) s.sync_damage();
    s.sync_damage();
    if (s.ready.empty()) return false;
    frame = std::move(s.ready.front());
    s.ready.pop_front();
    return true;
  });
}

const std::vector<Sequence>& Reader::sequences() const { return impl_->sequences; }
const std::vector<Damage>& Reader::damage() const { return impl_->damage; }
size_t Reader::bytes() const { return impl_->pump->report().bytes; }

std::vector<uint32_t> Reader::missing(uint32_t s) const {
  const auto& seqs = impl_->pump->report().sequences;
  if (s >= seqs.size()) throw Error("sequence " + std::to_string(s) + ": the stream has " + std::to_string(seqs.size()) + " so far");
  return seqs[s].missing();
}

std::vector<VideoFrame> decode(const std::string& path, int lod, const Limits& limits) {
  Reader r = Reader::open(path, lod, limits);
  std::map<uint32_t, VideoFrame> by_display;
  for (VideoFrame f; r.next(f);) {
    if (f.sequence > 0) throw Error(path + ": a second sequence at byte " + std::to_string(r.sequences().back().offset) + " (use gv::Reader)");
    const uint32_t d = f.display;
    by_display[d] = std::move(f);
  }
  if (!r.damage().empty())
    throw Error(path + ": byte " + std::to_string(r.damage()[0].offset) + ": " + r.damage()[0].message);
  const std::vector<uint32_t> m = r.missing(0);
  if (!m.empty()) throw Error(path + ": " + std::to_string(m.size()) + " frames missing, the first display index " + std::to_string(m[0]));
  std::vector<VideoFrame> out;
  for (auto& [d, f] : by_display) out.push_back(std::move(f));
  return out;
}

Animation read_animation(const std::string& input) {
  return guarded([&] {
    const MeshAnimation m = load_animation(input);
    Animation a;
    for (const Tri& t : m.faces) a.faces.push_back({t[0], t[1], t[2]});
    for (const auto& f : m.positions) a.frames.emplace_back(f.begin(), f.end());
    return a;
  });
}

std::vector<uint8_t> encode(const Animation& a, const EncodeOptions& o) {
  return guarded([&] {
    const MeshAnimation m = internal_animation(a);
    validate(m);
    PrepareOptions po;
    po.choose_size = o.size == 0;
    po.gim.n = po.choose_size ? po.auto_grid[0] : o.size;
    if (po.gim.n < 9 || po.gim.n > kMaxGrid || default_levels(po.gim.n) < po.gim.lod)
      throw Error("size " + std::to_string(o.size) + ": the grid must be c*2^L+1 with L >= 2, 9..4097, or 0 (chosen)");
    if (!set_stretch(po, o.stretch)) throw Error("stretch '" + o.stretch + "': auto, first or all");
    EncodeConfig c;
    c.gop = o.gop;
    c.bframes = o.bframes;
    c.patches = o.patches;
    c.bpv = o.bpv;
    c.quality = o.quality;
    c.lossless = o.lossless;
    c.p_share = o.pbits > 0 ? o.pbits : 0.3;
    c.b_share = o.bbits;
    c.repeats = o.repeats;
    if (o.allocate != "slope" && o.allocate != "shares") throw Error("allocate '" + o.allocate + "': slope or shares");
    c.slope = o.allocate == "slope";
    if (c.gop < 1 || c.bframes < 0 || c.bframes > 16 || c.patches < 1 || c.patches > kMaxPatchGrid || !(c.bpv > 0) ||
        !(c.quality >= 0) || !(o.pbits >= 0) || !(o.bbits > 0))
      throw Error("encode options out of range (gop >= 1, bframes 0..16, patches 1..16, bpv > 0, quality >= 0, pbits >= 0, bbits > 0)");
    if (!parse_filter(o.filter, &c.filter)) throw Error("filter '" + o.filter + "': legall53, dd97 or dd137");
    c.choose = o.predict == "auto";
    if (!c.choose && !parse_predictor(o.predict, &c.pmode))
      throw Error("predict '" + o.predict + "': auto, identity, global or local");
    c.keep_recon = false;
    const Prepared p = prepare(m, po);
    return encode_prepared(p.video, c, static_cast<double>(m.vertex_count()), o.pbits == 0).stream;
  });
}

Evaluation evaluate(const Animation& original, const std::vector<uint8_t>& stream, int samples) {
  return guarded([&] {
    const MeshAnimation m = internal_animation(original);
    if (samples < 1) throw Error("samples must be >= 1");
    std::vector<TriMesh> frames;
    for (const auto& p : m.positions) frames.push_back(TriMesh{p, m.faces});
    const StreamMeasure sm = measure_stream(frames, samples, "stream", "the original", [&](FrameConsumer& out) {
      return decode_bytes("stream", stream.data(), stream.size(), 0, {}, out);
    });
    if (!sm.report.errors.empty()) throw Error(sm.report.messages()[0]);
    if (sm.rows.size() != m.frame_count())
      throw Error("stream: decoded " + std::to_string(sm.rows.size()) + " frames, the original has " + std::to_string(m.frame_count()));
    Evaluation e;
    e.original_connectivity = sm.layer;
    const double n = static_cast<double>(sm.rows.size());
    for (const auto& [d, v] : sm.rows) {
      e.frames.push_back({d, v.first, v.second});
      e.mean_l2_e4 += v.first / n;
      e.mean_hausdorff_e4 += v.second / n;
    }
    e.bpvf = 8.0 * static_cast<double>(stream.size()) / (static_cast<double>(m.vertex_count()) * n);
    return e;
  });
}

}  // namespace gv
