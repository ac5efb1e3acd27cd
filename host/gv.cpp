// gv: the geometry-video command line. Verbs: demo, synth, info, decode, prepare, compare, encode,
// eval, rtl, play, device.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <chrono>
#include <cstring>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "fast/kernels.hpp"
#include "host/decode.hpp"
#include "host/encoder.hpp"
#include "host/export.hpp"
#include "host/gim.hpp"
#include "host/io.hpp"
#include "host/metric.hpp"
#include "host/prepare.hpp"
#include "host/synth.hpp"
#include "host/vertices.hpp"
#include "host/view.hpp"
#include "platform/platform.hpp"
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <unistd.h>
#include "model/decoder.hpp"
#include "model/idwt.hpp"
#include "firmware/device.hpp"
#include "host/usb.hpp"
#include "host/usb_board.hpp"
#ifdef GV_HAVE_RTL
#include "rtl/sim/core_sim.hpp"
#endif

namespace {

using namespace gv;
using json = nlohmann::json;

char** g_argv = nullptr;  // for gv play --emulated, which re-runs itself under umockdev's preload

// A command line the verb cannot take (a value out of range, options that conflict): exit status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The values of one verb's options as given on the command line (text), read by the verb with
// has/str and, for numbers, num/real: parsed completely and range-checked, errors naming the
// option. Which options a verb takes, their forms and conflicts are declared once, in its table
// (verbs(), below), and CLI11 refuses anything else.
struct Args {
  std::vector<std::string> pos;
  std::map<std::string, std::string> opt;
  bool has(const std::string& k) const { return opt.count(k) != 0; }
  std::string str(const std::string& k, const std::string& d) const {
    auto it = opt.find(k);
    return it == opt.end() ? d : it->second;
  }
  long long num(const std::string& k, long long d, long long lo, long long hi) const {
    auto it = opt.find(k);
    if (it == opt.end()) return d;
    const std::string& t = it->second;
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(t.c_str(), &end, 10);
    if (t.empty() || !end || *end || std::isspace(static_cast<unsigned char>(t[0])))
      throw UsageError("--" + k + " wants an integer, got '" + t + "'");
    if (errno == ERANGE || v < lo || v > hi)
      throw UsageError("--" + k + " " + t + ": must be " + std::to_string(lo) + ".." + std::to_string(hi));
    return v;
  }
  // A finite real option in [lo, hi] (or (lo, hi] when open_lo).
  double real(const std::string& k, double d, double lo, double hi, bool open_lo = false) const {
    auto it = opt.find(k);
    if (it == opt.end()) return d;
    const std::string& t = it->second;
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || !end || *end || std::isspace(static_cast<unsigned char>(t[0])))
      throw UsageError("--" + k + " wants a number, got '" + t + "'");
    if (!std::isfinite(v) || v < lo || v > hi || (open_lo && v == lo)) {
      char b[128];
      std::snprintf(b, sizeof b, "must be a finite number in %s%g, %g]", open_lo ? "(" : "[", lo, hi);
      throw UsageError("--" + k + " " + t + ": " + b);
    }
    return v;
  }
  bool overwrite() const { return has("overwrite"); }
};

// The decoding limits (host/decode.hpp), raised or lowered by --max-* options.
DecodeLimits limits_from(const Args& a) {
  DecodeLimits l;
  l.max_grid = static_cast<int>(a.num("max-grid", l.max_grid, kMinGrid, kMaxGrid));
  l.max_patch_grid = static_cast<int>(a.num("max-patches", l.max_patch_grid, 1, kMaxPatchGrid));
  l.max_overlap = static_cast<int>(a.num("max-overlap", l.max_overlap, 0, kMaxOverlap));
  l.max_setup = static_cast<uint64_t>(a.num("max-setup", static_cast<long long>(l.max_setup), 1, 1ll << 40));
  l.max_frames = static_cast<uint32_t>(a.num("max-frames", l.max_frames, 1, 0xFFFFFFFFll));
  l.max_samples = static_cast<uint64_t>(a.num("max-samples", static_cast<long long>(l.max_samples), 1, 1ll << 50));
  l.max_packet = static_cast<size_t>(a.num("max-packet", static_cast<long long>(l.max_packet), 64,
                                           static_cast<long long>(kMaxPacketPayload + kPacketOverhead)));
  if (a.str("kernels", "fast") == "model") l.kernels = &reference_kernels();
  return l;
}
const char* type_name(FrameType t) { return t == FrameType::kI ? "I" : t == FrameType::kP ? "P" : "B"; }
Filter filter_by_name(const std::string& s) {
  Filter f;
  if (!parse_filter(s, &f)) throw UsageError("--filter: unknown filter '" + s + "' (legall53, dd97, dd137)");
  return f;
}
TransformMode mode_by_name(const std::string& s) {
  TransformMode m;
  if (!parse_predictor(s, &m)) throw UsageError("--predict: unknown predictor '" + s + "' (identity, global, local)");
  return m;
}

// --fps N or N/D: the stream header's frame rate (u16 each, docs/bitstream.md).
void fps_option(const Args& a, EncodeConfig& c) {
  if (!a.has("fps")) return;
  const std::string t = a.str("fps", "");
  const size_t slash = t.find('/');
  auto part = [&](const std::string& v) {
    char* end = nullptr;
    const long x = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end || x < 1 || x > 65535) throw UsageError("--fps '" + t + "': N or N/D, each 1..65535");
    return static_cast<int>(x);
  };
  c.fps_num = part(t.substr(0, slash));
  c.fps_den = slash == std::string::npos ? 1 : part(t.substr(slash + 1));
}

EncodeConfig synth_config(const Args& a, EncodeConfig c) {
  c.keep_rate = false;  // the synthetic streams exercise the predictor they name, at any rate
  c.name = a.str("sequence", c.name);
  c.n = static_cast<int>(a.num("size", c.n, 3, kMaxGrid));
  c.frames = static_cast<int>(a.num("frames", c.frames, 1, 100000));
  c.gop = static_cast<int>(a.num("gop", c.gop, 1, 100000));
  c.bframes = static_cast<int>(a.num("bframes", c.bframes, 0, 16));
  c.patches = static_cast<int>(a.num("patches", c.patches, 1, kMaxPatchGrid));
  c.bpv = a.real("bpv", c.bpv, 0, 1e6, true);
  c.lossless = a.has("lossless");
  if (a.has("filter")) c.filter = filter_by_name(a.str("filter", ""));
  if (a.has("predict")) c.pmode = mode_by_name(a.str("predict", ""));
  if (a.has("blend")) c.bmode = a.str("blend", "") == "global" ? BlendMode::kGlobal : BlendMode::kLocal;
  if (c.n < 9 || c.n > kMaxGrid || default_levels(c.n) < 1)
    throw UsageError("--size " + std::to_string(c.n) + ": the grid must be c*2^L+1, 9..4097");
  if (c.frames < 1 || c.frames > 100000) throw UsageError("--frames must be 1..100000");
  if (c.patches < 1 || c.patches > kMaxPatchGrid || c.patches > c.n)
    throw UsageError("--patches must be 1..16");
  if (c.gop < 1) throw UsageError("--gop must be >= 1");
  if (c.bframes < 0 || c.bframes > 16) throw UsageError("--bframes must be 0..16");
  if (c.bpv <= 0) throw UsageError("--bpv must be positive");
  fps_option(a, c);
  return c;
}

struct SynthResult : EncodeResult {
  GeometryVideo video;
};

SynthResult encode_synthetic(const EncodeConfig& c) {
  SynthResult r;
  r.video = synth::by_name(c.name, c.n, c.frames);
  static_cast<EncodeResult&>(r) = encode_video(r.video, c);
  return r;
}

// Decodes `stream` through the RTL decoder core under Verilator in lockstep with the model and
// prints the match and the cycles per frame. Returns 0 if every frame matched.
int rtl_check(const std::string& path, const std::vector<uint8_t>& stream, int lod, const Args& a) {
#ifdef GV_HAVE_RTL
  sim::MemoryOptions opt;
  opt.latency = static_cast<int>(a.num("latency", 4, 1, 64));
  opt.read_ready = a.real("read-ready", 1.0, 0, 1, true);
  opt.write_ready = a.real("write-ready", 1.0, 0, 1, true);
  if (opt.latency < 1 || opt.latency > 64) throw UsageError("--latency must be 1..64 clocks");
  if (!(opt.read_ready > 0 && opt.read_ready <= 1) || !(opt.write_ready > 0 && opt.write_ready <= 1))
    throw UsageError("--read-ready and --write-ready must be in (0, 1]");
  SequenceHeader h;
  const Status hs = peek_sequence_header(stream.data(), stream.size(), &h);
  if (hs != Status::kOk) throw std::runtime_error(path + ": first packet: " + status_text(hs));
  if (lod > h.levels) throw UsageError("--lod " + std::to_string(lod) + ": the stream has " + std::to_string(h.levels) + " levels");
  uint32_t count = 0;
  for (PacketReader rd;;) {
    const PacketEvent e = rd.next(stream.data() + rd.offset(), stream.size() - rd.offset(), true);
    if (e.kind == PacketEvent::kEnd) break;
    count += e.kind == PacketEvent::kPacket && e.packet.type == PacketType::kFrame;
  }
  Progress bar("rtl", count);
  const sim::Lockstep r = sim::run_lockstep(stream, lod, opt, &bar);
  const sim::CycleSummary c = sim::summarize(r);
  const int m = lod_size(h.n, lod);
  std::printf("rtl      %zu frames through the RTL decoder core (Verilator, %dx%d, memory latency %d): %s\n", r.frames.size(),
              m, m, opt.latency, r.mismatch.empty() && r.error.empty() ? "every frame matched the model bit for bit" : "FAILED");
  for (const std::string& e : r.events) std::fprintf(stderr, "%s: %s\n", path.c_str(), e.c_str());
  if (!r.events.empty() && r.mismatch.empty() && r.error.empty())
    std::printf("recovery %zu corrupt packets or skipped frames, recovered from as the model's stream decoder does\n", r.events.size());
  if (!r.mismatch.empty()) std::fprintf(stderr, "%s: %s\n", path.c_str(), r.mismatch.c_str());
  if (!r.error.empty()) std::fprintf(stderr, "%s: %s\n", path.c_str(), r.error.c_str());
  if (c.total_ideal) {
    std::printf("cycles   %s\n", sim::describe(c).c_str());
    std::printf("cycles   all: %.3fx the kernels' ideal; at 24 MHz %.0f frames/s; Verilator %.2f M cycles/s\n", c.ratio(),
                24e6 * static_cast<double>(r.frames.size()) / static_cast<double>(c.total), r.sim_cycles / r.sim_seconds / 1e6);
  }
  return r.mismatch.empty() && r.error.empty() && r.events.empty() ? 0 : 1;
#else
  (void)stream;
  (void)lod;
  (void)a;
  std::printf("rtl      %s: not built with the RTL core (configure with -DGV_BUILD_RTL=ON and Verilator)\n", path.c_str());
  return 0;
#endif
}

int cmd_rtl(const Args& a) {
  const std::string path = a.pos[0];
  return rtl_check(path, read_file(path), static_cast<int>(a.num("lod", 0, 0, kMaxLevels)), a);
}

int cmd_demo(const Args& a) {
  const std::string seq = a.str("sequence", "ball");
  const int frames = static_cast<int>(a.num("frames", 48, 2, 1000));
  const int n = static_cast<int>(a.num("size", 65, 9, kMaxGrid));
  if (frames < 2 || frames > 1000) throw UsageError("--frames must be 2..1000");
  const std::string out = a.str("output", std::filesystem::is_directory("build") ? "build/gv-demo.gv" : "gv-demo.gv");
  check_output(out, {}, a.overwrite());
  const MeshAnimation m = synth::mesh_by_name(seq, frames);
  validate(m);
  std::printf("gv demo: %s, %zu vertices, %d frames -> %dx%d geometry images\n", m.name.c_str(), m.vertex_count(), frames, n, n);
  PrepareOptions po;
  po.gim.n = n;
  if (default_levels(n) < po.gim.lod) throw UsageError("--size " + std::to_string(n) + ": the grid must be c*2^L+1 with L >= 2");
  const auto t0 = std::chrono::steady_clock::now();
  const Prepared p = prepare(m, po);
  const double t_prep = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("prepare  genus %d, cut %zu edges, L2 stretch %.3f, stitch %zu groups + %zu runs (%.2f s)\n", p.topo.genus,
              p.param.cut.size(), p.param.stretch.final, p.param.stitch.groups.size(), p.param.stitch.runs.size(), t_prep);
  EncodeConfig c;
  c.n = n;
  c.frames = frames;
  c.gop = 24;
  c.bframes = 1;
  c.patches = 2;
  c.bpv = a.real("bpv", 4.0, 0, 1e6, true);
  c.vertices = static_cast<double>(m.vertex_count());
  c.choose = true;
  const auto t1 = std::chrono::steady_clock::now();
  const EncodeResult r = encode_video(p.video, c);
  const double t_enc = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  write_file_atomic(out, r.stream);
  const double bpvf = 8.0 * r.stream.size() / (static_cast<double>(m.vertex_count()) * frames);
  int ni = 0, np = 0, nb = 0;
  for (const auto& i : r.info) (i.type == FrameType::kI ? ni : i.type == FrameType::kP ? np : nb)++;
  std::printf("encoded  %s: %zu bytes, %d I + %d P + %d B frames, %.3f bits per vertex per frame (%.1f frames/s)\n",
              out.c_str(), r.stream.size(), ni, np, nb, bpvf, frames / t_enc);
  const std::vector<uint8_t> back = read_file(out);
  const auto t2 = std::chrono::steady_clock::now();
  Progress bar("decode", 0);
  const StreamFrames d = decode_frames(out, back, 0, &bar);
  const double t_dec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count();
  for (const StreamError& e : d.errors) std::fprintf(stderr, "%s: byte %zu: %s\n", out.c_str(), e.offset, e.text.c_str());
  int exact = 0;
  for (auto& [disp, f] : d.frames) exact += r.recon.at(disp).c == f.c;
  const SequenceHeader& h = d.header;
  const std::vector<Tri> tris = grid_triangles(n);
  const double diag = bbox_diagonal(m.positions[0]);
  double sum = 0;
  for (auto& [disp, f] : d.frames) {
    sum += surface_distance(TriMesh{m.positions[disp], m.faces}, grid_mesh(dequantize(f, h), tris), 10000).rms() / diag;
  }
  std::printf("decoded  %zu frames through the model's stream decoder, %u errors (%.0f frames/s)\n", d.frames.size(),
              d.summary.errors, d.frames.size() / t_dec);
  std::printf("match    %d/%d frames bit-exact with the encoder's reconstruction\n", exact, frames);
  std::printf("error    L2 shape distance %.2f x 1e-4 of the bounding-box diagonal (mean over frames)\n",
              1e4 * sum / std::max<size_t>(1, d.frames.size()));
  const int rtl = rtl_check(out, back, 0, a);
  return exact == frames && d.summary.errors == 0 && rtl == 0 ? 0 : 1;
}

