// gv: the geometry-video command line. Verbs: demo, synth, info, decode, prepare, compare, encode,
// eval, rtl, play, device.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "host/decode.hpp"
#include "host/encoder.hpp"
#include "host/export.hpp"
#include "host/gim.hpp"
#include "host/io.hpp"
#include "host/metric.hpp"
#include "host/prepare.hpp"
#include "host/synth.hpp"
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

struct Args {
  std::vector<std::string> pos;
  std::map<std::string, std::string> opt;
  bool has(const std::string& k) const { return opt.count(k) != 0; }
  std::string str(const std::string& k, const std::string& d) const {
    auto it = opt.find(k);
    return it == opt.end() ? d : it->second;
  }
  // An integer option, parsed completely and range-checked: errors name the option.
  long long num(const std::string& k, long long d, long long lo, long long hi) const {
    auto it = opt.find(k);
    if (it == opt.end()) return d;
    const std::string& t = it->second;
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(t.c_str(), &end, 10);
    if (t.empty() || !end || *end || std::isspace(static_cast<unsigned char>(t[0])))
      throw std::runtime_error("--" + k + " wants an integer, got '" + t + "'");
    if (errno == ERANGE || v < lo || v > hi)
      throw std::runtime_error("--" + k + " " + t + ": must be " + std::to_string(lo) + ".." + std::to_string(hi));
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
      throw std::runtime_error("--" + k + " wants a number, got '" + t + "'");
    if (!std::isfinite(v) || v < lo || v > hi || (open_lo && v == lo)) {
      char b[128];
      std::snprintf(b, sizeof b, "must be a finite number in %s%g, %g]", open_lo ? "(" : "[", lo, hi);
      throw std::runtime_error("--" + k + " " + t + ": " + b);
    }
    return v;
  }
  bool overwrite() const { return has("overwrite"); }
};

// Parses "--key value", "--key=value", "-o value", "-y" (--overwrite) and flags listed in `flags`.
Args parse(int argc, char** argv, int from, const std::vector<std::string>& flags) {
  Args a;
  for (int i = from; i < argc; ++i) {
    std::string s = argv[i];
    if (s == "-o") s = "--output";
    if (s == "-y") s = "--overwrite";
    if (s == "-h") s = "--help";
    if (s.rfind("--", 0) == 0) {
      std::string k = s.substr(2), v;
      const size_t eq = k.find('=');
      if (eq != std::string::npos) { v = k.substr(eq + 1); k = k.substr(0, eq); }
      else if (std::find(flags.begin(), flags.end(), k) != flags.end()) v = "1";
      else if (i + 1 < argc) v = argv[++i];
      else throw std::runtime_error("option --" + k + " needs a value");
      a.opt[k] = v;
    } else {
      a.pos.push_back(s);
    }
  }
  return a;
}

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
  return l;
}
const char* kLimitsHelp =
    "Limits on what a stream may ask for (docs/formats.md): --max-grid N (default 1025),\n"
    "--max-patches P (16), --max-overlap O (256), --max-setup W (2^24: patch-weight work of a\n"
    "sequence header, P^2 min(N, N/P + 2 O)^2), --max-frames F (1000000; display indices stay\n"
    "below it), --max-samples S (2^34 decoded samples), --max-packet BYTES (64 MiB). A sequence\n"
    "header past a limit is refused before anything is allocated for it.\n";

const char* type_name(FrameType t) { return t == FrameType::kI ? "I" : t == FrameType::kP ? "P" : "B"; }
const char* filter_name(Filter f) {
  switch (f) {
    case Filter::kLeGall53: return "legall53";
    case Filter::kDD97: return "dd97";
    case Filter::kDD137: return "dd137";
  }
  return "?";
}
Filter filter_by_name(const std::string& s) {
  for (int i = 0; i < kFilterCount; ++i)
    if (s == filter_name(static_cast<Filter>(i))) return static_cast<Filter>(i);
  throw std::runtime_error("--filter: unknown filter '" + s + "' (legall53, dd97, dd137)");
}
TransformMode mode_by_name(const std::string& s) {
  if (s == "identity") return TransformMode::kIdentity;
  if (s == "global") return TransformMode::kGlobal;
  if (s == "local") return TransformMode::kLocal;
  throw std::runtime_error("--predict: unknown predictor '" + s + "' (identity, global, local)");
}

