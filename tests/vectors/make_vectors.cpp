// Generates the conformance vectors in tests/vectors (see README.md there):
//   make_vectors <dir>   writes <name>.gv and <name>.md5 for every vector below.
// Each stream is checked before it is written: the model's stream decoder must reproduce the
// encoder's reconstruction of every frame, and lossless vectors must reproduce the source.
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>

#include "host/encoder.hpp"
#include "host/export.hpp"
#include "host/io.hpp"
#include "host/synth.hpp"
#include "host/vertices.hpp"
#include "model/decoder.hpp"

namespace {

using namespace gv;

struct Vector {
  const char* name;
  const char* sequence;
  int n, frames, gop, bframes, patches;
  Filter filter;
  TransformMode pmode;
  BlendMode bmode;
  double bpv;  // 0: lossless
  int lods;    // also write <name>.lodK.md5 for K = 1..lods
  int loop = 0;  // > 0: frame t is frame t % loop, a looped animation whose later loops are copies
};

constexpr Vector kVectors[] = {
    {"i_ball33_lossless_legall53", "ball", 33, 3, 1, 0, 1, Filter::kLeGall53, TransformMode::kIdentity, BlendMode::kGlobal, 0, 0},
    {"p_torus33_local_dd137", "torus", 33, 8, 8, 0, 2, Filter::kDD137, TransformMode::kLocal, BlendMode::kGlobal, 2.0, 0},
    {"b_tube33_localblend_dd97", "tube", 33, 9, 9, 2, 2, Filter::kDD97, TransformMode::kLocal, BlendMode::kLocal, 2.0, 0},
    {"gop_ball65_global_dd137", "ball", 65, 12, 6, 1, 4, Filter::kDD137, TransformMode::kGlobal, BlendMode::kGlobal, 1.0, 2},
    {"lowrate_torus17_identity_legall53", "torus", 17, 6, 3, 1, 1, Filter::kLeGall53, TransformMode::kIdentity, BlendMode::kGlobal, 0.3, 0},
    {"repeat_torus33_loop_dd137", "torus", 33, 10, 10, 1, 2, Filter::kDD137, TransformMode::kGlobal, BlendMode::kGlobal, 2.0, 0, 6},
};

std::string md5_lines(const std::vector<uint8_t>& s, int lod, std::map<uint32_t, Frame>* frames) {
  StreamFrames d = decode_frames("vector", s, lod);
  if (!d.errors.empty())
    throw std::runtime_error("decode error at byte " + std::to_string(d.errors[0].offset) + ": " + status_text(d.errors[0].status));
  std::string out;
  for (const auto& [disp, m] : d.md5) out += std::to_string(disp) + " " + m + "\n";
  if (frames) *frames = std::move(d.frames);
  return out;
}

// The original-connectivity vector (§17): a twisting torus mesh of 800 vertices, 33², one GOP
// with a B-frame, at 24 bpvf. Checked before it is written: every frame's original vertices decode, within the bound
// the layer's steps set of the source mesh, with its faces.
struct VertexVector {
  std::vector<uint8_t> stream;
  std::string md5, vmd5;
};
VertexVector mesh_vector() {
  const MeshAnimation m = synth::torus_mesh(40, 20, 6);
  OriginalConfig c;
  c.gim.gop = 6;
  c.gim.bframes = 1;
  c.gim.choose = true;
  c.gim.filter = Filter::kDD137;
  c.bpv = 24;
  c.sizes = {33};
  c.bframes = {1};     // the vector holds a B-frame
  c.shares = {0.65};
  c.choose_stretch = false;  // as recorded: the first frame's stretch
  const OriginalResult r = encode_original(m, c);
  struct Check : FrameConsumer {
    const MeshAnimation* m;
    double bound = 0, worst = 0;
    size_t faces = 0, frames = 0;
    std::string vmd5;
    void frame(const SequenceInfo&, const DecodedFrame&) override {}
    void mesh(const SequenceInfo&, const MeshHeader& h) override { faces = h.faces.size(); }
    void vertices(const SequenceInfo& s, const VertexFrame& v) override {
      const std::vector<Vec3> p = vertex_coordinates(v, s.header);
      for (size_t i = 0; i < p.size(); ++i) {
        double e = 0;
        for (int k = 0; k < 3; ++k) e += (p[i][k] - m->positions[v.display][i][k]) * (p[i][k] - m->positions[v.display][i][k]);
        worst = std::max(worst, std::sqrt(e));
      }
      vmd5 += std::to_string(v.display) + " " + vertices_md5(v) + "\n";
      ++frames;
    }
  } chk;
  chk.m = &m;
  const DecodeReport rep = decode_bytes("mesh vector", r.stream.data(), r.stream.size(), 0, {}, chk);
  SequenceHeader h;
  if (!rep.clean() || peek_sequence_header(r.stream.data(), r.stream.size(), &h) != Status::kOk)
    throw std::runtime_error("orig_torus33_mesh_dd137: the stream does not decode cleanly");
  const double unit = std::ldexp(double(h.step[0]), -(h.exponent + kVertexFrac));
  const double st = r.layer.step_t * unit, sn = r.layer.step_n * unit;
  // Each coordinate within (1 - rounding) steps of its place, a B-frame's dead zone b_widen wider
  // (0.6 steps, as first written, held before the dead zones: 0.0010 against 0.00047 since).
  const double e = 1 - r.layer.rounding + c.layer.b_widen;
  const double bound = std::sqrt(2 * (e * st) * (e * st) + (e * sn) * (e * sn)) * 1.01 + 4 * unit;
  if (chk.frames != m.frame_count() || chk.faces != m.faces.size() || chk.worst > bound)
    throw std::runtime_error("orig_torus33_mesh_dd137: the original vertices do not come back within their steps (" + std::to_string(chk.worst) + " > " + std::to_string(bound) + ", " + std::to_string(chk.frames) + " frames)");
  return {r.stream, md5_lines(r.stream, 0, nullptr), chk.vmd5};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 || std::string(argv[1]) == "--help") {
    std::puts("usage: make_vectors DIR\nWrites the conformance vectors (<name>.gv, <name>.md5) into DIR.");
    return argc == 2 ? 0 : 2;
  }
  const std::string dir = argv[1];
  try {
    for (const Vector& v : kVectors) {
      GeometryVideo video = synth::by_name(v.sequence, v.n, v.loop > 0 ? v.loop : v.frames);
      for (int t = v.loop; v.loop > 0 && t < v.frames; ++t) video.frames.push_back(video.frames[static_cast<size_t>(t % v.loop)]);
      EncodeConfig c;
      c.n = v.n;
      c.frames = v.frames;
      c.gop = v.gop;
      c.bframes = v.bframes;
      c.patches = v.patches;
      c.filter = v.filter;
      c.pmode = v.pmode;
      c.bmode = v.bmode;
      c.lossless = v.bpv == 0;
      c.bpv = v.bpv == 0 ? 1 : v.bpv;
      const EncodeResult r = encode_video(video, c);
      std::map<uint32_t, Frame> frames;
      const std::string md5 = md5_lines(r.stream, 0, &frames);
      if (frames.size() != static_cast<size_t>(v.frames)) throw std::runtime_error(std::string(v.name) + ": frames lost");
      if (v.loop > 0 && r.repeats != v.frames - v.loop) throw std::runtime_error(std::string(v.name) + ": the later loop is not coded as copies");
      for (auto& [t, f] : frames) {
        if (v.loop > 0 && f.c != frames.at(t % static_cast<uint32_t>(v.loop)).c)
          throw std::runtime_error(std::string(v.name) + ": frame " + std::to_string(t) + " differs from the frame it copies");
        if (f.c != r.recon.at(t).c) throw std::runtime_error(std::string(v.name) + ": decoder differs from encoder at frame " + std::to_string(t));
        if (v.bpv == 0) {
          const Frame src = quantize(video.frames[t], r.q);
          for (int ch = 0; ch < 3; ++ch)
            for (size_t i = 0; i < src.c[ch].size(); ++i)
              if (std::abs(src.c[ch][i] - f.c[ch][i]) > 1)
                throw std::runtime_error(std::string(v.name) + ": lossless vector differs from its source");
        }
      }
      write_file_atomic(dir + "/" + v.name + ".gv", r.stream);
      write_file_atomic(dir + "/" + v.name + ".md5", std::vector<uint8_t>(md5.begin(), md5.end()));
      for (int lod = 1; lod <= v.lods; ++lod) {
        const std::string m = md5_lines(r.stream, lod, nullptr);
        write_file_atomic(dir + "/" + v.name + ".lod" + std::to_string(lod) + ".md5", std::vector<uint8_t>(m.begin(), m.end()));
      }
      std::printf("%-36s %7zu bytes, %d frames\n", v.name, r.stream.size(), v.frames);
    }
    const VertexVector mv = mesh_vector();
    const std::string name = dir + "/orig_torus33_mesh_dd137";
    write_file_atomic(name + ".gv", mv.stream);
    write_file_atomic(name + ".md5", std::vector<uint8_t>(mv.md5.begin(), mv.md5.end()));
    write_file_atomic(name + ".vmd5", std::vector<uint8_t>(mv.vmd5.begin(), mv.vmd5.end()));
    std::printf("%-36s %7zu bytes, 6 frames, original connectivity\n", "orig_torus33_mesh_dd137", mv.stream.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_vectors: %s\n", e.what());
    return 1;
  }
  return 0;
}
