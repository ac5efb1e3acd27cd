// gv: the geometry-video command line. Verbs: demo, synth, info, decode, prepare, compare, encode,
// eval, rtl.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "host/encoder.hpp"
#include "host/export.hpp"
#include "host/gim.hpp"
#include "host/io.hpp"
#include "host/metric.hpp"
#include "host/prepare.hpp"
#include "host/synth.hpp"
#include "model/decoder.hpp"
#include "model/idwt.hpp"
#ifdef GV_HAVE_RTL
#include "rtl/sim/core_sim.hpp"
#endif

namespace {

using namespace gv;

struct Args {
  std::vector<std::string> pos;
  std::map<std::string, std::string> opt;
  bool has(const std::string& k) const { return opt.count(k) != 0; }
  std::string str(const std::string& k, const std::string& d) const {
    auto it = opt.find(k);
    return it == opt.end() ? d : it->second;
  }
  long num(const std::string& k, long d) const {
    auto it = opt.find(k);
    if (it == opt.end()) return d;
    char* end = nullptr;
    const long v = std::strtol(it->second.c_str(), &end, 10);
    if (!end || *end) throw std::runtime_error("--" + k + " wants an integer, got '" + it->second + "'");
    return v;
  }
  double real(const std::string& k, double d) const {
    auto it = opt.find(k);
    if (it == opt.end()) return d;
    char* end = nullptr;
    const double v = std::strtod(it->second.c_str(), &end);
    if (!end || *end) throw std::runtime_error("--" + k + " wants a number, got '" + it->second + "'");
    return v;
  }
};

// Parses "--key value", "--key=value", "-o value" and flags listed in `flags`.
Args parse(int argc, char** argv, int from, const std::vector<std::string>& flags) {
  Args a;
  for (int i = from; i < argc; ++i) {
    std::string s = argv[i];
    if (s == "-o") s = "--output";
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
  c.n = static_cast<int>(a.num("size", c.n));
  c.frames = static_cast<int>(a.num("frames", c.frames));
  c.gop = static_cast<int>(a.num("gop", c.gop));
  c.bframes = static_cast<int>(a.num("bframes", c.bframes));
  c.patches = static_cast<int>(a.num("patches", c.patches));
  c.bpv = a.real("bpv", c.bpv);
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

// Decodes a stream through the model with a progress bar; errors as "FILE: byte N: what" lines.
struct DecodeResult : StreamFrames {
  std::vector<std::string> messages;
};

DecodeResult decode_all(const std::string& path, const std::vector<uint8_t>& data, int lod) {
  SequenceHeader h;
  const uint32_t total = peek_sequence_header(data.data(), data.size(), &h) == Status::kOk ? h.frame_count : 0;
  Progress bar("decode", total);
  DecodeResult r;
  static_cast<StreamFrames&>(r) = decode_frames(path, data, lod, &bar);
  for (const StreamError& e : r.errors)
    r.messages.push_back(path + ": byte " + std::to_string(e.offset) + ": " +
                         (e.skipped ? "frame skipped until the next I-frame" : status_text(e.status)));
  return r;
}

// Decodes `stream` through the RTL decoder core under Verilator in lockstep with the model and
// prints the match and the cycles per frame. Returns 0 if every frame matched.
int rtl_check(const std::string& path, const std::vector<uint8_t>& stream, int lod, const Args& a) {
#ifdef GV_HAVE_RTL
  sim::MemoryOptions opt;
  opt.latency = static_cast<int>(a.num("latency", 4));
  opt.read_ready = a.real("read-ready", 1.0);
  opt.write_ready = a.real("write-ready", 1.0);
  if (opt.latency < 1 || opt.latency > 64) throw std::runtime_error("--latency must be 1..64 clocks");
  if (!(opt.read_ready > 0 && opt.read_ready <= 1) || !(opt.write_ready > 0 && opt.write_ready <= 1))
    throw std::runtime_error("--read-ready and --write-ready must be in (0, 1]");
  SequenceHeader h;
  const Status hs = peek_sequence_header(stream.data(), stream.size(), &h);
  if (hs != Status::kOk) throw std::runtime_error(path + ": first packet: " + status_text(hs));
  uint32_t count = 0;
  for (size_t pos = 0; pos < stream.size();) {
    Packet pk;
    if (parse_packet(stream.data() + pos, stream.size() - pos, &pk) != Status::kOk) break;
    count += pk.type == PacketType::kFrame;
    pos += pk.total_len;
  }
  Progress bar("rtl", count);
  const sim::Lockstep r = sim::run_lockstep(stream, lod, opt, &bar);
  const sim::CycleSummary c = sim::summarize(r);
  const int m = lod_size(h.n, lod);
  std::printf("rtl      %zu frames through the RTL decoder core (Verilator, %dx%d, memory latency %d): %s\n", r.frames.size(),
              m, m, opt.latency, r.mismatch.empty() && r.error.empty() ? "every frame matched the model bit for bit" : "FAILED");
  if (!r.mismatch.empty()) std::fprintf(stderr, "%s: %s\n", path.c_str(), r.mismatch.c_str());
  if (!r.error.empty()) std::fprintf(stderr, "%s: %s\n", path.c_str(), r.error.c_str());
  if (c.total_ideal) {
    std::printf("cycles   %s\n", sim::describe(c).c_str());
    std::printf("cycles   all: %.3fx the kernels' ideal; at 24 MHz %.0f frames/s; Verilator %.2f M cycles/s\n", c.ratio(),
                24e6 * static_cast<double>(r.frames.size()) / static_cast<double>(c.total), r.sim_cycles / r.sim_seconds / 1e6);
  }
  return r.mismatch.empty() && r.error.empty() ? 0 : 1;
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
        "(default 1). The first mismatch names the kernel, frame, sample and both values. Exit\n"
        "status 1 on a mismatch or error.");
    return a.has("help") ? 0 : 2;
  }
  const std::string path = a.pos[0];
  return rtl_check(path, read_file(path), static_cast<int>(a.num("lod", 0)), a);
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
        "any frame differs.");
    return 0;
  }
  const std::string seq = a.str("sequence", "ball");
  const int frames = static_cast<int>(a.num("frames", 48));
  const int n = static_cast<int>(a.num("size", 65));
  if (frames < 2 || frames > 1000) throw std::runtime_error("--frames must be 2..1000");
  const std::string out = a.str("output", std::filesystem::is_directory("build") ? "build/gv-demo.gv" : "gv-demo.gv");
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
  c.bpv = a.real("bpv", 4.0);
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
  DecodeResult d = decode_all(out, back, 0);
  const double t_dec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count();
  for (const std::string& e : d.messages) std::fprintf(stderr, "%s\n", e.c_str());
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
        "Encodes a synthetic geometry video (exact geometry and stitch table) to FILE.");
    return a.has("help") ? 0 : 2;
  }
  const EncodeConfig c = synth_config(a, EncodeConfig{});
  SynthResult r = encode_synthetic(c);
  write_file_atomic(a.str("output", ""), r.stream);
  std::printf("%s: %zu bytes, %d frames\n", a.str("output", "").c_str(), r.stream.size(), c.frames);
  return 0;
}