EncodeConfig synth_config(const Args& a, EncodeConfig c) {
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
    throw std::runtime_error("--size " + std::to_string(c.n) + ": the grid must be c*2^L+1, 9..4097");
  if (c.frames < 1 || c.frames > 100000) throw std::runtime_error("--frames must be 1..100000");
  if (c.patches < 1 || c.patches > kMaxPatchGrid || c.patches > c.n)
    throw std::runtime_error("--patches must be 1..16");
  if (c.gop < 1) throw std::runtime_error("--gop must be >= 1");
  if (c.bframes < 0 || c.bframes > 16) throw std::runtime_error("--bframes must be 0..16");
  if (c.bpv <= 0) throw std::runtime_error("--bpv must be positive");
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
  if (opt.latency < 1 || opt.latency > 64) throw std::runtime_error("--latency must be 1..64 clocks");
  if (!(opt.read_ready > 0 && opt.read_ready <= 1) || !(opt.write_ready > 0 && opt.write_ready <= 1))
    throw std::runtime_error("--read-ready and --write-ready must be in (0, 1]");
  SequenceHeader h;
  const Status hs = peek_sequence_header(stream.data(), stream.size(), &h);
  if (hs != Status::kOk) throw std::runtime_error(path + ": first packet: " + status_text(hs));
  if (lod > h.levels) throw std::runtime_error("--lod " + std::to_string(lod) + ": the stream has " + std::to_string(h.levels) + " levels");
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
  if (a.has("help") || a.pos.size() != 1) {
    std::puts(
        "usage: gv rtl FILE [--lod K] [--latency N] [--read-ready P] [--write-ready P]\n"
        "Decodes FILE through the RTL decoder core (rtl/gv_core.sv under Verilator, driven by the\n"
        "firmware in firmware/core_driver.cpp over a simulated memory) in lockstep with the\n"
        "reference model, and prints whether every frame matched bit for bit and the core's\n"
        "cycles per frame beside the kernels' ideal of one sample per clock. The memory answers\n"
        "reads after N clocks (default 4); its ports take a request with probability P per clock\n"
        "(default 1). The first mismatch names the kernel, frame, sample and both values. A corrupt\n"
        "packet is reported and decoding resumes at the next I-frame, as gv decode does; the\n"
        "frames and events are checked against the model's stream decoder. Exit status 1 on a\n"
        "mismatch, an error or a damaged stream.");
    return a.has("help") ? 0 : 2;
  }
  const std::string path = a.pos[0];
  return rtl_check(path, read_file(path), static_cast<int>(a.num("lod", 0, 0, kMaxLevels)), a);
}

int cmd_demo(const Args& a) {
  if (a.has("help")) {
    std::puts(
        "usage: gv demo [-o FILE] [--sequence ball|torus|tube] [--frames F] [--size N] [--bpv X]\n"
        "The main job on the bundled default input: synthesizes a mesh animation (default: the\n"
        "thesis' squash-and-stretch Ball, an icosphere of 642 vertices, 48 frames), prepares it\n"
        "(global cut, stretch-minimizing parametrization, 65x65 geometry images), encodes it\n"
        "closed-loop through the model (I, P, B frames, predictors chosen per frame, 4 bits per\n"
        "vertex), writes FILE (default build/gv-demo.gv or gv-demo.gv), decodes the file back\n"
        "through the model's stream decoder, and prints the rate, the L2 shape distance to the\n"
        "original meshes and whether every decoded frame matched the encoder's reconstruction bit\n"
        "for bit; then decodes it again through the RTL decoder core under Verilator (gv rtl)\n"
        "and prints that it matched the model and the core's cycles per frame. Exit status 1 if\n"
        "any frame differs. An existing FILE is replaced only with --overwrite (-y).");
    return 0;
  }
  const std::string seq = a.str("sequence", "ball");
  const int frames = static_cast<int>(a.num("frames", 48, 2, 1000));
  const int n = static_cast<int>(a.num("size", 65, 9, kMaxGrid));
  if (frames < 2 || frames > 1000) throw std::runtime_error("--frames must be 2..1000");
  const std::string out = a.str("output", std::filesystem::is_directory("build") ? "build/gv-demo.gv" : "gv-demo.gv");
  check_output(out, {}, a.overwrite());
  const MeshAnimation m = synth::mesh_by_name(seq, frames);
  validate(m);
  std::printf("gv demo: %s, %zu vertices, %d frames -> %dx%d geometry images\n", m.name.c_str(), m.vertex_count(), frames, n, n);
  PrepareOptions po;
  po.gim.n = n;
  if (default_levels(n) < po.gim.lod) throw std::runtime_error("--size " + std::to_string(n) + ": the grid must be c*2^L+1 with L >= 2");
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
    const FloatImage img = dequantize(f, h);
    TriMesh g;
    g.f = tris;
    for (size_t i = 0; i < static_cast<size_t>(n) * n; ++i) g.v.push_back({img.c[0][i], img.c[1][i], img.c[2][i]});
    sum += surface_distance(TriMesh{m.positions[disp], m.faces}, g, 10000).rms() / diag;
  }
  std::printf("decoded  %zu frames through the model's stream decoder, %u errors (%.0f frames/s)\n", d.frames.size(),
              d.summary.errors, d.frames.size() / t_dec);
  std::printf("match    %d/%d frames bit-exact with the encoder's reconstruction\n", exact, frames);
  std::printf("error    L2 shape distance %.2f x 1e-4 of the bounding-box diagonal (mean over frames)\n",
              1e4 * sum / std::max<size_t>(1, d.frames.size()));
  const int rtl = rtl_check(out, back, 0, a);
  return exact == frames && d.summary.errors == 0 && rtl == 0 ? 0 : 1;
}

int cmd_synth(const Args& a) {
  if (a.has("help") || !a.has("output")) {
    std::puts(
        "usage: gv synth -o FILE [--sequence ball|torus|tube] [--size N] [--frames F] [--gop G]\n"
        "                [--bframes B] [--patches P] [--predict identity|global|local]\n"
        "                [--blend global|local] [--bpv X | --lossless] [--filter NAME]\n"
        "Encodes a synthetic geometry video (exact geometry and stitch table) to FILE. An existing\n"
        "FILE is replaced only with --overwrite (-y).");
    return a.has("help") ? 0 : 2;
  }
  const EncodeConfig c = synth_config(a, EncodeConfig{});
  check_output(a.str("output", ""), {}, a.overwrite());
  SynthResult r = encode_synthetic(c);
  write_file_atomic(a.str("output", ""), r.stream);
  std::printf("%s: %zu bytes, %d frames\n", a.str("output", "").c_str(), r.stream.size(), c.frames);
  return 0;
}