// A verb's result line: on stdout, or, when the output itself goes to stdout ("-"), on stderr
// (and not with -q).
// A command's closing summary (not its requested output): on stdout, or on stderr when stdout
// carries the output; none with --quiet.
void summary(const std::string& output, const std::string& line) {
  if (verbosity() == Verbosity::kQuiet) return;
  if (is_stdio(output)) inform(line);
  else std::printf("%s\n", line.c_str());
}

int cmd_synth(const Args& a) {
  const EncodeConfig c = synth_config(a, EncodeConfig{});
  check_output(a.str("output", ""), {}, a.overwrite());
  SynthResult r = encode_synthetic(c);
  write_file_atomic(a.str("output", ""), r.stream);
  summary(a.str("output", ""), a.str("output", "") + ": " + std::to_string(r.stream.size()) + " bytes, " +
                                   std::to_string(c.frames) + " frames");
  return 0;
}


json header_json(const SequenceHeader& h) {
  return {{"grid", h.n}, {"levels", h.levels}, {"filter", filter_name(h.filter)}, {"bit_depth", h.bit_depth},
          {"patch_grid", h.patch_grid}, {"overlap", h.overlap}, {"frame_count", h.frame_count},
          {"fps", {h.fps_num, h.fps_den}}, {"stitch_groups", h.group_count}, {"stitch_runs", h.run_count}};
}

int cmd_info(const Args& a) {
  const std::string path = a.pos[0];
  const std::vector<uint8_t> d = read_file(path);
  if (d.empty()) throw std::runtime_error(path + ": empty file (no sequence header)");
  const bool js = a.has("json");
  json doc = {{"file", path}, {"bytes", d.size()}, {"sequences", json::array()}, {"index", json::array()}};
  std::string text;
  auto line = [&](const char* fmt, auto... v) {
    char b[512];
    std::snprintf(b, sizeof b, fmt, v...);
    text += b;
  };
  PacketReader reader;
  bool have_footer = false;
  for (;;) {
    const PacketEvent e = reader.next(d.data() + reader.offset(), d.size() - reader.offset(), true);
    if (e.kind == PacketEvent::kEnd) { have_footer = reader.footer(); break; }
    if (e.kind == PacketEvent::kCorrupt)
      throw std::runtime_error(path + ": packet at byte " + std::to_string(e.at) + ": " + status_text(e.status));
    const Packet& p = e.packet;
    if (p.type == PacketType::kSequence) {
      SequenceHeader h;
      const Status hs = parse_sequence_header(p.payload, p.payload_len, &h);
      if (hs != Status::kOk) throw std::runtime_error(path + ": sequence header at byte " + std::to_string(e.at) + ": " + status_text(hs));
      json sj = header_json(h);
      sj["offset"] = e.at;
      sj["frames"] = json::array();
      doc["sequences"].push_back(sj);
      line("sequence  at byte %zu: grid %dx%d, %d levels, filter %s, %d-bit samples, %dx%d patches, overlap %d\n", e.at, h.n,
           h.n, h.levels, filter_name(h.filter), h.bit_depth, h.patch_grid, h.patch_grid, h.overlap);
      line("          %u frames at %d/%d fps, stitch: %d cut-node groups, %d pair runs\n", h.frame_count, h.fps_num,
           h.fps_den, h.group_count, h.run_count);
      line("%8s %5s %4s %8s %-15s %8s %9s %9s %6s %6s %6s\n", "offset", "frame", "type", "refs", "predictor", "bytes",
           "side", "payload", "x", "y", "z");
    } else if (p.type == PacketType::kFrame) {
      if (doc["sequences"].empty()) throw std::runtime_error(path + ": frame packet at byte " + std::to_string(e.at) + ": " + status_text(Status::kNoSequenceHeader));
      FrameHeader f;
      const Status fs = parse_frame_header(p.payload, p.payload_len, &f);
      if (fs != Status::kOk) throw std::runtime_error(path + ": frame packet at byte " + std::to_string(e.at) + ": " + status_text(fs));
      const int nrefs = f.type == FrameType::kI ? 0 : f.type == FrameType::kP ? 1 : 2;
      std::string refs = nrefs ? std::to_string(f.ref[0]) : "-", pred = nrefs ? predictor_name(f.tmode[0]) : "-";
      json rj = json::array(), pj = json::array();
      for (int r = 0; r < nrefs; ++r) { rj.push_back(f.ref[r]); pj.push_back(predictor_name(f.tmode[r])); }
      if (nrefs == 2) {
        refs += "," + std::to_string(f.ref[1]);
        pred += "," + std::string(predictor_name(f.tmode[1])) + (f.bmode == BlendMode::kGlobal ? "/g" : "/l");
      }
      json fj = {{"offset", e.at}, {"display", f.display}, {"type", type_name(f.type)}, {"refs", rj}, {"transform", pj},
                 {"bytes", p.total_len}, {"side", f.side_len}, {"payload", {f.payload_len[0], f.payload_len[1], f.payload_len[2]}}};
      if (nrefs == 2) fj["blend"] = f.bmode == BlendMode::kGlobal ? "global" : "local";
      doc["sequences"].back()["frames"].push_back(fj);
      line("%8zu %5u %4s %8s %-15s %8zu %9u %9u %6u %6u %6u\n", e.at, f.display, type_name(f.type), refs.c_str(), pred.c_str(),
           p.total_len, f.side_len, f.payload_len[0] + f.payload_len[1] + f.payload_len[2], f.payload_len[0],
           f.payload_len[1], f.payload_len[2]);
    } else if (p.type == PacketType::kMesh) {
      if (doc["sequences"].empty()) throw std::runtime_error(path + ": mesh header at byte " + std::to_string(e.at) + ": " + status_text(Status::kNoSequenceHeader));
      MeshHeader mh;
      const Status ms = parse_mesh_header(p.payload, p.payload_len, doc["sequences"].back()["grid"].get<int>(), &mh);
      if (ms != Status::kOk) throw std::runtime_error(path + ": mesh header at byte " + std::to_string(e.at) + ": " + status_text(ms));
      doc["sequences"].back()["mesh"] = {{"offset", e.at}, {"bytes", p.total_len}, {"vertices", mh.vertices},
                                         {"faces", mh.faces.size()}, {"uv_frac", mh.uv_frac}};
      line("%8zu mesh header: %u original vertices, %zu faces, places in 1/%d sample, %zu bytes\n", e.at, mh.vertices,
           mh.faces.size(), 1 << mh.uv_frac, p.total_len);
    } else if (p.type == PacketType::kVertices) {
      VertexPacket vp;
      const Status vs = parse_vertex_packet(p.payload, p.payload_len, &vp);
      if (vs != Status::kOk || doc["sequences"].empty() || doc["sequences"].back()["frames"].empty())
        throw std::runtime_error(path + ": vertex packet at byte " + std::to_string(e.at) + ": " + status_text(vs != Status::kOk ? vs : Status::kBadVertices));
      doc["sequences"].back()["frames"].back()["vertices"] = {{"offset", e.at}, {"bytes", p.total_len}, {"temporal", vp.temporal},
                                                             {"ref", vp.ref}, {"step_t", vp.step_t}, {"step_n", vp.step_n}};
      line("%8zu %5u vertices %s steps %u/%u, %zu bytes\n", e.at, vp.display, vp.temporal ? ("from " + std::to_string(vp.ref) + ",").c_str() : "intra,",
           vp.step_t, vp.step_n, p.total_len);
    } else {
      uint32_t count = 0;
      const Status is = parse_index_count(p.payload, p.payload_len, &count);
      if (is != Status::kOk) throw std::runtime_error(path + ": index packet at byte " + std::to_string(e.at) + ": " + status_text(is));
      doc["index"].push_back({{"offset", e.at}, {"entries", count}});
      line("%8zu index, %u entries\n", e.at, count);
    }
  }
  if (doc["sequences"].empty()) throw std::runtime_error(path + ": no sequence header");
  if (have_footer) {
    uint64_t off = 0;
    for (int i = 0; i < 8; ++i) off |= static_cast<uint64_t>(d[d.size() - kFooterBytes + i]) << (8 * i);
    bool ok = false;
    for (const json& ix : doc["index"]) ok |= ix["offset"].get<uint64_t>() == off;
    if (!ok) throw std::runtime_error(path + ": footer: index_offset " + std::to_string(off) + " does not point at an index packet");
    doc["footer"] = {{"index_offset", off}};
    line("%8zu footer, index at byte %llu\n", d.size() - kFooterBytes, static_cast<unsigned long long>(off));
  }
  if (js) std::printf("%s\n", doc.dump().c_str());
  else std::fputs(text.c_str(), stdout);
  return 0;
}

// The name of an output for sequence `seq` of the stream: as given, or with ".sK" before the
// extension when every sequence is written (--per-sequence).
std::string sequence_name(const std::string& out, uint32_t seq, bool per_sequence) {
  if (!per_sequence) return out;
  const std::filesystem::path p(out);
  return (p.parent_path() / (p.stem().string() + ".s" + std::to_string(seq) + p.extension().string())).string();
}

// gv decode's consumer: writes each sequence's frames as they decode (frame files, or a raw file
// at the frame's display position) or keeps them for one glTF per sequence; everything is staged
// and appears only on commit.
class DecodeOutput : public FrameConsumer {
 public:
  DecodeOutput(const Args& a, const std::string& path)
      : path_(path), out_(a.str("output", "")), md5_(a.has("md5")), vmd5_(a.has("vertices-md5")), json_(a.has("json")), per_seq_(a.has("per-sequence")),
        only_(a.has("sequence") ? static_cast<long long>(a.num("sequence", 0, 0, 0xFFFFFFFFll)) : -1), gltf_opt_{!a.has("gltf-meshes"), a.has("weld"), a.has("normals")} {
    ext_ = std::filesystem::path(out_).extension().string();
    if (out_.empty()) return;
    if (ext_ == ".obj" || ext_ == ".ply") {
      pattern_ = std::make_unique<FramePattern>(out_);
      pattern_->name(1);
    } else if (ext_ != ".raw" && ext_ != ".gltf" && ext_ != ".glb") {
      throw std::runtime_error(out_ + ": unknown output format (use frame_%04d.obj, frame_%04d.ply, .gltf, .glb or .raw)");
    } else if (!per_seq_) {
      check_output(out_, {path}, a.overwrite());
      if (ext_ == ".gltf") check_output(gltf_bin_name(out_), {path}, a.overwrite());
    }
    if ((a.has("weld") || a.has("normals") || a.has("gltf-meshes")) && ext_ != ".gltf" && ext_ != ".glb")
      throw UsageError("--weld, --normals and --gltf-meshes shape glTF output; " + out_ + " is not .gltf or .glb");
  }
  ~DecodeOutput() override {
    if (raw_) std::fclose(raw_);
  }
  void sequence(const SequenceInfo& s) override {
    finish_sequence();
    if (s.index > 0 && md5_ && !json_)
      std::printf("# sequence %u at byte %zu: %dx%d\n", s.index, s.offset, s.header.n, s.header.n);
    if (s.index > 0 && !out_.empty() && !per_seq_ && only_ < 0)
      throw std::runtime_error(path_ + ": byte " + std::to_string(s.offset) + ": sequence " + std::to_string(s.index) + " (" +
                               std::to_string(s.header.n) + "x" + std::to_string(s.header.n) +
                               ") follows sequence 0; choose one with --sequence K or write each with --per-sequence "
                               "(nothing written)");
    cur_ = s.header;
    layer_ = false;
    if (pattern_) pattern_ = std::make_unique<FramePattern>(sequence_name(out_, s.index, per_seq_));
    gltf_.clear();
    if (raw_) { std::fclose(raw_); raw_ = nullptr; }
  }
  void mesh(const SequenceInfo& s, const MeshHeader& h) override {
    if (only_ >= 0 && static_cast<long long>(s.index) != only_) return;
    mesh_ = h;
    layer_ = ext_ != ".raw";  // raw output keeps the geometry images' samples
  }
  // The original mesh of a frame (§17): in place of the grid for .obj, .ply and glTF output.
  void vertices(const SequenceInfo& s, const VertexFrame& v) override {
    const bool selected = only_ < 0 || static_cast<long long>(s.index) == only_;
    if (vmd5_ && selected) digest(s, v.display, v.type, "vertices_md5", vertices_md5(v));
    if (out_.empty() || !selected || !layer_) return;
    const std::vector<Vec3> pos = vertex_coordinates(v, cur_);
    if (pattern_) {
      const std::string tmp = staged_.stage(pattern_->name(uint64_t{v.display} + 1));
      write_file_atomic(tmp, original_mesh_file(pos, mesh_, ext_, uint64_t{v.display} + 1));
    } else {
      FloatImage img;
      for (int c = 0; c < kChannels; ++c) {
        img.c[c].resize(pos.size());
        for (size_t i = 0; i < pos.size(); ++i) img.c[c][i] = pos[i][c];
      }
      gltf_bytes_ += pos.size() * kChannels * sizeof(double);
      if (gltf_bytes_ > kMaxGltfBytes)
        throw std::runtime_error(sequence_name(out_, s.index, per_seq_) + ": a glTF file of this sequence would hold more than " +
                                 std::to_string(kMaxGltfBytes >> 20) + " MiB of frames in memory; write frame files instead (nothing written)");
      gltf_[v.display] = std::move(img);
      gltf_name_ = sequence_name(out_, s.index, per_seq_);
      gltf_n_ = 0;
    }
  }
  void frame(const SequenceInfo& s, const DecodedFrame& f) override {
    const bool selected = only_ < 0 || static_cast<long long>(s.index) == only_;
    if (md5_ && selected) digest(s, f.display, f.type, "md5", frame_md5(f));
    if (out_.empty() || !selected || layer_) return;
    const std::string name = sequence_name(out_, s.index, per_seq_);
    if (pattern_) {
      const std::string tmp = staged_.stage(pattern_->name(uint64_t{f.display} + 1));
      write_file_atomic(tmp, mesh_file(dequantize(f, cur_), ext_, uint64_t{f.display} + 1));
    } else if (ext_ == ".raw") {
      if (!raw_) {
        raw_path_ = staged_.stage(name);
        raw_ = std::fopen(raw_path_.c_str(), "wb");
        if (!raw_) throw std::runtime_error(name + ": cannot create: " + std::strerror(errno));
        raw_frame_ = static_cast<uint64_t>(f.n) * f.n * kChannels * 2;
        raw_frames_ = 0;
      }
      raw_frames_ = std::max<uint64_t>(raw_frames_, uint64_t{f.display} + 1);
      std::vector<uint8_t> b;
      b.reserve(raw_frame_);
      for (int c = 0; c < kChannels; ++c)
        for (int i = 0; i < f.n * f.n; ++i) {
          const uint16_t v = static_cast<uint16_t>(f.plane[c][i]);
          b.push_back(static_cast<uint8_t>(v));
          b.push_back(static_cast<uint8_t>(v >> 8));
        }
      if (fseeko(raw_, static_cast<off_t>(raw_frame_ * f.display), SEEK_SET) != 0 || std::fwrite(b.data(), 1, b.size(), raw_) != b.size())
        throw std::runtime_error(name + ": write error: " + std::strerror(errno));
    } else {
      // One glTF file holds every frame of its sequence: bounded, or refused with a way out.
      gltf_bytes_ += static_cast<uint64_t>(f.n) * f.n * kChannels * sizeof(double);
      if (gltf_bytes_ > kMaxGltfBytes)
        throw std::runtime_error(name + ": a glTF file of this sequence would hold more than " +
                                 std::to_string(kMaxGltfBytes >> 20) + " MiB of frames in memory; write frame files "
                                 "(frame_%04d.obj or .ply) or .raw instead (nothing written)");
      gltf_[f.display] = dequantize(f, cur_);
      gltf_name_ = name;
      gltf_n_ = f.n;
    }
  }
  // Ends the last sequence and moves every output into place (unless nothing may be written).
  void finish(bool write, bool overwrite) {
    finish_sequence();
    if (write) staged_.commit(overwrite);
  }
  json frames_json() const { return frames_; }