int cmd_info(const Args& a) {
  if (a.has("help") || a.pos.size() != 1) {
    std::puts("usage: gv info FILE [--json]\nPrints the sequence header and every packet: type, frame, references, sizes.");
    return a.has("help") ? 0 : 2;
  }
  const std::string path = a.pos[0];
  const std::vector<uint8_t> d = read_file(path);
  const bool json = a.has("json");
  size_t pos = 0;
  bool first = true;
  SequenceHeader h{};
  std::string frames_json;
  while (pos < d.size()) {
    if (d.size() - pos == kFooterBytes && std::memcmp(d.data() + pos + 8, kFooterMagic, 4) == 0) break;
    Packet p;
    const Status st = parse_packet(d.data() + pos, d.size() - pos, &p);
    if (st != Status::kOk) throw std::runtime_error(path + ": packet at byte " + std::to_string(pos) + ": " + status_text(st));
    if (p.type == PacketType::kSequence) {
      const Status hs = parse_sequence_header(p.payload, p.payload_len, &h);
      if (hs != Status::kOk) throw std::runtime_error(path + ": sequence header: " + status_text(hs));
      if (json) {
        std::printf("{\"grid\":%d,\"levels\":%d,\"filter\":\"%s\",\"bit_depth\":%d,\"patch_grid\":%d,"
                    "\"overlap\":%d,\"frame_count\":%u,\"fps\":[%d,%d],\"stitch_groups\":%d,\"stitch_runs\":%d,\"frames\":[",
                    h.n, h.levels, filter_name(h.filter), h.bit_depth, h.patch_grid, h.overlap,
                    h.frame_count, h.fps_num, h.fps_den, h.group_count, h.run_count);
      } else {
        std::printf("sequence  grid %dx%d, %d levels, filter %s, %d-bit samples, %dx%d patches, overlap %d\n",
                    h.n, h.n, h.levels, filter_name(h.filter), h.bit_depth, h.patch_grid, h.patch_grid, h.overlap);
        std::printf("          %u frames at %d/%d fps, stitch: %d cut-node groups, %d pair runs\n",
                    h.frame_count, h.fps_num, h.fps_den, h.group_count, h.run_count);
        std::printf("%8s %5s %4s %8s %8s %9s %9s %6s %6s %6s\n", "offset", "frame", "type", "refs", "bytes",
                    "side", "payload", "x", "y", "z");
      }
    } else if (p.type == PacketType::kFrame) {
      FrameHeader f;
      const Status fs = parse_frame_header(p.payload, p.payload_len, &f);
      if (fs != Status::kOk) throw std::runtime_error(path + ": frame packet at byte " + std::to_string(pos) + ": " + status_text(fs));
      std::string refs = f.type == FrameType::kI ? "-" : std::to_string(f.ref[0]);
      if (f.type == FrameType::kB) refs += "," + std::to_string(f.ref[1]);
      if (json) {
        char buf[256];
        std::snprintf(buf, sizeof buf, "%s{\"offset\":%zu,\"display\":%u,\"type\":\"%s\",\"bytes\":%zu,\"side\":%u,\"payload\":[%u,%u,%u]}",
                      first ? "" : ",", pos, f.display, type_name(f.type), p.total_len, f.side_len,
                      f.payload_len[0], f.payload_len[1], f.payload_len[2]);
        frames_json += buf;
        first = false;
      } else {
        std::printf("%8zu %5u %4s %8s %8zu %9u %9u %6u %6u %6u\n", pos, f.display, type_name(f.type), refs.c_str(),
                    p.total_len, f.side_len, f.payload_len[0] + f.payload_len[1] + f.payload_len[2],
                    f.payload_len[0], f.payload_len[1], f.payload_len[2]);
      }
    } else if (!json) {
      std::printf("%8zu index, %u bytes\n", pos, p.payload_len);
    }
    pos += p.total_len;
  }
  if (json) std::printf("%s],\"bytes\":%zu}\n", frames_json.c_str(), d.size());
  return 0;
}