const char* tmode_name(TransformMode m) {
  return m == TransformMode::kIdentity ? "identity" : m == TransformMode::kGlobal ? "global" : "local";
}

json header_json(const SequenceHeader& h) {
  return {{"grid", h.n}, {"levels", h.levels}, {"filter", filter_name(h.filter)}, {"bit_depth", h.bit_depth},
          {"patch_grid", h.patch_grid}, {"overlap", h.overlap}, {"frame_count", h.frame_count},
          {"fps", {h.fps_num, h.fps_den}}, {"stitch_groups", h.group_count}, {"stitch_runs", h.run_count}};
}

int cmd_info(const Args& a) {
  if (a.has("help") || a.pos.size() != 1) {
    std::puts(
        "usage: gv info FILE [--json]\n"
        "Prints every sequence header and every packet: type, frame, references, predictor, sizes;\n"
        "the index and the footer, whose index_offset must point at the index packet. --json prints\n"
        "the same as one JSON document (docs/formats.md). Exit status 1 if FILE is empty, does not\n"
        "start with a sequence header, holds a corrupt packet or a bad footer.");
    return a.has("help") ? 0 : 2;
  }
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
      std::string refs = nrefs ? std::to_string(f.ref[0]) : "-", pred = nrefs ? tmode_name(f.tmode[0]) : "-";
      json rj = json::array(), pj = json::array();
      for (int r = 0; r < nrefs; ++r) { rj.push_back(f.ref[r]); pj.push_back(tmode_name(f.tmode[r])); }
      if (nrefs == 2) {
        refs += "," + std::to_string(f.ref[1]);
        pred += "," + std::string(tmode_name(f.tmode[1])) + (f.bmode == BlendMode::kGlobal ? "/g" : "/l");
      }
      json fj = {{"offset", e.at}, {"display", f.display}, {"type", type_name(f.type)}, {"refs", rj}, {"transform", pj},
                 {"bytes", p.total_len}, {"side", f.side_len}, {"payload", {f.payload_len[0], f.payload_len[1], f.payload_len[2]}}};
      if (nrefs == 2) fj["blend"] = f.bmode == BlendMode::kGlobal ? "global" : "local";
      doc["sequences"].back()["frames"].push_back(fj);
      line("%8zu %5u %4s %8s %-15s %8zu %9u %9u %6u %6u %6u\n", e.at, f.display, type_name(f.type), refs.c_str(), pred.c_str(),
           p.total_len, f.side_len, f.payload_len[0] + f.payload_len[1] + f.payload_len[2], f.payload_len[0],
           f.payload_len[1], f.payload_len[2]);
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
      : path_(path), out_(a.str("output", "")), md5_(a.has("md5")), json_(a.has("json")), per_seq_(a.has("per-sequence")),
        only_(a.has("sequence") ? static_cast<long long>(a.num("sequence", 0, 0, 0xFFFFFFFFll)) : -1), morph_(!a.has("gltf-meshes")) {
    ext_ = std::filesystem::path(out_).extension().string();
    if (out_.empty()) return;
    if (ext_ == ".obj" || ext_ == ".ply") {
      pattern_ = std::make_unique<FramePattern>(out_);
      pattern_->name(1);
    } else if (ext_ != ".raw" && ext_ != ".gltf" && ext_ != ".glb") {
      throw std::runtime_error(out_ + ": unknown output format (use frame_%04d.obj, frame_%04d.ply, .gltf, .glb or .raw)");
    } else if (!per_seq_) {
      check_output(out_, {path}, a.overwrite());
    }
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
    if (pattern_) pattern_ = std::make_unique<FramePattern>(sequence_name(out_, s.index, per_seq_));
    gltf_.clear();
    if (raw_) { std::fclose(raw_); raw_ = nullptr; }
  }
  void frame(const SequenceInfo& s, const DecodedFrame& f) override {
    const bool selected = only_ < 0 || static_cast<long long>(s.index) == only_;
    if (md5_ && selected) {
      const std::string m = frame_md5(f);
      if (json_) frames_.push_back({{"sequence", s.index}, {"display", f.display}, {"type", type_name(f.type)}, {"md5", m}});
      else std::printf("%u %s\n", f.display, m.c_str());
    }
    if (out_.empty() || !selected) return;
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
      v.fps = cur_.fps_den ? static_cast<double>(cur_.fps_num) / cur_.fps_den : 30;
      for (auto& [d, img] : gltf_) {
        v.display.push_back(d);
        v.frames.push_back(std::move(img));
      }
      gltf_.clear();
      gltf_bytes_ = 0;
      write_gltf(v, staged_.stage(gltf_name_), morph_);
    }
  }
  std::string path_, out_, ext_;
  bool md5_, json_, per_seq_;
  long long only_;
  bool morph_;
  std::unique_ptr<FramePattern> pattern_;
  StagedFiles staged_;
  SequenceHeader cur_{};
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
    throw std::runtime_error("--id wants VID:PID in hex, e.g. 1209:0001, got '" + t + "'");
  o->vid = static_cast<uint16_t>(vid);
  o->pid = static_cast<uint16_t>(pid);
}