 private:
  // A frame's digest: a "display md5" line, or a JSON entry under `key` with --json.
  void digest(const SequenceInfo& s, uint32_t display, FrameType type, const char* key, const std::string& md5) {
    if (json_) frames_.push_back({{"sequence", s.index}, {"display", display}, {"type", type_name(type)}, {key, md5}});
    else std::printf("%u %s\n", display, md5.c_str());
  }
  void finish_sequence() {
    if (raw_) {
      // The file ends with the last decoded display index (missing frames before it are holes).
      const bool ok = std::fflush(raw_) == 0 && ::ftruncate(fileno(raw_), static_cast<off_t>(raw_frames_ * raw_frame_)) == 0;
      const bool closed = std::fclose(raw_) == 0;
      raw_ = nullptr;
      if (!ok || !closed) throw std::runtime_error(raw_path_ + ": write error");
    }
    if (!gltf_.empty()) {
      DecodedVideo v;
      v.n = gltf_n_;
      if (layer_) v.faces = mesh_.faces;
      v.fps = cur_.fps_den ? static_cast<double>(cur_.fps_num) / cur_.fps_den : 30;
      for (auto& [d, img] : gltf_) {
        v.display.push_back(d);
        v.frames.push_back(std::move(img));
      }
      gltf_.clear();
      gltf_bytes_ = 0;
      write_gltf(v, gltf_name_, gltf_opt_, &staged_);
    }
  }
  std::string path_, out_, ext_;
  bool md5_, vmd5_, json_, per_seq_;
  long long only_;
  GltfExport gltf_opt_;
  std::unique_ptr<FramePattern> pattern_;
  StagedFiles staged_;
  SequenceHeader cur_{};
  MeshHeader mesh_;
  bool layer_ = false;  // the sequence's frames are written as its original mesh
  std::FILE* raw_ = nullptr;
  std::string raw_path_;
  uint64_t raw_frame_ = 0, raw_frames_ = 0;
  static constexpr uint64_t kMaxGltfBytes = 1ull << 30;  // the writer makes about three more copies
  std::map<uint32_t, FloatImage> gltf_;
  uint64_t gltf_bytes_ = 0;
  std::string gltf_name_;
  int gltf_n_ = 0;
  json frames_ = json::array();
};

std::string list_missing(const std::vector<uint32_t>& m) {
  std::string s;
  for (size_t i = 0; i < m.size() && i < 20; ++i) s += (i ? ", " : "") + std::to_string(m[i]);
  if (m.size() > 20) s += ", ... (" + std::to_string(m.size()) + " in all)";
  return s;
}

// VID:PID as hex digits, e.g. 1209:0001.
void parse_id(const std::string& t, usb::Link::Options* o) {
  unsigned vid = 0, pid = 0;
  char tail = 0;
  if (std::sscanf(t.c_str(), "%x:%x%c", &vid, &pid, &tail) != 2 || vid > 0xFFFF || pid > 0xFFFF)
    throw UsageError("--id wants VID:PID in hex, e.g. 1209:0001, got '" + t + "'");
  o->vid = static_cast<uint16_t>(vid);
  o->pid = static_cast<uint16_t>(pid);
}

int cmd_device(const Args& a) {
  usb::Link::Options o;
  if (a.has("id")) parse_id(a.str("id", ""), &o);
  const std::vector<usb::BoardInfo> boards = usb::Link::list(o);
  if (boards.empty()) std::printf("no gv board %04x:%04x attached\n", o.vid, o.pid);
  for (const usb::BoardInfo& b : boards)
    std::printf("bus %03d device %03d  %04x:%04x  protocol %u firmware %u  core ID %08x CAPS %08x  stream buffer %u B, "
                "replies %u B, core memory %u B\n",
                b.bus, b.address, o.vid, o.pid, b.protocol, b.firmware, b.core_id, b.core_caps, b.stream_buffer,
                b.reply_buffer, b.core_memory);
  return 0;
}

int cmd_view(const Args& a) {
  ViewOptions v;
  v.file = a.pos.at(0);
  v.root = a.str("root", "");
  v.host = a.str("host", v.host);
  v.port = static_cast<int>(a.num("port", v.port, 0, 65535));
  v.throttle = static_cast<uint64_t>(a.num("throttle", 0, 0, 1ll << 40));
  v.seconds = a.real("seconds", 0, 0, 1e9, true);
  std::string q;
  if (a.has("lod")) {
    const std::string l = a.str("lod", "auto");
    if (l != "auto") a.num("lod", 0, 0, kMaxLevels);  // a number in range, or a usage error
    q += "lod=" + l;
  }
  if (a.has("frame")) q += std::string(q.empty() ? "" : "&") + "frame=" + std::to_string(a.num("frame", 0, 0, 0xFFFFFFFFll));
  v.query = q;
  serve_view(v, [&](const std::string& url, const std::string& root) {
    inform("gv view: " + v.file + " and the player (" + root + ") on " + url.substr(0, url.find('/', 7)) +
           (v.seconds > 0 ? " for " + std::to_string(static_cast<long long>(std::ceil(v.seconds))) + " s" : "; Ctrl-C stops"));
    std::printf("%s\n", url.c_str());
    std::fflush(stdout);
  });
  return 0;
}

int cmd_play(const Args& a) {
  if (!a.has("device") && !a.has("emulated")) throw UsageError("say which board: --device (a board over USB) or --emulated");
  const std::string path = a.pos[0];
  const int lod = static_cast<int>(a.num("lod", 0, 0, 15));
  usb::Link::Options o;
  if (a.has("id")) parse_id(a.str("id", ""), &o);
  o.timeout_ms = static_cast<unsigned>(a.num("timeout", 10000, 100, 600000));
#ifdef GV_HAVE_RTL
  // --emulated re-runs gv under umockdev's preload library first, before the stream is read, so
  // that FILE.gv may be standard input.
  if (a.has("emulated") && !UsbBoard::in_mock_environment()) {
    const char* old = std::getenv("LD_PRELOAD");
    const std::string pre = std::string("libumockdev-preload.so.0") + (old && *old ? std::string(":") + old : "");
    setenv("LD_PRELOAD", pre.c_str(), 1);
    execv("/proc/self/exe", g_argv);
    throw std::runtime_error(std::string("cannot re-run under umockdev's preload library: ") + std::strerror(errno));
  }
#endif
  const std::vector<uint8_t> data = read_file(path);
  DecodeLimits model;
  model.kernels = &reference_kernels();
  const StreamFrames want = decode_frames(path, data, lod, nullptr, model);  // the model's frames, decode order
#ifdef GV_HAVE_RTL
  std::unique_ptr<sim::CoreSim> core;
  std::unique_ptr<UsbBoard> board;
  if (a.has("emulated")) {
    core = std::make_unique<sim::CoreSim>(size_t{16} << 20);
    board = std::make_unique<UsbBoard>(core->bus());
  }
#else
  if (a.has("emulated")) throw UsageError("--emulated: not built with the RTL core (-DGV_BUILD_RTL=ON)");
#endif
  {
    usb::Link probe(o);  // which board, before the stream starts
    std::printf("play     %s to board %04x:%04x on bus %03d device %03d%s (protocol %u, core %08x)\n", path.c_str(), o.vid,
                o.pid, probe.info().bus, probe.info().address, a.has("emulated") ? " (emulated: firmware on the RTL core)" : "",
                probe.info().protocol, probe.info().core_id);
  }
  std::map<uint32_t, std::string> model_md5;  // display index -> the model's MD5
  for (const auto& [display, md5] : want.md5) model_md5[display] = md5;
  // --readback: the frames as the board sends them back, written as gv decode -o writes them.
  std::unique_ptr<DecodeOutput> readback;
  SequenceInfo seq;
  DecodedFrame back{};
  std::vector<Sample> back_samples;
  size_t back_area = 0;
  uint32_t back_frames = 0;
  if (a.has("readback")) {
    Args ra;
    ra.opt["output"] = a.str("readback", "");
    if (a.overwrite()) ra.opt["overwrite"] = "";
    readback = std::make_unique<DecodeOutput>(ra, path);
    if (peek_sequence_header(data.data(), data.size(), &seq.header) != Status::kOk)
      throw std::runtime_error(path + ": --readback: no sequence header");
    seq.header.stitch_groups = seq.header.stitch_runs = nullptr;
  }
  uint32_t frames = 0, matched = 0, errors = 0, resumes = 0;
  uint64_t cycles = 0;
  Progress bar("play", want.md5.size());
  const unsigned wait_ms = static_cast<unsigned>(a.num("wait", 10000, 0, 3600000));
  const usb::PlayStats st = usb::play_resuming(
      o, data.data(), data.size(),
      static_cast<uint16_t>((lod << fw::usb::kLodShift) | (readback ? fw::usb::kReadback : 0)), wait_ms, 3,
      [&](const usb::Reply& r) {
        if (readback && r.kind == fw::usb::kSequence && seq.m == 0) {
          seq.m = r.m;
          readback->sequence(seq);
        }
        if (readback && r.kind == fw::usb::kFrame) {
          back = DecodedFrame{};
          back.display = r.display;
          back.type = static_cast<FrameType>(r.type);
          back.n = r.m;
          back_area = static_cast<size_t>(r.m) * static_cast<size_t>(r.m);
          back_samples.clear();
        }
        if (readback && r.kind == fw::usb::kSamples && r.first == back_samples.size()) {
          back_samples.insert(back_samples.end(), r.samples.begin(), r.samples.end());
          if (back_area > 0 && back_samples.size() == kChannels * back_area) {
            for (int c = 0; c < kChannels; ++c) back.plane[c] = back_samples.data() + c * back_area;
            readback->frame(seq, back);
            ++back_frames;
          }
        }
        if (r.kind == fw::usb::kFrame) {
          const auto it = model_md5.find(r.display);
          const bool ok = it != model_md5.end() && it->second == r.md5;
          matched += ok;
          cycles += r.cycles[0];
          if (!ok)
            std::fprintf(stderr, "%s: frame %u (display %u): the board's MD5 %s differs from the model's %s\n", path.c_str(),
                         r.index, r.display, r.md5.c_str(), it != model_md5.end() ? it->second.c_str() : "(no such frame)");
          bar.tick(++frames);
        } else if (r.kind == fw::usb::kError) {
          ++errors;
          std::fprintf(stderr, "%s: byte %u: the board reports: %s%s\n", path.c_str(), r.offset,
                       r.skipped ? "frame skipped until the next I-frame: " : "", status_text(static_cast<Status>(r.status)));
        }
      },
      [&](const std::string& e) {
        resumes += e.rfind("resuming", 0) == 0;
        std::fprintf(stderr, "%s: %s\n", path.c_str(), e.c_str());
      });
  bar.finish();
  std::printf("play     %u frames, %u equal to the model's%s\n", frames, matched,
              frames == matched && frames == want.md5.size() ? ": every frame matched bit for bit" : "");
  std::printf("play     %.2f s: %.1f frames/s, link %.1f kB/s out, %.1f kB/s in; the core: %.0f cycles/frame\n", st.seconds,
              frames / st.seconds, st.bytes_out / st.seconds / 1e3, st.bytes_in / st.seconds / 1e3,
              frames ? static_cast<double>(cycles) / frames : 0.0);
#ifdef GV_HAVE_RTL
  if (board && !board->fault().empty()) std::fprintf(stderr, "%s: the emulated board: %s\n", path.c_str(), board->fault().c_str());
#endif
  const bool clean = frames == matched && frames == want.md5.size() && errors == 0 && resumes == 0;
  if (readback) {
    const bool all = clean && back_frames == frames;
    readback->finish(all, a.overwrite());
    if (all) std::printf("play     %u frames read back from the board to %s\n", back_frames, a.str("readback", "").c_str());
    else std::fprintf(stderr, "%s: nothing written to %s (not every frame came back equal to the model's)\n", path.c_str(),
                      a.str("readback", "").c_str());
  }
  return clean ? 0 : 1;
}

