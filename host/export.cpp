// gv host: mesh exporters (see export.hpp).
#include "host/export.hpp"

#include <tiny_gltf.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>

#include "host/gim.hpp"

namespace gv {

namespace {

std::string planes_md5(const Sample* const* planes, size_t area) {
  std::vector<uint8_t> bytes;
  bytes.reserve(area * kChannels * 2);
  for (int c = 0; c < kChannels; ++c)
    for (size_t i = 0; i < area; ++i) {
      const uint16_t v = static_cast<uint16_t>(planes[c][i]);
      bytes.push_back(static_cast<uint8_t>(v));
      bytes.push_back(static_cast<uint8_t>(v >> 8));
    }
  return md5_hex(bytes.data(), bytes.size());
}

}  // namespace

std::string frame_md5(const Frame& f) {
  const Sample* p[kChannels] = {f.c[0].data(), f.c[1].data(), f.c[2].data()};
  return planes_md5(p, f.c[0].size());
}

std::string frame_md5(const DecodedFrame& f) { return planes_md5(f.plane, static_cast<size_t>(f.n) * f.n); }

std::string vertices_md5(const VertexFrame& v) {
  std::vector<uint8_t> b;
  b.reserve(size_t{v.vertices} * 3 * 8);
  for (size_t i = 0; i < size_t{v.vertices} * 3; ++i)
    for (int k = 0; k < 8; ++k) b.push_back(static_cast<uint8_t>(static_cast<uint64_t>(v.pos[i]) >> (8 * k)));
  return md5_hex(b.data(), b.size());
}

Frame to_frame(const DecodedFrame& f) {
  Frame fr;
  fr.n = f.n;
  const size_t area = static_cast<size_t>(f.n) * f.n;
  for (int k = 0; k < kChannels; ++k) fr.c[k].assign(f.plane[k], f.plane[k] + area);
  return fr;
}

StreamFrames decode_frames(const std::string& path, const std::vector<uint8_t>& data, int lod, Progress* progress,
                           const DecodeLimits& limits) {
  struct Collect : FrameConsumer {
    StreamFrames* r;
    std::string path;
    void sequence(const SequenceInfo& s) override {
      if (s.index > 0)
        throw std::runtime_error(path + ": byte " + std::to_string(s.offset) + ": a second sequence (decode_frames takes one)");
      r->header = s.header;
    }
    void frame(const SequenceInfo&, const DecodedFrame& f) override {
      r->md5.push_back({f.display, frame_md5(f)});
      r->frames[f.display] = to_frame(f);
    }
  };
  StreamFrames r;
  Collect c;
  c.r = &r;
  c.path = path;
  const DecodeReport rep = decode_bytes(path, data.data(), data.size(), lod, limits, c, progress);
  if (rep.sequences.empty()) peek_sequence_header(data.data(), data.size(), &r.header);
  r.header.stitch_groups = r.header.stitch_runs = nullptr;
  r.errors = rep.errors;
  r.summary = rep.summary;
  return r;
}

FloatImage dequantize(const DecodedFrame& f, const SequenceHeader& h) {
  FloatImage img;
  img.n = f.n;
  const size_t area = static_cast<size_t>(f.n) * f.n;
  for (int c = 0; c < 3; ++c) {
    img.c[c].resize(area);
    for (size_t i = 0; i < area; ++i)
      img.c[c][i] = std::ldexp(static_cast<double>(h.origin[c]) + static_cast<double>(f.plane[c][i]) * h.step[c], -h.exponent);
  }
  return img;
}

FloatImage dequantize(const Frame& f, const SequenceHeader& h) {
  DecodedFrame d{};
  d.n = f.n;
  for (int c = 0; c < kChannels; ++c) d.plane[c] = f.c[c].data();
  return dequantize(d, h);
}

DecodedVideo coordinates(const StreamFrames& s, int lod) {
  DecodedVideo v;
  v.n = lod_size(s.header.n, lod);
  v.fps = s.header.fps_den ? static_cast<double>(s.header.fps_num) / s.header.fps_den : 30;
  for (const auto& [disp, f] : s.frames) {
    v.display.push_back(disp);
    v.frames.push_back(dequantize(f, s.header));
  }
  return v;
}

std::vector<uint8_t> mesh_file(const FloatImage& f, const std::string& ext, uint64_t number) {
  const int n = f.n;
  const std::vector<Tri> tris = grid_triangles(n);
  const size_t area = static_cast<size_t>(n) * n;
  std::vector<uint8_t> out;
  if (ext == ".obj") {
    std::ostringstream s;
    s.precision(9);
    s << "# gv decode: frame " << number << ", " << n << "x" << n << " geometry image\n";
    for (size_t i = 0; i < area; ++i) s << "v " << f.c[0][i] << ' ' << f.c[1][i] << ' ' << f.c[2][i] << '\n';
    for (size_t i = 0; i < area; ++i)
      s << "vt " << static_cast<double>(i % n) / (n - 1) << ' ' << 1.0 - static_cast<double>(i / n) / (n - 1) << '\n';
    for (const Tri& t : tris)
      s << "f " << t[0] + 1 << '/' << t[0] + 1 << ' ' << t[1] + 1 << '/' << t[1] + 1 << ' ' << t[2] + 1 << '/' << t[2] + 1 << '\n';
    const std::string str = s.str();
    out.assign(str.begin(), str.end());
  } else if (ext == ".ply") {
    std::ostringstream s;
    s << "ply\nformat binary_little_endian 1.0\ncomment gv decode frame " << number << "\nelement vertex " << area
      << "\nproperty float x\nproperty float y\nproperty float z\nproperty float s\nproperty float t\nelement face "
      << tris.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
    const std::string hdr = s.str();
    out.assign(hdr.begin(), hdr.end());
    auto put = [&](const void* p, size_t k) { out.insert(out.end(), static_cast<const uint8_t*>(p), static_cast<const uint8_t*>(p) + k); };
    for (size_t i = 0; i < area; ++i) {
      const float x[5] = {static_cast<float>(f.c[0][i]), static_cast<float>(f.c[1][i]), static_cast<float>(f.c[2][i]),
                          static_cast<float>(i % n) / (n - 1), 1.0f - static_cast<float>(i / n) / (n - 1)};
      put(x, sizeof x);
    }
    for (const Tri& t : tris) {
      const uint8_t three = 3;
      put(&three, 1);
      put(t.data(), 12);
    }
  } else {
    throw std::runtime_error("unknown mesh format '" + ext + "' (use .obj, .ply, .gltf, .glb or .raw)");
  }
  return out;
}

StreamMeasure measure_stream(const std::vector<TriMesh>& original, int samples, const std::string& name,
                             const std::string& original_name, const std::function<DecodeReport(FrameConsumer&)>& decode) {
  struct Measure : FrameConsumer {
    const std::vector<TriMesh>* orig = nullptr;
    const std::string *name = nullptr, *orig_name = nullptr;
    double diag = 0;
    int samples = 0;
    std::vector<Tri> tris, faces;  // faces: the original-connectivity layer's, when the stream has one
    StreamMeasure out;
    void sequence(const SequenceInfo& s) override {
      if (s.index > 0)
        throw std::runtime_error(*name + ": byte " + std::to_string(s.offset) + ": a second sequence (one is measured)");
      tris.clear();
    }
    void mesh(const SequenceInfo&, const MeshHeader& h) override {
      faces.clear();
      for (const auto& t : h.faces) faces.push_back({static_cast<int>(t[0]), static_cast<int>(t[1]), static_cast<int>(t[2])});
      out.layer = true;
    }
    void check(uint32_t display) const {
      if (display >= orig->size())
        throw std::runtime_error(*name + ": display index " + std::to_string(display) + ", but " + *orig_name + " has " +
                                 std::to_string(orig->size()) + " frames");
    }
    void measure(uint32_t display, const TriMesh& g) {
      const SurfaceDistance d = surface_distance((*orig)[display], g, samples);
      out.rows[display] = {1e4 * d.rms() / diag, 1e4 * d.hausdorff() / diag};
    }
    void vertices(const SequenceInfo& s, const VertexFrame& v) override {
      check(v.display);
      TriMesh g;
      g.f = faces;
      g.v = vertex_coordinates(v, s.header);
      measure(v.display, g);
      const std::vector<Vec3>& o = (*orig)[v.display].v;
      if (o.size() == g.v.size()) {
        double e = 0;
        for (size_t i = 0; i < o.size(); ++i)
          for (int c = 0; c < 3; ++c) e += (o[i][c] - g.v[i][c]) * (o[i][c] - g.v[i][c]);
        out.vertex_rms[v.display] = 1e4 * std::sqrt(e / static_cast<double>(o.size())) / diag;
      }
    }
    void frame(const SequenceInfo& s, const DecodedFrame& f) override {
      check(f.display);
      if (!faces.empty()) return;  // measured as the original mesh, in vertices()
      if (tris.empty()) tris = grid_triangles(f.n);
      measure(f.display, grid_mesh(dequantize(f, s.header), tris));
    }
  } m;
  if (original.empty()) throw std::runtime_error(original_name + ": no frames");
  m.orig = &original;
  m.name = &name;
  m.orig_name = &original_name;
  m.diag = measure_diagonal(original[0].v, original_name);
  m.samples = samples;
  m.out.report = decode(m);
  return std::move(m.out);
}

std::vector<Vec3> vertex_coordinates(const VertexFrame& v, const SequenceHeader& h) {
  std::vector<Vec3> out(v.vertices);
  for (uint32_t i = 0; i < v.vertices; ++i)
    for (int c = 0; c < kChannels; ++c)  // (16 origin + pos step) 2^-(exponent + 4), §17.3
      out[i][c] = std::ldexp(static_cast<double>(h.origin[c]) * (1 << kVertexFrac) + static_cast<double>(v.pos[3 * i + c]) * h.step[c],
                             -(h.exponent + kVertexFrac));
  return out;
}

std::vector<uint8_t> original_mesh_file(const std::vector<Vec3>& v, const MeshHeader& h, const std::string& ext, uint64_t number) {
  std::vector<uint8_t> out;
  if (ext == ".obj") {
    std::ostringstream s;
    s.precision(9);
    s << "# gv decode: frame " << number << ", " << v.size() << " original vertices\n";
    for (const Vec3& p : v) s << "v " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
    for (const auto& t : h.faces) s << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
    const std::string str = s.str();
    out.assign(str.begin(), str.end());
  } else if (ext == ".ply") {
    std::ostringstream s;
    s << "ply\nformat binary_little_endian 1.0\ncomment gv decode frame " << number << "\nelement vertex " << v.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << h.faces.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
    const std::string hdr = s.str();
    out.assign(hdr.begin(), hdr.end());
    auto put = [&](const void* p, size_t k) { out.insert(out.end(), static_cast<const uint8_t*>(p), static_cast<const uint8_t*>(p) + k); };
    for (const Vec3& p : v) {
      const float x[3] = {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])};
      put(x, sizeof x);
    }
    for (const auto& t : h.faces) {
      const uint8_t three = 3;
      const int32_t idx[3] = {static_cast<int32_t>(t[0]), static_cast<int32_t>(t[1]), static_cast<int32_t>(t[2])};
      put(&three, 1);
      put(idx, 12);
    }
  } else {
    throw std::runtime_error("unknown mesh format '" + ext + "' (use .obj or .ply for the original mesh)");
  }
  return out;
}