int cmd_device(const Args& a) {
  if (a.has("help") || a.pos.size() != 1 || a.pos[0] != "list") {
    std::puts(
        "usage: gv device list [--id VID:PID]\n"
        "Lists the gv boards attached over USB (docs/usb.md; default ID 1209:0001): bus and\n"
        "address, protocol and firmware versions, the decoder core's ID and capabilities, and the\n"
        "device's buffers. A board that cannot be opened needs the udev rule of docs/usb.md.");
    return a.has("help") ? 0 : 2;
  }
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

int cmd_play(const Args& a) {
  if (a.has("help") || a.pos.size() != 1 || a.has("emulated") == a.has("device")) {
    std::puts(
        "usage: gv play FILE.gv (--device [--id VID:PID] | --emulated) [--lod K] [--readback OUT [-y]]\n"
        "               [--timeout MS] [--wait MS]\n"
        "Streams FILE.gv to a gv board over USB (docs/usb.md) and prints, per frame, whether the\n"
        "board's MD5 equals the reference model's decode of the same file, the core's cycles, and at\n"
        "the end frames/s and the link's throughput. --device: the first board attached with the ID\n"
        "(default 1209:0001). --emulated: the emulated board, the real firmware on the RTL decoder\n"
        "core under Verilator behind a USB device that libusb reaches through umockdev (gv re-runs\n"
        "itself under umockdev's preload library for this). --lod K decodes at level of detail K.\n"
        "--readback OUT has the board send every decoded frame back (SAMPLES) and writes them as gv\n"
        "decode -o OUT does (frame_%%04d.obj/.ply, .raw, .gltf/.glb), only if every frame arrived.\n"
        "A corrupt packet is reported by the board and playback resumes at the next I-frame. A board\n"
        "that goes away (unplugged, reset) is waited for up to --wait MS (default 10000); playback\n"
        "then resumes at the next I-frame, the frames before it reported as skipped. A transfer not\n"
        "completed within --timeout MS (default 10000) ends playback with a message.\n"
        "Exit status 1 when a frame differs from the model or the board reports an error.");
    return a.has("help") ? 0 : 2;
  }
  const std::string path = a.pos[0];
  const int lod = static_cast<int>(a.num("lod", 0, 0, 15));
  usb::Link::Options o;
  if (a.has("id")) parse_id(a.str("id", ""), &o);
  o.timeout_ms = static_cast<unsigned>(a.num("timeout", 10000, 100, 600000));
  const std::vector<uint8_t> data = read_file(path);
  const StreamFrames want = decode_frames(path, data, lod);  // the model's frames, decode order
#ifdef GV_HAVE_RTL
  std::unique_ptr<sim::CoreSim> core;
  std::unique_ptr<UsbBoard> board;
  if (a.has("emulated")) {
    if (!UsbBoard::in_mock_environment()) {  // again, under the preload library
      const char* old = std::getenv("LD_PRELOAD");
      const std::string pre = std::string("libumockdev-preload.so.0") + (old && *old ? std::string(":") + old : "");
      setenv("LD_PRELOAD", pre.c_str(), 1);
      execv("/proc/self/exe", g_argv);
      throw std::runtime_error(std::string("cannot re-run under umockdev's preload library: ") + std::strerror(errno));
    }
    core = std::make_unique<sim::CoreSim>(size_t{16} << 20);
    board = std::make_unique<UsbBoard>(core->bus());
  }
#else
  if (a.has("emulated")) throw std::runtime_error("--emulated: not built with the RTL core (-DGV_BUILD_RTL=ON)");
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
  if (a.has("help") || a.pos.size() != 1) {
    std::printf(
        "usage: gv decode FILE [--lod K] [--md5] [--json] [-o OUT] [--overwrite | -y] [--keep-going]\n"
        "                 [--sequence K | --per-sequence] [--gltf-meshes] [--max-* LIMIT]\n"
        "Decodes FILE through the reference model, streaming: memory holds the reference frames and\n"
        "the frame being written, whatever the length of the stream.\n"
        "--md5 prints one line per decoded frame (decode order): display index and the MD5 of its\n"
        "samples (x, y, z planes, int16 little-endian, row-major).\n"
        "-o writes the frames: frame_%%04d.obj or .ply one mesh per frame, the field filled with the\n"
        "display index + 1 (%%%% for a literal %%); OUT.raw the samples of each frame at its display\n"
        "position; OUT.gltf or .glb one glTF file with a morph target per frame (--gltf-meshes: one\n"
        "mesh per frame). An existing file is never replaced without --overwrite, and the outputs\n"
        "appear together, complete, or not at all: if any packet is corrupt or any frame is\n"
        "missing, nothing is written unless --keep-going, which writes the frames that decoded at\n"
        "their display positions and lists the missing ones on stderr (and in --json).\n"
        "A stream with several sequences: --sequence K decodes sequence K (0-based) to OUT;\n"
        "--per-sequence writes each sequence K to OUT with .sK before the extension.\n"
        "--json prints a report: sequences, errors, missing frames (and the MD5s with --md5).\n"
        "--lod K decodes at reduced level of detail ((N-1)/2^K + 1 samples a side).\n%s"
        "Exit status 1 if any packet was corrupt or any frame could not be decoded.\n",
        kLimitsHelp);
    return a.has("help") ? 0 : 2;
  }
  const std::string path = a.pos[0];
  if (a.has("sequence") && a.has("per-sequence")) throw std::runtime_error("--sequence and --per-sequence exclude each other");
  const int lod = static_cast<int>(a.num("lod", 0, 0, kMaxLevels));
  DecodeOutput out(a, path);
  Progress bar("decode", 0);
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
  if (a.has("output") && !write)
    std::fprintf(stderr, "%s: nothing written to %s (the stream is damaged; --keep-going writes the frames that decoded)\n",
                 path.c_str(), a.str("output", "").c_str());
  if (a.has("json")) {
    json errs = json::array();
    for (const StreamError& e : rep.errors)
      errs.push_back({{"offset", e.offset}, {"status", status_text(e.status)}, {"skipped", e.skipped}, {"message", e.text}});
    json doc = {{"file", path}, {"bytes", rep.bytes}, {"lod", lod}, {"sequences", seqs}, {"errors", errs},
                {"frames_decoded", rep.summary.frames}, {"written", write}};
    if (a.has("md5")) doc["frames"] = out.frames_json();
    std::printf("%s\n", doc.dump().c_str());
  }
  std::fprintf(stderr, "%s: %u frames decoded in %zu sequences, %u errors, %u frames skipped, %llu missing\n", path.c_str(),
               rep.summary.frames, rep.sequences.size(), rep.summary.errors, rep.summary.skipped,
               static_cast<unsigned long long>(missing));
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
    for (const FloatImage& f : v.frames) {
      TriMesh m;
      m.f = tris;
      m.v.resize(static_cast<size_t>(v.n) * v.n);
      for (size_t i = 0; i < m.v.size(); ++i) m.v[i] = {f.c[0][i], f.c[1][i], f.c[2][i]};
      s.frames.push_back(std::move(m));
    }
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

// Vertex count of the original animation, for bits per vertex: a prepared folder's prepare.json.
size_t prepared_vertices(const std::string& dir) {
  const std::vector<uint8_t> j = read_file(dir + "/prepare.json");
  const json doc = json::parse(j.begin(), j.end(), nullptr, false);
  if (doc.is_discarded() || !doc.is_object() || !doc.contains("vertices") || !doc["vertices"].is_number_unsigned())
    throw std::runtime_error(dir + "/prepare.json: not valid JSON with a \"vertices\" count");
  return doc["vertices"].get<size_t>();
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

int cmd_encode(const Args& a) {
  if (a.has("help") || a.pos.size() != 1 || !a.has("output")) {
    std::puts(
        "usage: gv encode INPUT -o FILE.gv [--bpv X | --quality Q | --lossless] [--size N] [--gop G]\n"
        "                 [--bframes B] [--patches P] [--predict auto|identity|global|local]\n"
        "                 [--blend global|local] [--pbits R] [--bbits R] [--filter legall53|dd97|dd137]\n"
        "INPUT: a mesh animation (as for gv prepare; it is prepared first) or a folder written by\n"
        "gv prepare. --bpv: bits per original vertex per frame, averaged over a GOP (default 4).\n"
        "I-frames get 1 share and P/B-frames --pbits/--bbits shares (default 0.3, thesis Table 6.2).\n"
        "--predict auto (default) tries every predictor per frame and codes a P-frame as an\n"
        "I-frame when that is better. --quality Q: constant quality, each frame cut to the fewest\n"
        "bytes with an RMS sample error of Q quantization steps. Defaults: GOP 20, 0 B-frames,\n"
        "4x4 patches, DD 13/7, size 257. An existing FILE.gv is replaced only with --overwrite (-y);\n"
        "FILE.gv may not be an input.");
    return a.has("help") ? 0 : 2;
  }
  EncodeConfig c;
  c.gop = static_cast<int>(a.num("gop", 20, 1, 100000));
  c.bframes = static_cast<int>(a.num("bframes", 0, 0, 16));
  c.patches = static_cast<int>(a.num("patches", 4, 1, kMaxPatchGrid));
  c.bpv = a.real("bpv", 4.0, 0, 1e6, true);
  c.quality = a.real("quality", 0.0, 0, 1e9);
  c.lossless = a.has("lossless");
  c.p_share = a.real("pbits", 0.3, 0, 100, true);
  c.b_share = a.real("bbits", 0.3, 0, 100, true);
  if (a.has("filter")) c.filter = filter_by_name(a.str("filter", ""));
  const std::string pred = a.str("predict", "auto");
  c.choose = pred == "auto";
  if (!c.choose) c.pmode = mode_by_name(pred);
  if (a.has("blend")) c.bmode = a.str("blend", "") == "global" ? BlendMode::kGlobal : BlendMode::kLocal;
  if (c.gop < 1 || c.bframes < 0 || c.bframes > 16 || c.patches < 1 || c.patches > kMaxPatchGrid || c.bpv <= 0 ||
      c.quality < 0 || c.p_share <= 0 || c.b_share <= 0)
    throw std::runtime_error("option out of range (--gop >= 1, --bframes 0..16, --patches 1..16, --bpv > 0, --quality >= 0, --pbits/--bbits > 0)");
  const std::string input = a.pos[0];
  check_output(a.str("output", ""), input_paths(input), a.overwrite());
  GeometryVideo video;
  size_t verts = 0;
  const auto t0 = std::chrono::steady_clock::now();
  if (is_prepared_dir(input)) {
    video = read_prepared(input);
    verts = prepared_vertices(input);
  } else {
    MeshAnimation m = load_animation(input);
    for (const std::string& note : m.notes) std::fprintf(stderr, "note: %s\n", note.c_str());
    validate(m);
    PrepareOptions opt;
    opt.gim.n = static_cast<int>(a.num("size", 257, 3, kMaxGrid));
    if (default_levels(opt.gim.n) < opt.gim.lod) throw std::runtime_error("--size " + std::to_string(opt.gim.n) + ": the grid must be c*2^L+1 with L >= 2");
    Prepared p = prepare(m, opt, [](const std::string& st) { std::fprintf(stderr, "prepare: %s\n", st.c_str()); });
    video = std::move(p.video);
    verts = m.vertex_count();
  }
  const double t_prep = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  c.n = video.n;
  c.frames = static_cast<int>(video.frames.size());
  c.vertices = static_cast<double>(verts);
  c.patches = std::min(c.patches, video.n);
  const auto t1 = std::chrono::steady_clock::now();
  const EncodeResult r = encode_video(video, c);
  const double t_enc = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  write_file_atomic(a.str("output", ""), r.stream);
  int ni = 0, np = 0, nb = 0;
  for (const auto& i : r.info) (i.type == FrameType::kI ? ni : i.type == FrameType::kP ? np : nb)++;
  std::printf("%s: %zu bytes, %d frames (%d I, %d P, %d B), %.3f bits per vertex per frame (%zu vertices)\n"
              "  prepare %.1f s, encode %.1f s (%.1f frames/s)\n",
              a.str("output", "").c_str(), r.stream.size(), c.frames, ni, np, nb,
              8.0 * r.stream.size() / (static_cast<double>(verts) * c.frames), verts, t_prep, t_enc, c.frames / t_enc);
  return 0;
}

int cmd_eval(const Args& a) {
  if (a.has("help") || a.pos.size() != 2) {
    std::printf(
        "usage: gv eval ORIGINAL FILE.gv [--csv | --json] [--samples K] [--lod K] [--max-* LIMIT]\n"
        "Decodes FILE.gv through the model and measures it against ORIGINAL (a mesh animation or a\n"
        "prepared folder): per frame the L2 shape distance and Hausdorff distance (x 1e-4 of the\n"
        "first frame's bounding-box diagonal, as gv compare), the mean, and the rate in bits per\n"
        "original vertex per frame (bpvf, every byte of the file counted) and decode frames/s.\n"
        "Frames are measured as they decode; FILE.gv must hold one sequence whose display indices\n"
        "are ORIGINAL's frames.\n%s",
        kLimitsHelp);
    return a.has("help") ? 0 : 2;
  }
  if (a.has("csv") && a.has("json")) throw std::runtime_error("--csv and --json exclude each other");
  const Surfaces orig = load_surfaces(a.pos[0]);
  const size_t verts = original_vertices(a.pos[0], orig);
  const double diag = bbox_diagonal(orig.frames[0].v);
  const int samples = static_cast<int>(a.num("samples", 40000, 1, 100000000));
  const int lod = static_cast<int>(a.num("lod", 0, 0, kMaxLevels));
  struct Measure : FrameConsumer {
    const Surfaces* orig;
    std::string path, orig_path;
    double diag;
    int samples;
    std::vector<Tri> tris;
    std::map<uint32_t, std::pair<double, double>> rows;  // display: L2, Hausdorff (x 1e-4)
    Progress* bar;
    void sequence(const SequenceInfo& s) override {
      if (s.index > 0)
        throw std::runtime_error(path + ": byte " + std::to_string(s.offset) + ": a second sequence (gv eval measures one)");
      tris.clear();
    }
    void frame(const SequenceInfo& s, const DecodedFrame& f) override {
      if (f.display >= orig->frames.size())
        throw std::runtime_error(path + ": display index " + std::to_string(f.display) + ", but " + orig_path + " has " +
                                 std::to_string(orig->frames.size()) + " frames");
      if (tris.empty()) tris = grid_triangles(f.n);
      const FloatImage img = dequantize(f, s.header);
      TriMesh g;
      g.f = tris;
      g.v.resize(static_cast<size_t>(f.n) * f.n);
      for (size_t i = 0; i < g.v.size(); ++i) g.v[i] = {img.c[0][i], img.c[1][i], img.c[2][i]};
      const SurfaceDistance d = surface_distance(orig->frames[f.display], g, samples);
      rows[f.display] = {1e4 * d.rms() / diag, 1e4 * d.hausdorff() / diag};
    }
  } m;
  m.orig = &orig;
  m.path = a.pos[1];
  m.orig_path = a.pos[0];
  m.diag = diag;
  m.samples = samples;
  Progress bar("eval", 0);
  const auto t0 = std::chrono::steady_clock::now();
  const DecodeReport rep = decode_file(a.pos[1], lod, limits_from(a), m, &bar);
  const double t_dec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const std::string& e : rep.messages()) std::fprintf(stderr, "%s\n", e.c_str());
  if (m.rows.size() != orig.frames.size())
    throw std::runtime_error(a.pos[1] + ": decoded " + std::to_string(m.rows.size()) + " frames, " + a.pos[0] + " has " +
                             std::to_string(orig.frames.size()));
  const bool csv = a.has("csv"), js = a.has("json");
  const double n = static_cast<double>(m.rows.size());
  const double bpvf = 8.0 * static_cast<double>(rep.bytes) / (static_cast<double>(verts) * n);
  double sl2 = 0, sh = 0;
  json fr = json::array();
  if (csv) std::printf("frame,l2_e4,hausdorff_e4\n");
  for (const auto& [d, v] : m.rows) {
    sl2 += v.first;
    sh += v.second;
    if (csv) std::printf("%u,%.4f,%.4f\n", d + 1, v.first, v.second);
    fr.push_back({{"frame", d + 1}, {"l2_e4", v.first}, {"hausdorff_e4", v.second}});
  }
  if (csv) std::printf("mean,%.4f,%.4f\nbpvf,%.4f\n", sl2 / n, sh / n, bpvf);
  else if (js)
    std::printf("%s\n", json({{"frames", fr}, {"mean_l2_e4", sl2 / n}, {"mean_hausdorff_e4", sh / n}, {"bpvf", bpvf},
                              {"bytes", rep.bytes}, {"decode_fps", n / t_dec}}).dump().c_str());
  else
    std::printf("%s: L2 %.4f x 1e-4 (mean over %zu frames), Hausdorff %.4f x 1e-4, %.3f bpvf, %zu bytes, decode and measure %.1f frames/s\n",
                a.pos[1].c_str(), sl2 / n, m.rows.size(), sh / n, bpvf, rep.bytes, n / t_dec);
  return rep.summary.errors ? 1 : 0;
}

int cmd_prepare(const Args& a) {
  if (a.has("help") || a.pos.size() != 1 || !a.has("output")) {
    std::puts(
        "usage: gv prepare INPUT -o DIR [--size N] [--lod K] [--cut-frames F] [--stretch-all-frames]\n"
        "INPUT: a folder of per-frame .obj/.ply files (natural numeric order), one file, or a\n"
        "comma-separated list. Validates the animation, computes one global cut over all frames,\n"
        "maps it to the square (cut-nodes on multiples of 2^K, default K = 2: N, (N-1)/2+1 and\n"
        "(N-1)/4+1 decimate without cracks), minimizes the L2 stretch, resamples every frame on the\n"
        "N x N grid (default 257) and writes DIR: prepare.json, stitch.txt, cut.txt, param.obj,\n"
        "frames/NNNN.gim (docs/formats.md) and preview.png. DIR is written beside its place and\n"
        "swapped in when complete; an existing DIR is replaced only with --overwrite (-y) and only\n"
        "if gv prepare wrote it. DIR may not be INPUT or hold it.");
    return a.has("help") ? 0 : 2;
  }
  PrepareOptions opt;
  opt.gim.n = static_cast<int>(a.num("size", 257, 3, kMaxGrid));
  opt.gim.lod = static_cast<int>(a.num("lod", 2, 0, kMaxLevels));
  opt.cut.frames = static_cast<int>(a.num("cut-frames", 0, 0, 1000000));
  opt.gim.stretch.all_frames = a.has("stretch-all-frames");
  if (opt.gim.n < 9 || opt.gim.n > kMaxGrid || default_levels(opt.gim.n) < opt.gim.lod || opt.gim.lod < 0)
    throw std::runtime_error("--size " + std::to_string(opt.gim.n) + " with --lod " + std::to_string(opt.gim.lod) +
                             ": the grid must be c*2^L+1 (L >= lod), 9..4097");
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  const std::vector<std::string> inputs = input_paths(a.pos[0]);
  check_prepared_output(a.str("output", ""), inputs, a.overwrite());
  std::fprintf(stderr, "prepare: loading %s\n", a.pos[0].c_str());
  MeshAnimation m = load_animation(a.pos[0]);
  const double t_load = since(t0);
  for (const std::string& note : m.notes) std::fprintf(stderr, "note: %s\n", note.c_str());
  const auto t1 = std::chrono::steady_clock::now();
  validate(m);
  const double t_val = since(t1);
  std::fprintf(stderr, "prepare: %zu frames, %zu vertices, %zu faces\n", m.frame_count(), m.vertex_count(), m.faces.size());
  Prepared p = prepare(m, opt, [](const std::string& st) { std::fprintf(stderr, "prepare: %s\n", st.c_str()); });
  p.times.load = t_load;
  p.times.validate = t_val;
  write_prepared(a.str("output", ""), m, p, inputs, a.overwrite());
  std::printf("%s: %zu frames at %dx%d; genus %d, %d boundary loops; cut %zu edges (%d paths added);\n"
              "  L2 stretch %.4f (mean-value start %.4f); %d corner and %d edge splits; stitch %zu groups, %zu runs\n"
              "  seconds: load %.2f, validate %.2f, cut %.2f, parametrize %.2f, rasterize %.2f\n",
              a.str("output", "").c_str(), p.video.frames.size(), p.param.n, p.param.n, p.topo.genus,
              p.topo.boundary_loops, p.param.cut.size(), p.cut_report.iterations, p.param.stretch.final,
              p.param.stretch.floater, p.param.corner_splits, p.param.edge_splits, p.param.stitch.groups.size(),
              p.param.stitch.runs.size(), p.times.load, p.times.validate, p.times.cut, p.times.parametrize, p.times.rasterize);
  return 0;
}

int cmd_compare(const Args& a) {
  if (a.has("help") || a.pos.size() != 2) {
    std::puts(
        "usage: gv compare A B [--samples K] [--csv | --json]\n"
        "A, B: mesh animations (folder, file or list of .obj/.ply) or folders written by gv prepare.\n"
        "Prints per frame the thesis' L2 shape distance (section 7.1: symmetric RMS point-to-surface\n"
        "distance over K area-uniform samples per direction, default 40000) and the Hausdorff\n"
        "distance, both x 1e-4 of the bounding-box diagonal of A's first frame; and, where A and B\n"
        "share connectivity, vertex RMS (x 1e-4) and the KG error (percent).");
    return a.has("help") ? 0 : 2;
  }
  const Surfaces A = load_surfaces(a.pos[0]), B = load_surfaces(a.pos[1]);
  if (A.frames.size() != B.frames.size())
    throw std::runtime_error(a.pos[1] + ": " + std::to_string(B.frames.size()) + " frames, " + a.pos[0] + " has " +
                             std::to_string(A.frames.size()));
  const int samples = static_cast<int>(a.num("samples", 40000, 1, 100000000));
  const double diag = bbox_diagonal(A.frames[0].v);
  bool same = A.shared_connectivity && B.shared_connectivity;
  for (size_t f = 0; f < A.frames.size() && same; ++f) same = A.frames[f].f == B.frames[f].f && A.frames[f].v.size() == B.frames[f].v.size();
  const bool csv = a.has("csv"), json = a.has("json");
  if (csv) std::printf("frame,l2_e4,hausdorff_e4%s\n", same ? ",vertex_rms_e4,kg_percent" : "");
  else if (!json) std::printf("%6s %10s %12s%s\n", "frame", "L2 e-4", "Hausdorff e-4", same ? "  vertexRMS e-4     KG %" : "");
  double sl2 = 0, sh = 0, sv = 0;
  double kg_num = 0, kg_den = 0;
  std::string js = "{\"frames\":[";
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
    } else if (json) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "%s{\"frame\":%zu,\"l2_e4\":%.4f,\"hausdorff_e4\":%.4f", f ? "," : "", f + 1, l2, h);
      js += buf;
      if (same) { std::snprintf(buf, sizeof buf, ",\"vertex_rms_e4\":%.4f,\"kg_percent\":%.5f", vr, kg); js += buf; }
      js += "}";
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
  } else if (json) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "],\"mean\":{\"l2_e4\":%.4f,\"hausdorff_e4\":%.4f", sl2 / n, sh / n);
    js += buf;
    if (same) { std::snprintf(buf, sizeof buf, ",\"vertex_rms_e4\":%.4f,\"kg_percent\":%.5f", sv / n, kg_all); js += buf; }
    js += "}}";
    std::puts(js.c_str());
  } else {
    std::printf("%6s %10.4f %12.4f", "mean", sl2 / n, sh / n);
    if (same) std::printf("  %13.4f %10.5f", sv / n, kg_all);
    std::printf("\n");
  }
  return 0;
}