int cmd_decode(const Args& a) {
  const std::string path = a.pos[0];
  if (a.has("sequence") && a.has("per-sequence")) throw UsageError("--sequence and --per-sequence exclude each other");
  const int lod = static_cast<int>(a.num("lod", 0, 0, kMaxLevels));
  DecodeOutput out(a, path);
  Progress bar("decode", 0);
  const auto t0 = std::chrono::steady_clock::now();
  const DecodeReport rep = decode_file(path, lod, limits_from(a), out, &bar);
  for (const std::string& e : rep.messages()) std::fprintf(stderr, "%s\n", e.c_str());
  const bool keep = a.has("keep-going");
  uint64_t missing = 0;
  json seqs = json::array();
  for (const SequenceInfo& s : rep.sequences) {
    const std::vector<uint32_t> m = s.missing();
    missing += m.size();
    if (!m.empty())
      std::fprintf(stderr, "%s: sequence %u: %zu of %u frames missing (display index): %s\n", path.c_str(), s.index, m.size(),
                   s.expected(), list_missing(m).c_str());
    seqs.push_back({{"index", s.index}, {"offset", s.offset}, {"header", header_json(s.header)}, {"decoded_grid", s.m},
                    {"decoded", s.decoded}, {"expected", s.expected()}, {"missing", m}});
  }
  const bool clean = rep.clean() && missing == 0;
  const bool write = a.has("output") && (clean || keep);
  out.finish(write, a.overwrite());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (a.has("output") && !write)
    std::fprintf(stderr, "%s: nothing written to %s (the stream is damaged; --keep-going writes the frames that decoded)\n",
                 path.c_str(), a.str("output", "").c_str());
  if (a.has("json")) {
    json errs = json::array();
    for (const StreamError& e : rep.errors)
      errs.push_back({{"offset", e.offset}, {"status", status_text(e.status)}, {"skipped", e.skipped}, {"message", e.text}});
    json doc = {{"file", path}, {"bytes", rep.bytes}, {"lod", lod}, {"sequences", seqs}, {"errors", errs},
                {"frames_decoded", rep.summary.frames}, {"written", write}, {"seconds", seconds}, {"threads", fast::threads()}};
    if (a.has("md5") || a.has("vertices-md5")) doc["frames"] = out.frames_json();
    std::printf("%s\n", doc.dump().c_str());
  }
  inform(path + ": " + std::to_string(rep.summary.frames) + " frames decoded in " + std::to_string(rep.sequences.size()) +
         " sequences, " + std::to_string(rep.summary.errors) + " errors, " + std::to_string(rep.summary.skipped) +
         " frames skipped, " + std::to_string(missing) + " missing");
  char rate[160];
  const Kernels* k = limits_from(a).kernels;
  std::snprintf(rate, sizeof rate, "  %.3f s with the output written: %.1f frames/s (%s kernels, %d thread%s)", seconds,
                seconds > 0 ? rep.summary.frames / seconds : 0.0, k ? k->name : fast::best().name, k ? 1 : fast::threads(),
                k || fast::threads() == 1 ? "" : "s");
  inform(rate);
  return clean ? 0 : 1;
}

// A sequence of triangle meshes: a mesh animation, or a prepared folder's geometry images.
struct Surfaces {
  std::vector<TriMesh> frames;
  bool shared_connectivity = false;  // every frame has the same faces (vertex RMS applies)
};

Surfaces load_surfaces(const std::string& path) {
  Surfaces s;
  if (is_prepared_dir(path)) {
    const GeometryVideo v = read_prepared(path);
    const std::vector<Tri> tris = grid_triangles(v.n);
    for (const GeometryImage& f : v.frames) s.frames.push_back(grid_mesh(f, tris));
    s.shared_connectivity = true;
    return s;
  }
  std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".gltf" || ext == ".glb") {
    const MeshAnimation a = load_animation(path);
    for (const auto& p : a.positions) s.frames.push_back(TriMesh{p, a.faces});
    s.shared_connectivity = true;
    return s;
  }
  // Frames are read one by one: a per-frame codec (Draco) may reorder each frame differently.
  for (const std::string& f : frame_files(path)) {
    MeshFrame m = read_mesh(f);
    s.frames.push_back(TriMesh{std::move(m.vertices), std::move(m.faces)});
  }
  s.shared_connectivity = true;
  for (const TriMesh& m : s.frames) s.shared_connectivity &= m.f == s.frames[0].f;
  return s;
}

// The paths an input argument reads: the argument itself and, for a mesh sequence, its files.
std::vector<std::string> input_paths(const std::string& input) {
  std::vector<std::string> r{input};
  try {
    const std::string ext = std::filesystem::path(input).extension().string();
    if (!is_prepared_dir(input) && ext != ".gltf" && ext != ".glb")
      for (const std::string& f : frame_files(input)) r.push_back(f);
  } catch (const std::exception&) {
    // reading the input reports what is wrong with it
  }
  return r;
}

// ... or, for meshes already loaded by load_surfaces, the vertices the faces use (as load_animation
// counts them after dropping unused ones); glTF input is counted as loaded.
size_t original_vertices(const std::string& input, const Surfaces& s) {
  if (is_prepared_dir(input)) return prepared_vertices(input);
  if (!s.shared_connectivity) throw std::runtime_error(input + ": frames differ in connectivity: connectivity differs");
  const std::string ext = std::filesystem::path(input).extension().string();
  if (ext == ".gltf" || ext == ".glb") return s.frames[0].v.size();
  std::vector<char> used(s.frames[0].v.size(), 0);
  for (const Tri& t : s.frames[0].f)
    for (int v : t) used[v] = 1;
  return static_cast<size_t>(std::count(used.begin(), used.end(), 1));
}

// gv encode --connectivity original: the grid size chosen by trial unless --size is given, and one
// --stretch auto|first|all: which frames the parametrization's stretch is minimized over.
void stretch_option(const Args& a, PrepareOptions& opt) {
  if (!set_stretch(opt, a.str("stretch", "auto"))) throw UsageError("--stretch " + a.str("stretch", "") + ": auto, first or all");
}

// --size N, or auto (the default where meshes are resampled: PrepareOptions::choose_size).
bool size_given(const Args& a) { return a.has("size") && a.str("size", "") != "auto"; }
void size_option(const Args& a, PrepareOptions& opt) {
  opt.choose_size = !size_given(a);
  opt.gim.n = opt.choose_size ? opt.auto_grid[0] : static_cast<int>(a.num("size", 257, 3, kMaxGrid));
  if (opt.gim.n < 9 || default_levels(opt.gim.n) < opt.gim.lod || opt.gim.lod < 0)
    throw UsageError("--size " + std::to_string(opt.gim.n) + " with --lod " + std::to_string(opt.gim.lod) +
                     ": the grid must be c*2^L+1 (L >= lod), 9..4097");
}

// I-frame for the whole sequence unless --gop is (the layer's residuals chain from frame to frame).
int encode_original_cmd(const Args& a, EncodeConfig c, double share) {
  const std::string input = a.pos[0];
  const auto t0 = std::chrono::steady_clock::now();
  MeshAnimation m = load_animation(input);
  for (const std::string& note : m.notes) inform("note: " + note);
  validate(m);
  OriginalConfig oc;
  oc.bpv = c.bpv;
  if (a.has("layer-share")) oc.shares = {share};
  if (!a.has("gop")) c.gop = static_cast<int>(std::min<size_t>(m.frame_count(), 100000));
  oc.gim = c;
  if (a.has("bframes")) oc.bframes = {c.bframes};
  if (a.str("pbits", "auto") != "auto") oc.p_shares.clear();  // the share given
  PrepareOptions popt;
  stretch_option(a, popt);
  oc.choose_stretch = popt.choose_stretch;
  oc.stretch_all_frames = popt.gim.stretch.all_frames;
  if (size_given(a)) {
    const int n = static_cast<int>(a.num("size", 257, 3, kMaxGrid));
    if (default_levels(n) < 2) throw UsageError("--size " + std::to_string(n) + ": the grid must be c*2^L+1 with L >= 2");
    oc.sizes = {n};
  }
  const OriginalResult r = encode_original(m, oc, [](const std::string& st) { inform(st); });
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_file_atomic(a.str("output", ""), r.stream);
  int ni = 0, np = 0, nb = 0;
  for (const auto& i : r.frames) (i.type == FrameType::kI ? ni : i.type == FrameType::kP ? np : nb)++;
  const size_t verts = m.vertex_count(), frames = m.frame_count();
  char w[64] = "";
  if (r.fit_weight > 0) std::snprintf(w, sizeof w, ", fitted to the vertices (weight %.3g)", r.fit_weight);
  const std::string fit = w;
  char b[704];
  std::snprintf(b, sizeof b,
                "%s: %zu bytes, %zu frames (%d I, %d P, %d B), %.3f bits per vertex per frame (%zu vertices), original connectivity\n"
                "  grid %dx%d, %d B-frames, layer share %.2f (of %zu tried; probe L2 %.4f x 1e-4), P-frame share %.2f, geometry images %s%s, stretch over %s, %llu bytes, mesh header %llu, vertex packets %llu (steps %u/%u in 1/16 sample, tangent ratio %.1f, rounding %.2f)\n"
                "  prepare and encode %.1f s (%.1f frames/s)",
                a.str("output", "").c_str(), r.stream.size(), frames, ni, np, nb,
                8.0 * r.stream.size() / (static_cast<double>(verts) * frames), verts, r.n, r.n, r.bframes, r.share, r.tried.size(), r.probe_l2_e4, r.p_share, r.slope ? "at constant slope" : "at their shares",
                fit.c_str(),
                r.stretch_all_frames ? "every frame" : "the first frame",
                static_cast<unsigned long long>(r.gim_bytes), static_cast<unsigned long long>(r.layer.mesh_bytes),
                static_cast<unsigned long long>(r.layer.vertex_bytes), r.layer.step_t, r.layer.step_n, r.layer.tangent_ratio, r.layer.rounding, secs, frames / secs);
  summary(a.str("output", ""), b);
  return 0;
}

int cmd_encode(const Args& a) {
  EncodeConfig c;
  // At most 250 frames from one I-frame to the next (x264's and x265's default keyint, 8.3 s at
  // 30 frames/s): the content places the others (--predict auto's scene changes). Longer GOPs
  // spend fewer bits on I-frames and let a loop's repeats copy frames further back: cowheavy at
  // 513x513, 2 bpvf, L2 13.51 against 13.87 with 60 frames. A seek decodes from the I-frame at or
  // before the frame: at most 250 frames, about 0.6 s at gv decode's 420 frames/s on cowheavy.
  c.gop = static_cast<int>(a.num("gop", 250, 1, 100000));
  c.bframes = static_cast<int>(a.num("bframes", 1, 0, 16));
  c.patches = static_cast<int>(a.num("patches", 4, 1, kMaxPatchGrid));
  c.bpv = a.real("bpv", 4.0, 0, 1e6, true);
  c.quality = a.real("quality", 0.0, 0, 1e9);
  c.lossless = a.has("lossless");
  // --pbits auto (the default at a rate): rate allocation by measured distortion, the P-frame
  // share of kAutoPShares that leaves the least sample error.
  const bool auto_p = a.str("pbits", "auto") == "auto";
  c.p_share = auto_p ? 0.3 : a.real("pbits", 0.3, 0, 100, true);
  // One B-frame between references at 0.06 of an I-frame's bits (Table 6.2 gives 0.3 and no
  // B-frames): measured by gv eval on cowheavy and horse-gallop, one B-frame is 2-9% lower in L2
  // than none at 1, 2, 4 and 8 bpvf, and two or three lose to one. Since B-frames may predict
  // with identity transforms (side information of 9 blend coefficients, or 9 bits for the even
  // blend, instead of 33 coefficients), 0.06 is lower than 0.1 at 1, 2, 4 and 8 bpvf on both (257x257: cowheavy 28.48, 14.10, 7.66,
  // 4.47 against 28.94, 14.26, 7.74, 4.52); at 2 bpvf on cowheavy 0.05 gives 14.23, 0.08 14.16,
  // 0.12 14.62.
  c.b_share = a.real("bbits", 0.06, 0, 100, true);
  c.repeats = a.str("repeats", "on") == "on";
  c.slope = a.str("allocate", "slope") == "slope";
  if (a.has("filter")) c.filter = filter_by_name(a.str("filter", ""));
  const std::string pred = a.str("predict", "auto");
  c.choose = pred == "auto";
  if (!c.choose) c.pmode = mode_by_name(pred);
  c.close_call = a.real("close-call", c.close_call, 0, 1e6);
  if (a.has("blend")) c.bmode = a.str("blend", "") == "global" ? BlendMode::kGlobal : BlendMode::kLocal;
  fps_option(a, c);
  if (c.gop < 1 || c.bframes < 0 || c.bframes > 16 || c.patches < 1 || c.patches > kMaxPatchGrid || c.bpv <= 0 ||
      c.quality < 0 || c.p_share <= 0 || c.b_share <= 0)
    throw UsageError("option out of range (--gop >= 1, --bframes 0..16, --patches 1..16, --bpv > 0, --quality >= 0, --pbits/--bbits > 0)");
  const std::string input = a.pos[0];
  const bool original = a.str("connectivity", "grid") == "original";
  const double share = a.real("layer-share", 0.65, 0, 1);
  if (a.has("layer-share") && !original) throw UsageError("--layer-share applies to --connectivity original");
  if (original && (share <= 0 || share >= 1)) throw UsageError("--layer-share wants a value between 0 and 1");
  if (original && (c.lossless || c.quality > 0)) throw UsageError("--connectivity original codes at a rate: use --bpv");
  if (original && is_prepared_dir(input))
    throw UsageError("--connectivity original needs the mesh animation as INPUT (a prepared folder does not hold the original meshes)");
  check_output(a.str("output", ""), input_paths(input), a.overwrite());
  if (original) return encode_original_cmd(a, c, share);
  GeometryVideo video;
  size_t verts = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const bool prepared = is_prepared_dir(input);
  if (prepared) {
    video = read_prepared(input);
    verts = prepared_vertices(input);
    if (size_given(a) && a.num("size", 0, 3, kMaxGrid) != video.n)
      throw UsageError("--size " + a.str("size", "") + ": " + input + " is a prepared folder of " + std::to_string(video.n) + "x" +
                       std::to_string(video.n) + " geometry images; --size applies to mesh input (run gv prepare again to resample)");
  } else {
    MeshAnimation m = load_animation(input);
    for (const std::string& note : m.notes) inform("note: " + note);
    validate(m);
    PrepareOptions opt;
    size_option(a, opt);
    stretch_option(a, opt);
    Prepared p = prepare(m, opt, [](const std::string& st) { inform("prepare: " + st); });
    if (opt.choose_size) inform("prepare: grid " + p.grid_choice);
    video = std::move(p.video);
    verts = m.vertex_count();
  }
  const double t_prep = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const int frames = static_cast<int>(video.frames.size());
  const auto t1 = std::chrono::steady_clock::now();
  double p_chosen = 0;
  c.keep_recon = false;
  const EncodeResult r = encode_prepared(video, c, static_cast<double>(verts), auto_p, &p_chosen);
  const bool search = p_chosen > 0;
  const double t_enc = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  if (r.local_fallbacks)
    inform("note: " + std::to_string(r.local_fallbacks) + " frames used global transforms and blends: the local ones' side "
           "information alone exceeded their share of --bpv");
  write_file_atomic(a.str("output", ""), r.stream);
  int ni = 0, np = 0, nb = 0;
  for (const auto& i : r.info) (i.type == FrameType::kI ? ni : i.type == FrameType::kP ? np : nb)++;
  char b[768];
  std::snprintf(b, sizeof b,
                "%s: %zu bytes, %d frames (%d I, %d P, %d B%s), %.3f bits per vertex per frame (%zu vertices)\n"
                "  %s %.1f s, encode %.1f s (%.1f frames/s)%s%s",
                a.str("output", "").c_str(), r.stream.size(), frames, ni, np, nb,
                r.repeats ? ("; " + std::to_string(r.repeats) + " copies of earlier frames").c_str() : "",
                8.0 * r.stream.size() / (static_cast<double>(verts) * frames), verts,
                prepared ? "read" : "prepare", t_prep, t_enc, frames / t_enc,
                search ? (", P-frame share " + std::to_string(p_chosen).substr(0, 4) + " (of 0.2, 0.25, 0.3: the least sample error)").c_str() : "",
                r.allocation.empty() ? "" : ("\n  allocation: " + r.allocation).c_str());
  summary(a.str("output", ""), b);
  return 0;
}