int cmd_decode(const Args& a) {
  if (a.has("help") || a.pos.size() != 1) {
    std::puts(
        "usage: gv decode FILE [--lod K] [--md5] [-o OUT]\n"
        "Decodes FILE through the reference model. --md5 prints one line per decoded frame\n"
        "(decode order): display index and the MD5 of its samples (x, y, z planes, int16\n"
        "little-endian, row-major). -o writes the frames in display order: OUT.raw as those\n"
        "samples; frame_%04d.obj or .ply one mesh per frame (texture coordinates = grid position);\n"
        "OUT.gltf or .glb one glTF file with a morph target per frame (--gltf-meshes: one mesh\n"
        "per frame).\n"
        "--lod K decodes at reduced level of detail ((N-1)/2^K + 1 samples a side).\n"
        "Exit status 1 if any packet was corrupt or any frame could not be decoded.");
    return a.has("help") ? 0 : 2;
  }
  const std::string path = a.pos[0];
  const std::vector<uint8_t> data = read_file(path);
  DecodeResult d = decode_all(path, data, static_cast<int>(a.num("lod", 0)));
  for (const std::string& e : d.messages) std::fprintf(stderr, "%s\n", e.c_str());
  if (a.has("md5"))
    for (auto& [disp, m] : d.md5) std::printf("%u %s\n", disp, m.c_str());
  const std::string out = a.str("output", "");
  const std::string ext = std::filesystem::path(out).extension().string();
  if (!out.empty() && ext != ".raw") {
    const DecodedVideo v = coordinates(d, static_cast<int>(a.num("lod", 0)));
    if (v.frames.empty()) throw std::runtime_error(path + ": no frame decoded");
    if (ext == ".gltf" || ext == ".glb") write_gltf(v, out, !a.has("gltf-meshes"));
    else write_mesh_frames(v, out);
  } else if (a.has("output")) {
    std::vector<uint8_t> raw;
    for (auto& [disp, f] : d.frames)
      for (int c = 0; c < kChannels; ++c)
        for (Sample s : f.c[c]) {
          raw.push_back(static_cast<uint8_t>(static_cast<uint16_t>(s)));
          raw.push_back(static_cast<uint8_t>(static_cast<uint16_t>(s) >> 8));
        }
    write_file_atomic(a.str("output", ""), raw);
  }
  std::fprintf(stderr, "%s: %u frames decoded, %u errors, %u frames skipped\n", path.c_str(),
               d.summary.frames, d.summary.errors, d.summary.skipped);
  return d.summary.errors || d.summary.skipped ? 1 : 0;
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

// Decodes a stream file through the model: display-ordered frames in coordinates.
DecodedVideo decode_video(const std::string& path, const std::vector<uint8_t>& data, int lod, SequenceHeader* hdr,
                          StreamSummary* sum) {
  DecodeResult d = decode_all(path, data, lod);
  for (const std::string& e : d.messages) std::fprintf(stderr, "%s\n", e.c_str());
  if (hdr) *hdr = d.header;
  if (sum) *sum = d.summary;
  return coordinates(d, lod);
}

// Vertex count of the original animation, for bits per vertex: a prepared folder's prepare.json.
size_t prepared_vertices(const std::string& dir) {
  const std::vector<uint8_t> j = read_file(dir + "/prepare.json");
  const std::string s(j.begin(), j.end());
  const size_t at = s.find("\"vertices\":");
  if (at == std::string::npos) throw std::runtime_error(dir + "/prepare.json: no vertices field");
  return static_cast<size_t>(std::strtoull(s.c_str() + at + 11, nullptr, 10));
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
        "4x4 patches, DD 13/7, size 257.");
    return a.has("help") ? 0 : 2;
  }
  EncodeConfig c;
  c.gop = static_cast<int>(a.num("gop", 20));
  c.bframes = static_cast<int>(a.num("bframes", 0));
  c.patches = static_cast<int>(a.num("patches", 4));
  c.bpv = a.real("bpv", 4.0);
  c.quality = a.real("quality", 0.0);
  c.lossless = a.has("lossless");
  c.p_share = a.real("pbits", 0.3);
  c.b_share = a.real("bbits", 0.3);
  if (a.has("filter")) c.filter = filter_by_name(a.str("filter", ""));
  const std::string pred = a.str("predict", "auto");
  c.choose = pred == "auto";
  if (!c.choose) c.pmode = mode_by_name(pred);
  if (a.has("blend")) c.bmode = a.str("blend", "") == "global" ? BlendMode::kGlobal : BlendMode::kLocal;
  if (c.gop < 1 || c.bframes < 0 || c.bframes > 16 || c.patches < 1 || c.patches > kMaxPatchGrid || c.bpv <= 0 ||
      c.quality < 0 || c.p_share <= 0 || c.b_share <= 0)
    throw std::runtime_error("option out of range (--gop >= 1, --bframes 0..16, --patches 1..16, --bpv > 0, --quality >= 0, --pbits/--bbits > 0)");
  const std::string input = a.pos[0];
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
    opt.gim.n = static_cast<int>(a.num("size", 257));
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
    std::puts(
        "usage: gv eval ORIGINAL FILE.gv [--csv | --json] [--samples K] [--lod K]\n"
        "Decodes FILE.gv through the model and measures it against ORIGINAL (a mesh animation or a\n"
        "prepared folder): per frame the L2 shape distance and Hausdorff distance (x 1e-4 of the\n"
        "first frame's bounding-box diagonal, as gv compare), the mean, and the rate in bits per\n"
        "original vertex per frame (bpvf, every byte of the file counted) and decode frames/s.");
    return a.has("help") ? 0 : 2;
  }
  const Surfaces orig = load_surfaces(a.pos[0]);
  const size_t verts = original_vertices(a.pos[0], orig);
  const std::vector<uint8_t> data = read_file(a.pos[1]);
  SequenceHeader h;
  StreamSummary sum;
  const auto t0 = std::chrono::steady_clock::now();
  const DecodedVideo v = decode_video(a.pos[1], data, static_cast<int>(a.num("lod", 0)), &h, &sum);
  const double t_dec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (v.frames.size() != orig.frames.size())
    throw std::runtime_error(a.pos[1] + ": decoded " + std::to_string(v.frames.size()) + " frames, " + a.pos[0] + " has " +
                             std::to_string(orig.frames.size()));
  const std::vector<Tri> tris = grid_triangles(v.n);
  const double diag = bbox_diagonal(orig.frames[0].v);
  const int samples = static_cast<int>(a.num("samples", 40000));
  const bool csv = a.has("csv"), json = a.has("json");
  const double bpvf = 8.0 * data.size() / (static_cast<double>(verts) * v.frames.size());
  if (csv) std::printf("frame,l2_e4,hausdorff_e4\n");
  std::string js = "{\"frames\":[";
  double sl2 = 0, sh = 0;
  Progress bar("eval", v.frames.size());
  for (size_t f = 0; f < v.frames.size(); ++f) {
    TriMesh g;
    g.f = tris;
    g.v.resize(static_cast<size_t>(v.n) * v.n);
    for (size_t i = 0; i < g.v.size(); ++i) g.v[i] = {v.frames[f].c[0][i], v.frames[f].c[1][i], v.frames[f].c[2][i]};
    const SurfaceDistance d = surface_distance(orig.frames[f], g, samples);
    const double l2 = 1e4 * d.rms() / diag, hd = 1e4 * d.hausdorff() / diag;
    sl2 += l2;
    sh += hd;
    bar.tick(f + 1);
    if (csv) std::printf("%zu,%.4f,%.4f\n", f + 1, l2, hd);
    else if (json) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "%s{\"frame\":%zu,\"l2_e4\":%.4f,\"hausdorff_e4\":%.4f}", f ? "," : "", f + 1, l2, hd);
      js += buf;
    }
  }
  bar.finish();
  const double n = static_cast<double>(v.frames.size());
  if (csv) std::printf("mean,%.4f,%.4f\nbpvf,%.4f\n", sl2 / n, sh / n, bpvf);
  else if (json) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "],\"mean_l2_e4\":%.4f,\"mean_hausdorff_e4\":%.4f,\"bpvf\":%.4f,\"bytes\":%zu,\"decode_fps\":%.1f}",
                  sl2 / n, sh / n, bpvf, data.size(), n / t_dec);
    js += buf;
    std::puts(js.c_str());
  } else {
    std::printf("%s: L2 %.4f x 1e-4 (mean over %zu frames), Hausdorff %.4f x 1e-4, %.3f bpvf, %zu bytes, decode %.1f frames/s\n",
                a.pos[1].c_str(), sl2 / n, v.frames.size(), sh / n, bpvf, data.size(), n / t_dec);
  }
  return sum.errors ? 1 : 0;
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
        "frames/NNNN.gim (docs/formats.md) and preview.png.");
    return a.has("help") ? 0 : 2;
  }
  PrepareOptions opt;
  opt.gim.n = static_cast<int>(a.num("size", 257));
  opt.gim.lod = static_cast<int>(a.num("lod", 2));
  opt.cut.frames = static_cast<int>(a.num("cut-frames", 0));
  opt.gim.stretch.all_frames = a.has("stretch-all-frames");
  if (opt.gim.n < 9 || opt.gim.n > kMaxGrid || default_levels(opt.gim.n) < opt.gim.lod || opt.gim.lod < 0)
    throw std::runtime_error("--size " + std::to_string(opt.gim.n) + " with --lod " + std::to_string(opt.gim.lod) +
                             ": the grid must be c*2^L+1 (L >= lod), 9..4097");
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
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
  write_prepared(a.str("output", ""), m, p);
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
  const int samples = static_cast<int>(a.num("samples", 40000));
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
      "  rtl      decode a stream through the RTL decoder core (Verilator) against the model");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    usage();
    return argc < 2 ? 2 : 0;
  }
  const std::string verb = argv[1];
  try {
    const std::vector<std::string> flags = {"help", "json", "csv", "md5", "lossless", "stretch-all-frames", "gltf-meshes"};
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
    std::fprintf(stderr, "gv: unknown verb '%s'\n", verb.c_str());
    usage();
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gv %s: %s\n", verb.c_str(), e.what());
    return 1;
  }
}