void usage() {
  std::puts(
      "usage: gv <verb> [options]   (gv <verb> --help for each)\n"
      "  demo     encode, decode and verify the bundled synthetic animation\n"
      "  synth    encode a synthetic geometry video (ball, torus, tube)\n"
      "  info     print a stream's header and packets\n"
      "  decode   decode a stream through the reference model\n"
      "  encode   mesh animation or prepared folder -> .gv stream\n"
      "  eval     L2 shape distance and bits per vertex of a stream against its original\n"
      "  prepare  mesh animation -> cut, parametrization, stitch table, geometry images\n"
      "  compare  surface distance (L2, Hausdorff) between two sequences, per frame\n"
      "  rtl      decode a stream through the RTL decoder core (Verilator) against the model\n"
      "  play     stream a file to a gv board over USB (or the emulated board) against the model\n"
      "  device   list the gv boards attached over USB");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    usage();
    return argc < 2 ? 2 : 0;
  }
  const std::string verb = argv[1];
  g_argv = argv;
  try {
    const std::vector<std::string> flags = {"help", "json", "csv", "md5", "lossless", "stretch-all-frames", "gltf-meshes",
                                             "overwrite", "keep-going", "per-sequence", "emulated", "device"};
    const Args a = parse(argc, argv, 2, flags);
    if (verb == "demo") return cmd_demo(a);
    if (verb == "synth") return cmd_synth(a);
    if (verb == "info") return cmd_info(a);
    if (verb == "decode") return cmd_decode(a);
    if (verb == "prepare") return cmd_prepare(a);
    if (verb == "encode") return cmd_encode(a);
    if (verb == "eval") return cmd_eval(a);
    if (verb == "compare") return cmd_compare(a);
    if (verb == "rtl") return cmd_rtl(a);
    if (verb == "play") return cmd_play(a);
    if (verb == "device") return cmd_device(a);
    std::fprintf(stderr, "gv: unknown verb '%s'\n", verb.c_str());
    usage();
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gv %s: %s\n", verb.c_str(), e.what());
    return 1;
  }
}