// gv convert: a mesh animation as one glTF 2.0 file (morph targets, or a mesh per frame), its
// vertices and faces as gv reads them: what engines and glTF tools such as gltfpack take.
int cmd_convert(const Args& a) {
  const std::string input = a.pos[0], out = a.str("output", "");
  const std::string ext = std::filesystem::path(out).extension().string();
  if (ext != ".gltf" && ext != ".glb") throw UsageError(out + ": gv convert writes .gltf or .glb");
  check_output(out, input_paths(input), a.overwrite());
  if (ext == ".gltf") check_output(gltf_bin_name(out), input_paths(input), a.overwrite());
  EncodeConfig fps;
  fps_option(a, fps);
  MeshAnimation m = load_animation(input);
  for (const std::string& note : m.notes) inform("note: " + note);
  validate(m);
  DecodedVideo v;
  v.fps = static_cast<double>(fps.fps_num) / fps.fps_den;
  for (const Tri& t : m.faces) v.faces.push_back({static_cast<uint32_t>(t[0]), static_cast<uint32_t>(t[1]), static_cast<uint32_t>(t[2])});
  for (size_t f = 0; f < m.frame_count(); ++f) {
    FloatImage img;
    for (int c = 0; c < kChannels; ++c) {
      img.c[c].resize(m.vertex_count());
      for (size_t i = 0; i < m.vertex_count(); ++i) img.c[c][i] = m.positions[f][i][c];
    }
    v.display.push_back(static_cast<uint32_t>(f));
    v.frames.push_back(std::move(img));
  }
  write_gltf(v, out, GltfExport{!a.has("gltf-meshes"), false, a.has("normals")});
  summary(out, out + ": " + std::to_string(m.frame_count()) + " frames of " + std::to_string(m.vertex_count()) + " vertices and " +
                   std::to_string(m.faces.size()) + " faces");
  return 0;
}

// gv estimate: the platform model (platform/) on a stream, or a sequence encoded with the given
// settings, for one device description or a sweep of one of its parameters.
struct SweepPoint {
  double value = 0;
  platform::Device device;
  double bpv = 0;
};

std::vector<double> sweep_values(const std::string& spec, const std::string& what) {
  std::vector<double> v;
  auto number = [&](const std::string& t) {
    char* end = nullptr;
    const double x = std::strtod(t.c_str(), &end);
    if (t.empty() || *end || !std::isfinite(x) || x <= 0) throw UsageError("--sweep " + what + ": '" + t + "' is not a positive number");
    return x;
  };
  if (spec.find(':') != std::string::npos) {  // A:B:STEP
    const size_t p1 = spec.find(':'), p2 = spec.find(':', p1 + 1);
    if (p2 == std::string::npos) throw UsageError("--sweep " + what + "=A:B:STEP wants three numbers");
    const double a = number(spec.substr(0, p1)), b = number(spec.substr(p1 + 1, p2 - p1 - 1)), st = number(spec.substr(p2 + 1));
    if (b < a) throw UsageError("--sweep " + what + "=A:B:STEP wants A <= B");
    for (double x = a; x <= b * (1 + 1e-9) && v.size() <= 200; x += st) v.push_back(x);
  } else {
    size_t at = 0;
    while (at <= spec.size() && v.size() <= 200) {
      const size_t c = spec.find(',', at);
      v.push_back(number(spec.substr(at, c == std::string::npos ? std::string::npos : c - at)));
      if (c == std::string::npos) break;
      at = c + 1;
    }
  }
  if (v.empty() || v.size() > 200) throw UsageError("--sweep " + what + ": 1 to 200 values");
  return v;
}