std::string gltf_bin_name(const std::string& path) {
  const std::filesystem::path p(path);
  if (p.extension() != ".gltf") return "";
  return (p.parent_path() / (p.stem().string() + ".bin")).string();
}

namespace {

// The triangulated grid of a glTF export: which sample each vertex is, and the triangles.
struct GltfTopology {
  std::vector<size_t> sample;  // vertex -> grid sample
  std::vector<uint32_t> index;  // triangles, three vertices each
};

// The grid triangulation; with `weld`, border samples equal in every frame (the cut's copies,
// equal after stitching) become one vertex, and the triangles that then have no surface (where
// the border turns back at a corner, drop_folds) go with the vertices only they used.
GltfTopology gltf_topology(const DecodedVideo& v, bool weld) {
  if (!v.faces.empty()) {  // the original mesh (§17): its vertices and faces as they are
    GltfTopology t;
    t.sample.resize(v.frames[0].c[0].size());
    for (size_t i = 0; i < t.sample.size(); ++i) t.sample[i] = i;
    for (const auto& f : v.faces) t.index.insert(t.index.end(), f.begin(), f.end());
    return t;
  }
  const int n = v.n;
  const size_t area = static_cast<size_t>(n) * n;
  std::vector<uint32_t> vertex(area);
  GltfTopology t;
  std::map<std::vector<double>, uint32_t> seen;
  for (size_t i = 0; i < area; ++i) {
    const size_t r = i / n, c = i % n;
    const bool border = r == 0 || c == 0 || r + 1 == static_cast<size_t>(n) || c + 1 == static_cast<size_t>(n);
    if (weld && border) {
      std::vector<double> key;
      for (const FloatImage& f : v.frames)
        for (int ch = 0; ch < 3; ++ch) key.push_back(f.c[ch][i]);
      const auto [it, fresh] = seen.emplace(std::move(key), static_cast<uint32_t>(t.sample.size()));
      if (!fresh) {
        vertex[i] = it->second;
        continue;
      }
    }
    vertex[i] = static_cast<uint32_t>(t.sample.size());
    t.sample.push_back(i);
  }
  std::vector<Tri> tris = grid_triangles(n);
  for (Tri& tri : tris)
    for (int& x : tri) x = static_cast<int>(vertex[x]);
  if (weld) {
    drop_folds(tris);
    std::vector<int> used(t.sample.size(), -1);  // a fold's tip is left without triangles
    for (const Tri& tri : tris)
      for (int x : tri) used[x] = 0;
    std::vector<size_t> sample;
    for (size_t w = 0; w < used.size(); ++w)
      if (used[w] == 0) {
        used[w] = static_cast<int>(sample.size());
        sample.push_back(t.sample[w]);
      }
    for (Tri& tri : tris)
      for (int& x : tri) x = used[x];
    t.sample.swap(sample);
  }
  for (const Tri& tri : tris)
    for (int x : tri) t.index.push_back(static_cast<uint32_t>(x));
  return t;
}

// Area-weighted vertex normals of frame `f`, unit length; a vertex whose triangles have no area
// keeps `fallback`'s normal (the frame before) or +z.
std::vector<float> vertex_normals(const FloatImage& f, const GltfTopology& t, const std::vector<float>* fallback) {
  const size_t nv = t.sample.size();
  std::vector<double> acc(nv * 3, 0.0);
  auto pos = [&](uint32_t v, int ch) { return f.c[ch][t.sample[v]]; };
  for (size_t k = 0; k + 2 < t.index.size(); k += 3) {
    const uint32_t a = t.index[k], b = t.index[k + 1], c = t.index[k + 2];
    double e1[3], e2[3];
    for (int ch = 0; ch < 3; ++ch) {
      e1[ch] = pos(b, ch) - pos(a, ch);
      e2[ch] = pos(c, ch) - pos(a, ch);
    }
    const double nrm[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    for (uint32_t w : {a, b, c})
      for (int ch = 0; ch < 3; ++ch) acc[3 * w + ch] += nrm[ch];
  }
  std::vector<float> out(nv * 3);
  for (size_t w = 0; w < nv; ++w) {
    const double len = std::sqrt(acc[3 * w] * acc[3 * w] + acc[3 * w + 1] * acc[3 * w + 1] + acc[3 * w + 2] * acc[3 * w + 2]);
    for (int ch = 0; ch < 3; ++ch)
      out[3 * w + ch] = len > 1e-300 ? static_cast<float>(acc[3 * w + ch] / len)
                        : fallback   ? (*fallback)[3 * w + ch]
                                     : (ch == 2 ? 1.f : 0.f);
  }
  return out;
}

}  // namespace

void write_gltf(const DecodedVideo& v, const std::string& path, const GltfExport& o, StagedFiles* staged) {
  if (v.frames.empty()) throw std::runtime_error(path + ": no frames to write");
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "gv";
  m.buffers.emplace_back();
  auto add = [&](const void* data, size_t bytes, int ctype, int type, size_t count, int target,
                 const std::vector<double>& mn = {}, const std::vector<double>& mx = {}) {
    auto& b = m.buffers[0].data;
    while (b.size() % 4) b.push_back(0);
    tinygltf::BufferView bv;
    bv.buffer = 0;
    bv.byteOffset = b.size();
    bv.byteLength = bytes;
    if (target) bv.target = target;
    b.insert(b.end(), static_cast<const uint8_t*>(data), static_cast<const uint8_t*>(data) + bytes);
    m.bufferViews.push_back(bv);
    tinygltf::Accessor a;
    a.bufferView = static_cast<int>(m.bufferViews.size() - 1);
    a.componentType = ctype;
    a.type = type;
    a.count = count;
    a.minValues = mn;
    a.maxValues = mx;
    m.accessors.push_back(a);
    return static_cast<int>(m.accessors.size() - 1);
  };
  const GltfTopology topo = gltf_topology(v, o.weld);
  const size_t nv = topo.sample.size();
  const int ia = add(topo.index.data(), topo.index.size() * 4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                     topo.index.size(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  // A VEC3 attribute (positions or normals), less `base` for a morph target; POSITION needs bounds.
  auto vec3 = [&](const std::vector<float>& x, const std::vector<float>* base, bool bounds) {
    std::vector<float> p(x);
    std::vector<double> mn, mx;
    if (base)
      for (size_t i = 0; i < p.size(); ++i) p[i] -= (*base)[i];
    if (bounds) {
      mn.assign(3, 1e300);
      mx.assign(3, -1e300);
      for (size_t i = 0; i < p.size(); ++i) {
        mn[i % 3] = std::min(mn[i % 3], static_cast<double>(p[i]));
        mx[i % 3] = std::max(mx[i % 3], static_cast<double>(p[i]));
      }
    }
    return add(p.data(), p.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv, TINYGLTF_TARGET_ARRAY_BUFFER, mn, mx);
  };
  auto positions = [&](const FloatImage& f) {
    std::vector<float> p(nv * 3);
    for (size_t w = 0; w < nv; ++w)
      for (int ch = 0; ch < 3; ++ch) p[3 * w + ch] = static_cast<float>(f.c[ch][topo.sample[w]]);
    return p;
  };
  const size_t F = v.frames.size();
  std::vector<std::vector<float>> normals;
  if (o.normals)
    for (size_t k = 0; k < F; ++k) normals.push_back(vertex_normals(v.frames[k], topo, k ? &normals[k - 1] : nullptr));
  // Frame k is shown from display[k] / fps; one more key at (last display + 1) / fps holds the last
  // frame, so the clip lasts frames / fps and a looping player shows every frame for its time.
  std::vector<float> times(F + 1);
  for (size_t k = 0; k < F; ++k) times[k] = static_cast<float>((k < v.display.size() ? v.display[k] : k) / v.fps);
  times[F] = static_cast<float>(((F <= v.display.size() ? v.display[F - 1] : F - 1) + 1.0) / v.fps);
  const int tin = F > 1 ? add(times.data(), times.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, times.size(), 0,
                              {static_cast<double>(times[0])}, {static_cast<double>(times[F])})
                        : -1;
  tinygltf::Scene scene;
  tinygltf::Animation anim;
  anim.name = "gv";
  if (o.morph) {
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.indices = ia;
    const std::vector<float> base = positions(v.frames[0]);
    prim.attributes["POSITION"] = vec3(base, nullptr, true);
    if (o.normals) prim.attributes["NORMAL"] = vec3(normals[0], nullptr, false);
    for (size_t k = 1; k < F; ++k) {
      std::map<std::string, int> target{{"POSITION", vec3(positions(v.frames[k]), &base, true)}};
      if (o.normals) target["NORMAL"] = vec3(normals[k], &normals[0], false);
      prim.targets.push_back(target);
    }
    tinygltf::Mesh mesh;
    mesh.primitives.push_back(prim);
    mesh.weights.assign(F - 1, 0.0);
    m.meshes.push_back(mesh);
    tinygltf::Node node;
    node.mesh = 0;
    node.name = "gv";
    m.nodes.push_back(node);
    scene.nodes.push_back(0);
    if (F > 1) {
      // Key k shows target k-1 alone (frame 0: the base); the last key repeats the last frame.
      std::vector<float> w((F + 1) * (F - 1), 0.f);
      for (size_t k = 1; k <= F; ++k) w[k * (F - 1) + (std::min(k, F - 1) - 1)] = 1.f;
      tinygltf::AnimationSampler s;
      s.input = tin;
      s.output = add(w.data(), w.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, w.size(), 0);
      s.interpolation = "STEP";
      anim.samplers.push_back(s);
      tinygltf::AnimationChannel ch;
      ch.sampler = 0;
      ch.target_node = 0;
      ch.target_path = "weights";
      anim.channels.push_back(ch);
    }
  } else {
    // One node per frame; a STEP scale animation shows each in turn.
    for (size_t k = 0; k < F; ++k) {
      tinygltf::Primitive prim;
      prim.mode = TINYGLTF_MODE_TRIANGLES;
      prim.indices = ia;
      prim.attributes["POSITION"] = vec3(positions(v.frames[k]), nullptr, true);
      if (o.normals) prim.attributes["NORMAL"] = vec3(normals[k], nullptr, false);
      tinygltf::Mesh mesh;
      mesh.primitives.push_back(prim);
      m.meshes.push_back(mesh);
      tinygltf::Node node;
      node.mesh = static_cast<int>(k);
      node.name = "frame " + std::to_string(k + 1);
      node.scale = {k == 0 ? 1.0 : 0.0, k == 0 ? 1.0 : 0.0, k == 0 ? 1.0 : 0.0};
      m.nodes.push_back(node);
      scene.nodes.push_back(static_cast<int>(k));
      if (F == 1) continue;
      std::vector<float> sc((F + 1) * 3, 0.f);
      for (size_t key : {k, k + 1 == F ? F : k})
        for (int c = 0; c < 3; ++c) sc[key * 3 + c] = 1.f;
      tinygltf::AnimationSampler s;
      s.input = tin;
      s.output = add(sc.data(), sc.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, F + 1, 0);
      s.interpolation = "STEP";
      anim.samplers.push_back(s);
      tinygltf::AnimationChannel ch;
      ch.sampler = static_cast<int>(k);
      ch.target_node = static_cast<int>(k);
      ch.target_path = "scale";
      anim.channels.push_back(ch);
    }
  }
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  if (!anim.channels.empty()) m.animations.push_back(anim);
  const bool binary = std::filesystem::path(path).extension() == ".glb";
  std::ostringstream os;
  tinygltf::TinyGLTF w;
  if (!w.WriteGltfSceneToStream(&m, os, !binary, binary)) throw std::runtime_error(path + ": glTF write failed");
  std::string s = os.str();
  const std::string bin = gltf_bin_name(path);
  std::vector<uint8_t> bin_bytes;
  if (!bin.empty()) {
    // tinygltf embeds the buffer as base64; it goes beside the .gltf instead, named by its URI.
    nlohmann::json j = nlohmann::json::parse(s);
    j["buffers"][0]["uri"] = std::filesystem::path(bin).filename().string();
    s = j.dump(2) + "\n";
    bin_bytes = std::move(m.buffers[0].data);
  }
  const std::vector<uint8_t> main_bytes(s.begin(), s.end());
  if (staged) {
    write_file_atomic(staged->stage(path), main_bytes);
    if (!bin.empty()) write_file_atomic(staged->stage(bin), bin_bytes);
  } else {
    if (!bin.empty()) write_file_atomic(bin, bin_bytes);
    write_file_atomic(path, main_bytes);
  }
}

}  // namespace gv