int cmd_estimate(const Args& a) {
  platform::Device base;
  try {
    base = platform::preset(a.str("device", "up5k"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--device: ") + e.what());
  }
  if (a.has("link")) {
    const std::string l = a.str("link", "");
    if (l == "usb-fs") base.link = platform::Link::kUsbFull;
    else if (l == "usb-hs") base.link = platform::Link::kUsbHigh;
    else if (l == "spi") base.link = platform::Link::kSpi;
    else throw UsageError("--link " + l + ": usb-fs, usb-hs or spi");
  }
  base.spi_mhz = a.real("spi-mhz", base.spi_mhz, 0, 1000, true);
  base.spi_lanes = static_cast<int>(a.num("spi-lanes", base.spi_lanes, 1, 4));
  if (base.spi_lanes != 1 && base.spi_lanes != 4) throw UsageError("--spi-lanes: 1 or 4");
  base.mcu_mhz = a.real("mcu-mhz", base.mcu_mhz, 0, 10000, true);
  base.mcu_cpi = a.real("mcu-cpi", base.mcu_cpi, 0, 100, true);
  base.mem_mbps = a.real("mem-mbps", base.mem_mbps, 0, 1e6, true);
  base.core_mhz = a.real("core-mhz", base.core_mhz, 0, 10000, true);
  if (a.has("core")) {
    const std::string c = a.str("core", "");
    if (c != "fast" && c != "low-area") throw UsageError("--core " + c + ": fast or low-area");
    base.low_area = c == "low-area";
  }
  if (a.has("core-model")) {
    const std::string m = a.str("core-model", "");
    if (m != "timed" && m != "rtl") throw UsageError("--core-model " + m + ": timed or rtl");
    base.rtl = m == "rtl";
    if (base.rtl && base.low_area) throw UsageError("--core-model rtl: the verilated core here is the fast one (--core fast)");
  }
  base.md5 = !a.has("no-md5");
  base.lod = static_cast<int>(a.num("lod", 0, 0, kMaxLevels));
  const std::string input = a.pos[0];
  const bool stream_input = !std::filesystem::is_directory(input) && std::filesystem::path(input).extension() == ".gv";
  // The sweep.
  std::string param;
  std::vector<double> values;
  if (a.has("sweep")) {
    const std::string sw = a.str("sweep", "");
    const size_t eq = sw.find('=');
    if (eq == std::string::npos) throw UsageError("--sweep wants PARAM=A:B:STEP or PARAM=V1,V2,...");
    param = sw.substr(0, eq);
    static const char* const kParams[] = {"core-mhz", "mcu-mhz", "mcu-cpi", "mem-mbps", "spi-mhz", "bpv"};
    if (std::none_of(std::begin(kParams), std::end(kParams), [&](const char* p) { return param == p; }))
      throw UsageError("--sweep " + param + ": core-mhz, mcu-mhz, mcu-cpi, mem-mbps, spi-mhz or bpv");
    if (param == "bpv" && stream_input) throw UsageError("--sweep bpv needs a sequence (meshes or a prepared folder), not a stream");
    values = sweep_values(sw.substr(eq + 1), param);
    if (!a.has("csv")) throw UsageError("--sweep writes its table to --csv FILE");
  }
  if (a.has("csv")) check_output(a.str("csv", ""), {input}, a.overwrite());
  if (a.has("plot")) {
    if (!a.has("sweep")) throw UsageError("--plot draws a --sweep");
    check_output(a.str("plot", ""), {input}, a.overwrite());
  }
  // The streams: the file, or the sequence encoded at each bit rate.
  const double bpv0 = a.real("bpv", 4.0, 0, 1e6, true);
  std::vector<double> rates{bpv0};
  if (param == "bpv") rates = values;
  std::vector<std::vector<uint8_t>> streams;
  if (stream_input) {
    streams.push_back(read_file(input));
  } else {
    GeometryVideo video;
    size_t verts = 0;
    if (is_prepared_dir(input)) {
      video = read_prepared(input);
      verts = prepared_vertices(input);
    } else {
      MeshAnimation m = load_animation(input);
      validate(m);
      PrepareOptions opt;
      opt.gim.n = static_cast<int>(a.num("size", 65, 3, kMaxGrid));
      video = prepare(m, opt, [](const std::string& st) { inform("prepare: " + st); }).video;
      verts = m.vertex_count();
    }
    for (double bpv : rates) {
      EncodeConfig c;
      c.n = video.n;
      c.frames = static_cast<int>(video.frames.size());
      c.gop = static_cast<int>(a.num("gop", 20, 1, 100000));
      c.bframes = static_cast<int>(a.num("bframes", 1, 0, 16));
      c.patches = std::min(static_cast<int>(a.num("patches", 4, 1, kMaxPatchGrid)), video.n);
      c.bpv = bpv;
      c.vertices = static_cast<double>(verts);
      c.choose = true;  // as gv encode's default --predict auto
      inform("gv estimate: encoding " + input + " at " + std::to_string(bpv) + " bits per vertex");
      streams.push_back(encode_video(video, c).stream);
    }
  }
  SequenceHeader h{};
  if (peek_sequence_header(streams[0].data(), streams[0].size(), &h) != Status::kOk)
    throw std::runtime_error(input + ": not a gv stream (no sequence header)");
  std::vector<SweepPoint> points;
  if (param.empty()) {
    points.push_back({0, base, bpv0});
  } else {
    for (double v : values) {
      SweepPoint p{v, base, param == "bpv" ? v : bpv0};
      if (param == "core-mhz") p.device.core_mhz = v;
      if (param == "mcu-mhz") p.device.mcu_mhz = v;
      if (param == "mcu-cpi") p.device.mcu_cpi = v;
      if (param == "mem-mbps") p.device.mem_mbps = v;
      if (param == "spi-mhz") p.device.spi_mhz = v;
      points.push_back(p);
    }
  }
  std::vector<std::pair<std::vector<uint8_t>, platform::Device>> jobs;
  for (size_t k = 0; k < points.size(); ++k) jobs.push_back({streams[param == "bpv" ? k : 0], points[k].device});
  inform("gv estimate: simulating " + std::to_string(jobs.size()) + " device" + (jobs.size() > 1 ? "s" : ""));
  const std::vector<platform::Result> results = platform::simulate(jobs);
  const platform::Device& d = base;
  std::printf("gv estimate: %s (%dx%d at lod %d) on %s: %s core%s at %g MHz, MCU %g MHz x CPI %g, shared memory %g MB/s, %s",
              input.c_str(), lod_size(h.n, d.lod), lod_size(h.n, d.lod), d.lod, d.name.c_str(), d.low_area ? "low-area" : "fast",
              d.rtl ? " (verilated)" : "", d.core_mhz, d.mcu_mhz, d.mcu_cpi, d.mem_mbps, platform::link_name(d.link));
  if (d.link == platform::Link::kSpi) std::printf(" at %g MHz x %d", d.spi_mhz, d.spi_lanes);
  std::printf("%s\n", d.md5 ? ", MD5 per frame" : "");
  int failed = 0;
  std::FILE* csv = nullptr;
  std::string tmp_csv;
  if (a.has("csv")) {
    tmp_csv = a.str("csv", "") + ".part";
    csv = std::fopen(tmp_csv.c_str(), "w");
    if (!csv) throw std::runtime_error(a.str("csv", "") + ": cannot write");
    std::fprintf(csv, "%s,frames,fps,latency_ms,link_ms,mcu_ms,memory_ms,core_ms,setup_s,bound\n", param.empty() ? "point" : param.c_str());
  }
  for (size_t k = 0; k < results.size(); ++k) {
    const platform::Result& r = results[k];
    const platform::Estimate e = platform::summarize(r);
    if (!r.errors.empty() || !r.ended || e.frames == 0) {
      ++failed;
      std::printf("%s%s: the device decoded %zu frames%s%s\n", param.empty() ? "" : (param + " " + std::to_string(points[k].value)).c_str(),
                  param.empty() ? "  run" : "", e.frames, r.errors.empty() ? "" : "; first error at byte ",
                  r.errors.empty() ? "" : r.errors[0].c_str());
    }
    const double per = e.mcu + e.memory + e.core;
    auto pct = [&](double t) { return per > 0 ? 100 * t / std::max(per, e.link) : 0.0; };
    if (!param.empty()) std::printf("%s %g: ", param.c_str(), points[k].value);
    std::printf("%.2f frames/s, latency %.2f ms per frame; per frame: link %.2f ms (%.0f%%), MCU %.2f ms (%.0f%%), memory %.2f ms "
                "(%.0f%%), core %.2f ms (%.0f%%); sequence set-up %.3f s; bound by the %s\n",
                e.fps, 1e3 * e.latency, 1e3 * e.link, pct(e.link), 1e3 * e.mcu, pct(e.mcu), 1e3 * e.memory, pct(e.memory),
                1e3 * e.core, pct(e.core), e.setup, e.bound.c_str());
    if (csv)
      std::fprintf(csv, "%g,%zu,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%s\n", param.empty() ? 0.0 : points[k].value, e.frames, e.fps,
                   1e3 * e.latency, 1e3 * e.link, 1e3 * e.mcu, 1e3 * e.memory, 1e3 * e.core, e.setup, e.bound.c_str());
  }
  if (csv) {
    std::fclose(csv);
    std::filesystem::rename(tmp_csv, a.str("csv", ""));
  }
  if (a.has("plot")) {
    const std::string png = a.str("plot", ""), part = png + ".part";
    std::FILE* g = popen("gnuplot", "w");
    if (!g) throw std::runtime_error("--plot: cannot run gnuplot (scripts/setup.sh installs gnuplot-nox)");
    std::fprintf(g,
                 "set terminal pngcairo size 900,540 noenhanced\nset output '%s'\nset datafile separator ','\nset key autotitle columnhead\n"
                 "set xlabel '%s'\nset ylabel 'frames/s'\nset y2label 'ms per frame'\nset y2tics\nset grid\n"
                 "set title 'gv estimate: %s on %s'\n"
                 "plot '%s' using 1:3 with linespoints lw 2 title 'frames/s', '' using 1:6 axes x1y2 with lines title 'MCU ms', "
                 "'' using 1:7 axes x1y2 with lines title 'memory ms', '' using 1:8 axes x1y2 with lines title 'core ms', "
                 "'' using 1:5 axes x1y2 with lines title 'link ms'\n",
                 part.c_str(), param.c_str(), std::filesystem::path(input).filename().string().c_str(), d.name.c_str(),
                 a.str("csv", "").c_str());
    if (pclose(g) != 0 || !std::filesystem::exists(part)) {
      std::filesystem::remove(part);
      throw std::runtime_error("--plot: gnuplot failed (scripts/setup.sh installs gnuplot-nox)");
    }
    std::filesystem::rename(part, png);
  }
  return failed ? 1 : 0;
}

int cmd_eval(const Args& a) {
  const Surfaces orig = load_surfaces(a.pos[0]);
  const bool prepared = is_prepared_dir(a.pos[0]);
  const size_t verts = original_vertices(a.pos[0], orig);
  const int samples = static_cast<int>(a.num("samples", 40000, 1, 100000000));
  const int lod = static_cast<int>(a.num("lod", 0, 0, kMaxLevels));
  Progress bar("eval", 0);
  const auto t0 = std::chrono::steady_clock::now();
  const StreamMeasure m = measure_stream(orig.frames, samples, a.pos[1], a.pos[0], [&](FrameConsumer& out) {
    return decode_file(a.pos[1], lod, limits_from(a), out, &bar);
  });
  const DecodeReport& rep = m.report;
  const double t_dec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const std::string& e : rep.messages()) std::fprintf(stderr, "%s\n", e.c_str());
  if (m.rows.size() != orig.frames.size())
    throw std::runtime_error(a.pos[1] + ": decoded " + std::to_string(m.rows.size()) + " frames, " + a.pos[0] + " has " +
                             std::to_string(orig.frames.size()));
  const bool csv = a.has("csv"), js = a.has("json");
  const double n = static_cast<double>(m.rows.size());
  const double bpvf = 8.0 * static_cast<double>(rep.bytes) / (static_cast<double>(verts) * n);
  double sl2 = 0, sh = 0, svr = 0;
  for (const auto& [d, v] : m.vertex_rms) svr += v;
  const bool layer = m.layer;
  json fr = json::array();
  if (csv) std::printf("frame,l2_e4,hausdorff_e4,bpvf\n");
  for (const auto& [d, v] : m.rows) {
    sl2 += v.first;
    sh += v.second;
    if (csv) std::printf("%u,%.4f,%.4f,\n", d + 1, v.first, v.second);
    fr.push_back({{"frame", d + 1}, {"l2_e4", v.first}, {"hausdorff_e4", v.second}});
  }
  if (prepared)
    inform(a.pos[1] + ": measured against the geometry images of " + a.pos[0] +
           ", a prepared folder: the resampling error of gv prepare is not included");
  if (csv) std::printf("mean,%.4f,%.4f,%.4f\n", sl2 / n, sh / n, bpvf);
  else if (js)
    std::printf("%s\n", json({{"frames", fr}, {"mean_l2_e4", sl2 / n}, {"mean_hausdorff_e4", sh / n}, {"bpvf", bpvf},
                              {"bytes", rep.bytes}, {"decode_fps", n / t_dec},
                              {"connectivity", layer ? "original" : "grid"},
                              {"mean_vertex_rms_e4", layer && m.vertex_rms.size() == m.rows.size() ? json(svr / n) : json(nullptr)},
                              {"reference", prepared ? "geometry images (resampling error not included)" : "original meshes"}})
                          .dump()
                          .c_str());
  else
    std::printf("%s: L2 %.4f x 1e-4 (mean over %zu frames), Hausdorff %.4f x 1e-4, %.3f bpvf, %zu bytes, decode and measure %.1f frames/s\n",
                a.pos[1].c_str(), sl2 / n, m.rows.size(), sh / n, bpvf, rep.bytes, n / t_dec);
  return rep.summary.errors ? 1 : 0;
}

int cmd_prepare(const Args& a) {
  PrepareOptions opt;
  opt.gim.lod = static_cast<int>(a.num("lod", 2, 0, kMaxLevels));
  opt.cut.frames = static_cast<int>(a.num("cut-frames", 0, 0, 1000000));
  size_option(a, opt);
  stretch_option(a, opt);
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  const std::vector<std::string> inputs = input_paths(a.pos[0]);
  check_prepared_output(a.str("output", ""), inputs, a.overwrite());
  inform("prepare: loading " + a.pos[0]);
  MeshAnimation m = load_animation(a.pos[0]);
  const double t_load = since(t0);
  for (const std::string& note : m.notes) inform("note: " + note);
  const auto t1 = std::chrono::steady_clock::now();
  validate(m);
  const double t_val = since(t1);
  inform("prepare: " + std::to_string(m.frame_count()) + " frames, " + std::to_string(m.vertex_count()) + " vertices, " +
         std::to_string(m.faces.size()) + " faces");
  Prepared p = prepare(m, opt, [](const std::string& st) { inform("prepare: " + st); });
  p.times.load = t_load;
  p.times.validate = t_val;
  write_prepared(a.str("output", ""), m, p, inputs, a.overwrite());
  if (verbosity() != Verbosity::kQuiet)
    std::printf("%s: %zu frames at %dx%d; genus %d, %d boundary loops; cut %zu edges (%d paths added);\n"
              "  L2 stretch %.4f (mean-value start %.4f); %d corner and %d edge splits; stitch %zu groups, %zu runs\n"
              "  seconds: load %.2f, validate %.2f, cut %.2f, parametrize %.2f, rasterize %.2f\n",
              a.str("output", "").c_str(), p.video.frames.size(), p.param.n, p.param.n, p.topo.genus,
              p.topo.boundary_loops, p.param.cut.size(), p.cut_report.iterations, p.param.stretch.final,
              p.param.stretch.floater, p.param.corner_splits, p.param.edge_splits, p.param.stitch.groups.size(),
              p.param.stitch.runs.size(), p.times.load, p.times.validate, p.times.cut, p.times.parametrize, p.times.rasterize);
  if (verbosity() != Verbosity::kQuiet) {
    std::printf("  stretch minimized over %s", p.stretch_all_frames ? "every frame" : "the first frame");
    if (p.probe_l2_first > 0)
      std::printf(" (L2 on %zu frames: first-frame map %.4f, every-frame map %.4f x 1e-4)",
                  std::min<size_t>(m.frame_count(), kStretchProbeFrames), p.probe_l2_first, p.probe_l2_all);
    std::printf("\n");
    if (opt.choose_size) std::printf("  grid %s\n", p.grid_choice.c_str());
  }
  return 0;
}

int cmd_compare(const Args& a) {
  const Surfaces A = load_surfaces(a.pos[0]), B = load_surfaces(a.pos[1]);
  if (A.frames.size() != B.frames.size())
    throw std::runtime_error(a.pos[1] + ": " + std::to_string(B.frames.size()) + " frames, " + a.pos[0] + " has " +
                             std::to_string(A.frames.size()));
  const int samples = static_cast<int>(a.num("samples", 40000, 1, 100000000));
  const double diag = measure_diagonal(A.frames[0].v, a.pos[0]);
  // The same vertices and the same triangles, in any order and any rotation of their corners (the
  // original-connectivity layer returns the faces in Draco's order): vertex RMS and KG then apply.
  auto canonical = [](std::vector<Tri> f) {
    for (Tri& t : f) std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    std::sort(f.begin(), f.end());
    return f;
  };
  bool same = A.shared_connectivity && B.shared_connectivity && A.frames[0].v.size() == B.frames[0].v.size() &&
              (A.frames[0].f == B.frames[0].f || canonical(A.frames[0].f) == canonical(B.frames[0].f));
  const bool csv = a.has("csv"), js = a.has("json");
  if (csv) std::printf("frame,l2_e4,hausdorff_e4%s\n", same ? ",vertex_rms_e4,kg_percent" : "");
  else if (!js) std::printf("%6s %10s %12s%s\n", "frame", "L2 e-4", "Hausdorff e-4", same ? "  vertexRMS e-4     KG %" : "");
  double sl2 = 0, sh = 0, sv = 0;
  double kg_num = 0, kg_den = 0;
  json rows = json::array();
  Progress bar("compare", A.frames.size());
  for (size_t f = 0; f < A.frames.size(); ++f) {
    const SurfaceDistance d = surface_distance(A.frames[f], B.frames[f], samples);
    const double l2 = 1e4 * d.rms() / diag, h = 1e4 * d.hausdorff() / diag;
    sl2 += l2;
    sh += h;
    double vr = 0, kg = 0;
    if (same) {
      double se = 0, sc = 0;
      Vec3 c{0, 0, 0};
      for (const Vec3& p : A.frames[f].v)
        for (int k = 0; k < 3; ++k) c[k] += p[k] / A.frames[f].v.size();
      for (size_t i = 0; i < A.frames[f].v.size(); ++i)
        for (int k = 0; k < 3; ++k) {
          const double e = A.frames[f].v[i][k] - B.frames[f].v[i][k], g = A.frames[f].v[i][k] - c[k];
          se += e * e;
          sc += g * g;
        }
      vr = 1e4 * std::sqrt(se / A.frames[f].v.size()) / diag;
      kg = sc > 0 ? 100 * std::sqrt(se / sc) : 0;
      sv += vr;
      kg_num += se;
      kg_den += sc;
    }
    bar.tick(f + 1);
    if (csv) {
      std::printf("%zu,%.4f,%.4f", f + 1, l2, h);
      if (same) std::printf(",%.4f,%.5f", vr, kg);
      std::printf("\n");
    } else if (js) {
      json r = {{"frame", f + 1}, {"l2_e4", l2}, {"hausdorff_e4", h}};
      if (same) { r["vertex_rms_e4"] = vr; r["kg_percent"] = kg; }
      rows.push_back(r);
    } else {
      std::printf("%6zu %10.4f %12.4f", f + 1, l2, h);
      if (same) std::printf("  %13.4f %10.5f", vr, kg);
      std::printf("\n");
    }
  }
  bar.finish();
  const double n = static_cast<double>(A.frames.size());
  const double kg_all = kg_den > 0 ? 100 * std::sqrt(kg_num / kg_den) : 0;
  if (csv) {
    std::printf("mean,%.4f,%.4f", sl2 / n, sh / n);
    if (same) std::printf(",%.4f,%.5f", sv / n, kg_all);
    std::printf("\n");
  } else if (js) {
    json mean = {{"l2_e4", sl2 / n}, {"hausdorff_e4", sh / n}};
    if (same) { mean["vertex_rms_e4"] = sv / n; mean["kg_percent"] = kg_all; }
    std::printf("%s\n", json({{"frames", rows}, {"mean", mean}, {"shared_connectivity", same}}).dump().c_str());
  } else {
    std::printf("%6s %10.4f %12.4f", "mean", sl2 / n, sh / n);
    if (same) std::printf("  %13.4f %10.5f", sv / n, kg_all);
    std::printf("\n");
  }
  return 0;
}

// ---- The verbs' option tables ------------------------------------------------------------------

// Declares one verb's options on its CLI11 subcommand; after parsing, args() gives their values.
class Options {
 public:
  explicit Options(CLI::App* app) : app_(app) {}
  // A positional argument, in order; `required` ones must be given.
  CLI::Option* pos(const std::string& name, const std::string& help, bool required = true) {
    Slot& s = slots_.emplace_back(Slot{name, {}, nullptr, true});
    s.opt = app_->add_option(name, s.text, help)->type_name("");
    if (required) s.opt->required();
    return s.opt;
  }
  // A flag; `names` like "-y,--overwrite", the value's key is the long name ("overwrite").
  CLI::Option* flag(const std::string& names, const std::string& help) {
    Slot& s = slots_.emplace_back(Slot{key_of(names), {}, nullptr, false});
    s.opt = app_->add_flag(names, help);
    return s.opt;
  }
  // An option with a value, of the type named `type` (shown in the help).
  CLI::Option* value(const std::string& names, const std::string& type, const std::string& help) {
    Slot& s = slots_.emplace_back(Slot{key_of(names), {}, nullptr, false});
    s.opt = app_->add_option(names, s.text, help)->type_name(type);
    return s.opt;
  }
  // An option whose value is one of `set`.
  CLI::Option* choice(const std::string& names, const std::vector<std::string>& set, const std::string& help) {
    std::string t;
    for (const std::string& v : set) t += (t.empty() ? "" : "|") + v;
    return value(names, t, help)->check(CLI::IsMember(set));
  }
  CLI::Option* get(const std::string& key) const {
    for (const Slot& s : slots_)
      if (s.key == key) return s.opt;
    throw std::logic_error("gv: no option " + key);
  }
  // Two options that may not be given together.
  void exclusive(const std::string& a, const std::string& b) { get(a)->excludes(get(b)); }
  Args args() const {
    Args a;
    for (const Slot& s : slots_) {
      if (s.opt->count() == 0) continue;
      if (s.positional) a.pos.push_back(s.text);
      else a.opt[s.key] = s.text;
    }
    return a;
  }

 private:
  struct Slot {
    std::string key, text;
    CLI::Option* opt;
    bool positional;
  };
  static std::string key_of(const std::string& names) {
    std::string k;
    size_t at = 0;
    while (at <= names.size()) {
      const size_t comma = std::min(names.find(',', at), names.size());
      const std::string n = names.substr(at, comma - at);
      if (k.empty() || n.rfind("--", 0) == 0) k = n.substr(n.find_first_not_of('-'));
      at = comma + 1;
    }
    return k;
  }
  CLI::App* app_;
  std::deque<Slot> slots_;  // stable addresses: CLI11 writes into each slot's text
};

void limit_options(Options& o) {
  o.value("--max-grid", "N", "largest grid accepted (default 1025)");
  o.value("--max-patches", "P", "largest patch grid accepted (default 16)");
  o.value("--max-overlap", "O", "largest patch overlap accepted (default 256)");
  o.value("--max-setup", "W", "patch-weight work of a sequence header, P^2 min(N, N/P + 2 O)^2 (default 2^24)");
  o.value("--max-frames", "F", "frames of a sequence; display indices stay below it (default 1000000)");
  o.value("--max-samples", "S", "decoded samples in all (default 2^34)");
  o.value("--max-packet", "BYTES", "bytes of one packet (default 64 MiB)");
  o.choice("--kernels", {"fast", "model"},
           "decode with the fast kernels (default) or the model's own (the same words, slower: a baseline)");
}

void rtl_options(Options& o) {
  o.value("--latency", "N", "clocks the simulated memory takes to answer a read (1..64, default 4)");
  o.value("--read-ready", "P", "probability per clock that the memory takes a read request (0..1], default 1");
  o.value("--write-ready", "P", "probability per clock that the memory takes a write request (0..1], default 1");
}

// The options gv synth and gv encode share; `bframes`, `bpv` and `gop` are the verb's defaults.
void encoding_options(Options& o, int bframes, double bpv, int gop) {
  o.value("--gop", "G", "the most frames from one I-frame to the next (default " + std::to_string(gop) + ")");
  o.value("--bframes", "B", "B-frames between reference frames, 0..16 (default " + std::to_string(bframes) + ")");
  o.value("--patches", "P", "patch grid of the affine prediction, PxP, 1..16 (default 4)");
  o.choice("--blend", {"global", "local"}, "the B-frames' blend weights: one per frame or one per patch (default local)");
  o.choice("--filter", {"legall53", "dd97", "dd137"}, "the wavelet (default dd137, DD 13/7)");
  char b[96];
  std::snprintf(b, sizeof b, "bits per vertex per frame, > 0 (default %g)", bpv);
  o.value("--bpv", "X", b);
  o.flag("--lossless", "code every coefficient bit plane");
  o.exclusive("bpv", "lossless");
  o.value("--fps", "N[/D]", "the frame rate the stream names, informative (default 30)");
}

struct Verb {
  const char* name;
  const char* summary;
  const char* details;  // the help's closing paragraph
  void (*options)(Options&);
  int (*run)(const Args&);
};

const char* kLimitsDetails =
    "Limits on what a stream may ask for (docs/formats.md): a sequence header past a --max-* limit\n"
    "is refused before anything is allocated for it.\n";

const std::vector<Verb>& verbs() {
  static const std::vector<Verb> v = {
      {"demo", "encode, decode and verify the bundled synthetic animation",
       "The main job on the bundled default input: synthesizes a mesh animation (default: the\n"
       "thesis' squash-and-stretch Ball, an icosphere of 642 vertices, 48 frames), prepares it\n"
       "(global cut, stretch-minimizing parametrization, 65x65 geometry images), encodes it\n"
       "closed-loop through the model (I, P, B frames, predictors chosen per frame, 4 bits per\n"
       "vertex), writes FILE, decodes the file back through the model's stream decoder, and prints\n"
       "the rate, the L2 shape distance to the original meshes and whether every decoded frame\n"
       "matched the encoder's reconstruction bit for bit; then decodes it again through the RTL\n"
       "decoder core under Verilator (gv rtl) and prints that it matched the model and the core's\n"
       "cycles per frame. Exit status 1 if any frame differs.",
       [](Options& o) {
         o.value("-o,--output", "FILE", "the stream to write (default build/gv-demo.gv, or gv-demo.gv without build/)");
         o.flag("-y,--overwrite", "replace FILE if it exists");
         o.choice("--sequence", {"ball", "torus", "tube"}, "the synthetic animation (default ball)");
         o.value("--frames", "F", "frames, 2..1000 (default 48)");
         o.value("--size", "N", "geometry-image size, c*2^L+1 (default 65)");
         o.value("--bpv", "X", "bits per vertex per frame (default 4)");
         rtl_options(o);
       },
       cmd_demo},
      {"synth", "encode a synthetic geometry video (ball, torus, tube)",
       "Encodes a synthetic geometry video (exact geometry and stitch table) to FILE (- for\n"
       "standard output).",
       [](Options& o) {
         o.value("-o,--output", "FILE", "the stream to write (- for standard output)")->required();
         o.flag("-y,--overwrite", "replace FILE if it exists");
         o.choice("--sequence", {"ball", "torus", "tube"}, "the synthetic geometry video (default ball)");
         o.value("--size", "N", "geometry-image size, c*2^L+1 (default 129)");
         o.value("--frames", "F", "frames, 1..100000 (default 40)");
         encoding_options(o, EncodeConfig{}.bframes, EncodeConfig{}.bpv, EncodeConfig{}.gop);  // synth: vertices are the N^2 samples
         o.choice("--predict", {"identity", "global", "local"}, "the P- and B-frames' predictor (default local)");
       },
       cmd_synth},
      {"info", "print a stream's header and packets",
       "Prints every sequence header and every packet: type, frame, references, predictor, sizes;\n"
       "the index and the footer, whose index_offset must point at the index packet. --json prints\n"
       "the same as one JSON document (schema in docs/formats.md). Exit status 1 if FILE is empty,\n"
       "does not start with a sequence header, holds a corrupt packet or a bad footer.",
       [](Options& o) {
         o.pos("FILE", "the stream (- for standard input)");
         o.flag("--json", "print one JSON document");
       },
       cmd_info},
      {"decode", "decode a stream (the fast kernels: the model's words, faster)",
       "Decodes FILE through the reference model, streaming: memory holds the reference frames and\n"
       "the frame being written, whatever the length of the stream.\n"
       "--md5 prints one line per decoded frame (decode order): display index and the MD5 of its\n"
       "samples (x, y, z planes, int16 little-endian, row-major).\n"
       "-o writes the frames: frame_%04d.obj or .ply one mesh per frame, the field filled with the\n"
       "display index + 1 (%% for a literal %); OUT.raw the samples of each frame at its display\n"
       "position; OUT.gltf (with OUT.bin beside it) or OUT.glb one glTF file with a morph target\n"
       "per frame (--gltf-meshes: one mesh per frame). An existing file is never replaced without\n"
       "--overwrite, and the outputs appear together, complete, or not at all: if any packet is\n"
       "corrupt or any frame is missing, nothing is written unless --keep-going, which writes the\n"
       "frames that decoded at their display positions and lists the missing ones on stderr (and\n"
       "in --json). A stream with several sequences: --sequence K decodes sequence K (0-based) to\n"
       "OUT; --per-sequence writes each sequence K to OUT with .sK before the extension.\n"
       "Exit status 1 if any packet was corrupt or any frame could not be decoded.",
       [](Options& o) {
         o.pos("FILE", "the stream (- for standard input)");
         o.value("-o,--output", "OUT", "frame_%04d.obj, frame_%04d.ply, OUT.raw, OUT.gltf or OUT.glb");
         o.flag("-y,--overwrite", "replace existing outputs");
         o.value("--lod", "K", "decode at level of detail K: (N-1)/2^K + 1 samples a side (default 0)");
         o.flag("--md5", "print each frame's display index and MD5");
         o.flag("--vertices-md5", "print each frame's display index and the MD5 of its original vertices (§17)");
         o.flag("--json", "print a JSON report: sequences, errors, missing frames (and the MD5s with --md5)");
         o.flag("--keep-going", "write the frames that decoded even when the stream is damaged");
         o.value("--sequence", "K", "decode sequence K only (0-based)");
         o.flag("--per-sequence", "write every sequence, OUT with .sK before the extension");
         o.exclusive("sequence", "per-sequence");
         o.flag("--gltf-meshes", "glTF: one mesh per frame instead of morph targets")->needs(o.get("output"));
         o.flag("--weld", "glTF: one vertex per surface point (the cut's copies merged)")->needs(o.get("output"));
         o.flag("--normals", "glTF: per-vertex normals of every frame")->needs(o.get("output"));
         limit_options(o);
       },
       cmd_decode},
      {"encode", "mesh animation or prepared folder -> .gv stream",
       "INPUT: a mesh animation (as for gv prepare; it is prepared first) or a folder written by\n"
       "gv prepare. --bpv: bits per original vertex per frame, every byte of the file counted\n"
       "(default 4). I-frames get 1 share, P-frames --pbits (default auto: 0.2, 0.25 or 0.3, the\n"
       "one that leaves the least sample error; the thesis' Table 6.2 gives 0.3) and\n"
       "B-frames --bbits (default 0.06, one B-frame between references: measured lower L2 than the\n"
       "thesis' 0.3 or no B-frames); bytes a frame leaves unspent go to the frames after it. With\n"
       "--allocate slope (default) the shares place the I-frames' bits; each P- and B-frame is cut\n"
       "where its error falls by less than one slope a byte (B-frames at 3 times it), the slope\n"
       "steered so that the file keeps its rate; that stream is written where it lands within 1% of\n"
       "the rate with less sample error than the shares' (the summary says which).\n"
       "--predict auto (default) tries every predictor per frame and codes a P-frame as an\n"
       "I-frame when that is better (a scene change), so the content places the I-frames and\n"
       "--gop (default 250, 8.3 s at 30 frames/s) bounds how far apart they may be. --quality Q: constant quality, each frame cut to the fewest\n"
       "bytes with an RMS sample error of Q quantization steps. FILE.gv may not be an input.\n"
       "--connectivity original: the stream also carries the original faces and, per frame, each\n"
       "original vertex's residual against the decoded geometry image, the images fitted to the\n"
       "vertices (smooth between them, near them at their places); gv decode then writes the\n"
       "original mesh and gv eval measures it. --layer-share of the --bpv budget goes to that layer\n"
       "(default: the grid size, the B-frames and the share searched for the least L2 of the decoded\n"
       "original meshes on 24 frames, the two sizes' nearest coded again at constant slope with\n"
       "--allocate slope, the nearest then at P-frame shares 0.45 and 0.6 unless --pbits is given;\n"
       "about 10 minutes for cowheavy's 204 frames).",
       [](Options& o) {
         o.pos("INPUT", "meshes (folder, file, list, glob, .gltf/.glb) or a prepared folder");
         o.value("-o,--output", "FILE.gv", "the stream to write (- for standard output)")->required();
         o.flag("-y,--overwrite", "replace FILE.gv if it exists");
         o.value("--size", "N|auto", "geometry-image size for mesh input, c*2^L+1 (default auto, as gv prepare; with "
                 "--connectivity original, auto tries 33, 65, 129, 257 and 513 at the rate)");
         o.choice("--stretch", {"auto", "first", "all"},
                  "mesh input: the parametrization's stretch over the first frame, every frame, or both and the "
                  "nearer kept (default auto, as gv prepare)");
         encoding_options(o, 1, 4.0, 250);
         o.value("--quality", "Q", "constant quality: RMS sample error in quantization steps");
         o.exclusive("quality", "bpv");
         o.exclusive("quality", "lossless");
         o.choice("--predict", {"auto", "identity", "global", "local"}, "the predictor (default auto: chosen per frame)");
         o.value("--close-call", "F",
                 "auto: code only the predictors whose estimated cost is within a factor 1+F of the least "
                 "(default 0.05; 0 codes every one, the slow exhaustive search)");
         o.value("--pbits", "R|auto", "a P-frame's share of the bits, an I-frame's being 1 (default auto: 0.2, 0.25 and 0.3 "
                 "tried, the one with the least sample error kept)");
         o.value("--bbits", "R", "a B-frame's share of the bits (default 0.06)");
         o.choice("--repeats", {"on", "off"},
                  "on: a frame equal to an earlier one of its GOP up to rounding is coded as a copy of it "
                  "(default); off: every frame in the GOP pattern");
         o.choice("--allocate", {"slope", "shares"},
                  "slope: each P- and B-frame cut where its error falls by less than one slope a byte, the "
                  "slope steered to keep the rate, kept where it lands within 1% of the rate with less sample error "
                  "than the shares (default); shares: every frame cut at its share");
         o.choice("--connectivity", {"grid", "original"},
                  "grid: the geometry images' own mesh (default); original: add the layer that returns the "
                  "original vertices and faces (docs/bitstream.md §17; mesh INPUT only)");
         o.value("--layer-share", "R", "original: the layer's share of the bits, 0..1 (default: searched from 0.3 + 0.04 "
                 "bpv in steps of 0.15, the least L2 kept)");
       },
       cmd_encode},
      {"convert", "mesh animation -> one glTF 2.0 file of morph targets",
       "INPUT: a mesh animation, as for gv prepare (a folder of per-frame .obj/.ply files, a file,\n"
       "a list, a glob, or a glTF animation). Writes OUT.glb, or OUT.gltf with OUT.bin beside it:\n"
       "the first frame as the base mesh and every frame a morph target shown in turn (STEP\n"
       "weights, --fps frames a second), the vertices in the order gv reads them (unused ones\n"
       "dropped) and the original faces (docs/formats.md). The form glTF tools and engines take,\n"
       "such as gltfpack in scripts/results.sh. OUT is replaced only with --overwrite.",
       [](Options& o) {
         o.pos("INPUT", "meshes: folder, file, comma-separated list, quoted glob, .gltf/.glb");
         o.value("-o,--output", "OUT", "OUT.gltf or OUT.glb")->required();
         o.flag("-y,--overwrite", "replace OUT if it exists");
         o.value("--fps", "N[/D]", "frames per second (default 30)");
         o.flag("--gltf-meshes", "one mesh per frame instead of morph targets");
         o.flag("--normals", "per-vertex normals of every frame");
       },
       cmd_convert},
      {"eval", "L2 shape distance and bits per vertex of a stream against its original",
       "Decodes FILE.gv through the model and measures it against ORIGINAL (a mesh animation or a\n"
       "prepared folder): per frame the L2 shape distance and Hausdorff distance (x 1e-4 of the\n"
       "first frame's bounding-box diagonal, as gv compare), the mean, and the rate in bits per\n"
       "original vertex per frame (bpvf, every byte of the file counted) and decode frames/s.\n"
       "Against a prepared folder the distance is to its geometry images, so the resampling\n"
       "error of gv prepare is left out (said on stderr and in the JSON). Frames are measured as\n"
       "they decode; FILE.gv must hold one sequence whose display indices are ORIGINAL's frames.",
       [](Options& o) {
         o.pos("ORIGINAL", "the original meshes or a prepared folder");
         o.pos("FILE.gv", "the stream (- for standard input)");
         o.flag("--csv", "CSV: frame, l2_e4, hausdorff_e4, bpvf; the last row is the mean");
         o.flag("--json", "one JSON document");
         o.exclusive("csv", "json");
         o.value("--samples", "K", "surface samples per direction (default 40000)");
         o.value("--lod", "K", "decode at level of detail K (default 0)");
         limit_options(o);
       },
       cmd_eval},
      {"prepare", "mesh animation -> cut, parametrization, stitch table, geometry images",
       "INPUT: a folder of per-frame .obj/.ply files (natural numeric order), one file, a\n"
       "comma-separated list, a quoted glob ('frames/*.obj', natural order), or a glTF 2.0\n"
       "animation (.gltf/.glb: morph targets or skinning). Validates the animation, computes one\n"
       "global cut over all frames, maps it to the square (cut-nodes on multiples of 2^K, default\n"
       "K = 2: N, (N-1)/2+1 and (N-1)/4+1 decimate without cracks), minimizes the L2 stretch,\n"
       "resamples every frame on the N x N grid (default auto: 257, or 513 where 257's resampling\n"
       "error is above 1e-4 of the diagonal and 513 measures nearer) and writes DIR: prepare.json,\n"
       "stitch.txt, cut.txt, param.obj, frames/NNNN.gim (docs/formats.md) and preview.png. DIR is\n"
       "written beside its place and swapped in when complete; an existing DIR is replaced only\n"
       "with --overwrite (-y) and only if gv prepare wrote it. DIR may not be INPUT or hold it.",
       [](Options& o) {
         o.pos("INPUT", "meshes: folder, file, comma-separated list, quoted glob, .gltf/.glb");
         o.value("-o,--output", "DIR", "the folder to write")->required();
         o.flag("-y,--overwrite", "replace DIR if gv prepare wrote it");
         o.value("--size", "N|auto", "geometry-image size, c*2^L+1 (default auto: 257, or 513 where 257's resampling L2 "
                 "on 12 frames is above 1e-4 of the diagonal, 513's is less and its samples fit in 4 GiB)");
         o.value("--lod", "K", "cut-nodes on multiples of 2^K (default 2)");
         o.value("--cut-frames", "F", "frames the cut is chosen over (default 0: all)");
         o.choice("--stretch", {"auto", "first", "all"},
                  "minimize the stretch over the first frame, over every frame, or (auto, default) both, "
                  "keeping the map whose geometry images measure nearer the original");
       },
       cmd_prepare},
      {"compare", "surface distance (L2, Hausdorff) between two sequences, per frame",
       "A, B: mesh animations (folder, file or list of .obj/.ply, glTF) or folders written by gv\n"
       "prepare. Prints per frame the thesis' L2 shape distance (section 7.1: symmetric RMS\n"
       "point-to-surface distance over K area-uniform samples per direction) and the Hausdorff\n"
       "distance, both x 1e-4 of the bounding-box diagonal of A's first frame; and, where A and B\n"
       "share connectivity, vertex RMS (x 1e-4) and the KG error (percent).",
       [](Options& o) {
         o.pos("A", "the first sequence");
         o.pos("B", "the second sequence");
         o.value("--samples", "K", "surface samples per direction (default 40000)");
         o.flag("--csv", "CSV, one row per frame and a last row of means");
         o.flag("--json", "one JSON document");
         o.exclusive("csv", "json");
       },
       cmd_compare},
      {"estimate", "frames/s of a playback device, simulated (SystemC TLM platform model)",
       "Runs FILE on a simulated device (platform/: the firmware on the MCU, the link, the shared\n"
       "memory, the decoder core timed by its calibrated model; docs/platform.md) and prints the\n"
       "steady frame rate, the latency per frame, each stage's time per frame and share, and the\n"
       "stage that bounds the rate. FILE: a .gv stream, or a sequence (meshes or a prepared\n"
       "folder) encoded first with --bpv, --gop, --bframes, --patches (--size for meshes, default\n"
       "65). --device up5k (default: the 65x65 low-area core on an iCE40 UP5K at 24 MHz, its SPRAM\n"
       "over SPI x4 at 3 MB/s, a 133 MHz MCU, USB full speed) or ext257 (the fast core at 100 MHz\n"
       "beside a 400 MB/s memory, a 400 MHz MCU, USB high speed); the other options change one\n"
       "part of it; --core-model rtl runs the verilated fast core instead of its timed model.\n"
       "--sweep PARAM=A:B:STEP or PARAM=V1,V2,... varies core-mhz, mcu-mhz, mcu-cpi,\n"
       "mem-mbps, spi-mhz or bpv (bpv needs a sequence) and writes one CSV row per value to --csv;\n"
       "--plot FILE.png draws it with gnuplot. Exit status 1 if the device refused the stream or\n"
       "failed on it.",
       [](Options& o) {
         o.pos("FILE", "a .gv stream, or meshes or a prepared folder to encode");
         o.value("--device", "NAME", "up5k (default) or ext257");
         o.value("--link", "KIND", "usb-fs, usb-hs or spi");
         o.value("--spi-mhz", "F", "SPI link: SCK in MHz");
         o.value("--spi-lanes", "N", "SPI link: data lines, 1 or 4");
         o.value("--mcu-mhz", "F", "the MCU's clock");
         o.value("--mcu-cpi", "F", "the MCU's clocks per instruction");
         o.value("--mem-mbps", "F", "the MCU's path to the shared memory, MB/s");
         o.value("--core-mhz", "F", "the decoder core's clock");
         o.value("--core", "KIND", "fast or low-area");
         o.value("--core-model", "MODEL", "timed (default: the calibrated model) or rtl (the verilated fast core, cycle-accurate)");
         o.value("--lod", "K", "decode at level of detail K");
         o.flag("--no-md5", "the firmware reports no MD5 per frame");
         o.value("--bpv", "R", "sequence input: bits per vertex per frame (default 4)");
         o.value("--gop", "N", "sequence input: GOP length (default 20)");
         o.value("--bframes", "N", "sequence input: B-frames between references (default 1)");
         o.value("--patches", "P", "sequence input: P x P patches (default 4)");
         o.value("--size", "N", "mesh input: geometry-image size (default 65)");
         o.value("--sweep", "PARAM=VALUES", "vary one parameter: core-mhz, mcu-mhz, mcu-cpi, mem-mbps, spi-mhz, bpv");
         o.value("--csv", "FILE", "write the table (one row per run) to FILE");
         o.value("--plot", "FILE.png", "draw the sweep with gnuplot");
         o.flag("-y,--overwrite", "replace --csv and --plot files that exist");
       },
       cmd_estimate},
      {"rtl", "decode a stream through the RTL decoder core (Verilator) against the model",
       "Decodes FILE through the RTL decoder core (rtl/gv_core.sv under Verilator, driven by the\n"
       "firmware in firmware/core_driver.cpp over a simulated memory) in lockstep with the\n"
       "reference model, and prints whether every frame matched bit for bit and the core's\n"
       "cycles per frame beside the kernels' ideal of one sample per clock. The first mismatch\n"
       "names the kernel, frame, sample and both values. A corrupt packet is reported and\n"
       "decoding resumes at the next I-frame, as gv decode does; the frames and events are\n"
       "checked against the model's stream decoder. Exit status 1 on a mismatch, an error or a\n"
       "damaged stream.",
       [](Options& o) {
         o.pos("FILE", "the stream (- for standard input)");
         o.value("--lod", "K", "decode at level of detail K (default 0)");
         rtl_options(o);
       },
       cmd_rtl},
      {"view", "play a stream in the web browser: serves the web player and the file on localhost",
       "Serves the web player (docs/web.md: the model compiled to WebAssembly, drawn with three.js)\n"
       "and FILE.gv on this machine, and prints the page's address on standard output: open it in a\n"
       "browser. The page decodes the stream as it arrives, in a worker, and plays it; its controls\n"
       "play, pause, step, scrub, loop and change the level of detail. --throttle sends the file at\n"
       "that many bytes/s, as a slow link would (the page starts at a coarse level of detail until\n"
       "the whole file is there). Only FILE.gv and the player's own files are served, on\n"
       "127.0.0.1 unless --host says otherwise. Serves until interrupted, or for --seconds.",
       [](Options& o) {
         o.pos("FILE.gv", "the stream");
         o.value("--port", "N", "the port, 0..65535; 0 takes any free port (default 8470)");
         o.value("--host", "ADDR", "the address to listen on (default 127.0.0.1, this machine only)");
         o.value("--root", "DIR", "the player's folder (default: found beside gv, or $GV_WEB_ROOT)");
         o.value("--throttle", "BYTES/S", "send the stream at this rate (default: as fast as possible)");
         o.value("--lod", "K|auto", "the level of detail the page starts with (default auto)");
         o.value("--frame", "N", "start paused at display index N");
         o.value("--seconds", "S", "stop serving after S seconds (default: when interrupted)");
       },
       cmd_view},
      {"play", "stream a file to a gv board over USB (or the emulated board) against the model",
       "Streams FILE.gv to a gv board over USB (docs/usb.md) and prints, per frame, whether the\n"
       "board's MD5 equals the reference model's decode of the same file, the core's cycles, and at\n"
       "the end frames/s and the link's throughput. --emulated: the real firmware on the RTL\n"
       "decoder core under Verilator behind a USB device that libusb reaches through umockdev (gv\n"
       "re-runs itself under umockdev's preload library for this). --readback OUT writes the\n"
       "frames only if every frame arrived equal to the model's. A corrupt packet is reported by\n"
       "the board and playback resumes at the next I-frame. A board that goes away (unplugged,\n"
       "reset) is waited for up to --wait MS; playback then resumes at the next I-frame, the\n"
       "frames before it reported as skipped. Exit status 1 when a frame differs from the model\n"
       "or the board reports an error.",
       [](Options& o) {
         o.pos("FILE.gv", "the stream (- for standard input)");
         o.flag("--device", "the first board attached with the ID");
         o.flag("--emulated", "the emulated board (firmware on the RTL core, over umockdev)");
         o.exclusive("device", "emulated");
         o.value("--id", "VID:PID", "the board's USB ID in hex (default 1209:0001)");
         o.value("--lod", "K", "decode at level of detail K (default 0)");
         o.value("--readback", "OUT", "have the board send every frame back and write them as gv decode -o OUT");
         o.flag("-y,--overwrite", "replace --readback's outputs")->needs(o.get("readback"));
         o.value("--timeout", "MS", "a transfer's time limit, 100..600000 (default 10000)");
         o.value("--wait", "MS", "how long to wait for a board that went away (default 10000)");
       },
       cmd_play},
      {"device", "list the gv boards attached over USB",
       "Lists the gv boards attached over USB (docs/usb.md): bus and address, protocol and\n"
       "firmware versions, the decoder core's ID and capabilities, and the device's buffers. A\n"
       "board that cannot be opened needs the udev rule of docs/usb.md.",
       [](Options& o) {
         o.pos("ACTION", "list")->check(CLI::IsMember({"list"}));
         o.value("--id", "VID:PID", "the boards' USB ID in hex (default 1209:0001)");
       },
       cmd_device},
  };
  return v;
}

std::string version_text() {
  return "gv " GV_VERSION " (bitstream version " + std::to_string(kVersion) + ")";
}

const char* kExitCodes =
    "Exit status: 0 done; 1 the job failed (a damaged stream, a mismatch, a file or input at\n"
    "fault: the message names it); 2 the command line is wrong (unknown or conflicting options,\n"
    "a value out of range or missing).";

}  // namespace

int main(int argc, char** argv) {
  g_argv = argv;
  CLI::App app("gv: geometry videos with a hardware decoder (docs/formats.md, docs/bitstream.md)", "gv");
  app.set_version_flag("--version", version_text());
  app.require_subcommand(1);
  app.footer(kExitCodes);
  struct Entry {
    const Verb* verb;
    CLI::App* app;
    std::unique_ptr<Options> opts;
  };
  std::vector<Entry> entries;
  for (const Verb& v : verbs()) {
    CLI::App* sub = app.add_subcommand(v.name, v.summary);
    sub->footer(std::string(v.details) + (sub->get_name() == "decode" || sub->get_name() == "eval" ? "\n" + std::string(kLimitsDetails) : "\n") +
                kExitCodes);
    auto o = std::make_unique<Options>(sub);
    v.options(*o);
    o->value("-j,--threads", "N", "threads to use (default 0: all cores); the output is the same for any N");
    o->flag("-q,--quiet", "errors only: no progress or summary (requested output, such as --md5, still prints)");
    o->flag("-v,--verbose", "progress as plain lines, and each step");
    o->exclusive("quiet", "verbose");
    entries.push_back({&v, sub, std::move(o)});
  }
  if (argc > 1 && argv[1][0] != '-' &&
      std::none_of(verbs().begin(), verbs().end(), [&](const Verb& v) { return !std::strcmp(v.name, argv[1]); })) {
    std::fprintf(stderr, "gv: unknown verb '%s'\nRun 'gv --help' for the verbs.\n", argv[1]);
    return 2;
  }
  std::string verb;
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string where = "gv";
    for (const CLI::App* s : app.get_subcommands()) where += " " + s->get_name();
    std::fprintf(stderr, "%s: %s\nRun '%s --help' for the options.\n", where.c_str(), e.what(), where.c_str());
    return 2;
  }
  for (const Entry& en : entries) {
    if (!en.app->parsed()) continue;
    verb = en.verb->name;
    try {
      const Args a = en.opts->args();
      set_verbosity(a.has("quiet") ? Verbosity::kQuiet : a.has("verbose") ? Verbosity::kVerbose : Verbosity::kNormal);
      fast::set_threads(static_cast<int>(a.num("threads", 0, 0, 1024)));
      return en.verb->run(a);
    } catch (const UsageError& e) {
      std::fprintf(stderr, "gv %s: %s\nRun 'gv %s --help' for the options.\n", verb.c_str(), e.what(), verb.c_str());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "gv %s: %s\n", verb.c_str(), e.what());
      return 1;
    }
  }
  return 2;
}
