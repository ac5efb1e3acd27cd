// gv host: mesh exporters (see export.hpp).
#include "host/export.hpp"

#include <tiny_gltf.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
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

void write_gltf(const DecodedVideo& v, const std::string& path, bool morph) {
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
  const size_t area = static_cast<size_t>(v.n) * v.n;
  const std::vector<Tri> tris = grid_triangles(v.n);
  std::vector<uint32_t> idx;
  for (const Tri& t : tris)
    for (int x : t) idx.push_back(static_cast<uint32_t>(x));
  const int ia = add(idx.data(), idx.size() * 4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, idx.size(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  std::vector<float> uv;
  for (size_t i = 0; i < area; ++i) {
    uv.push_back(static_cast<float>(i % v.n) / (v.n - 1));
    uv.push_back(static_cast<float>(i / v.n) / (v.n - 1));
  }
  const int ta = add(uv.data(), uv.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, area, TINYGLTF_TARGET_ARRAY_BUFFER);
  auto positions = [&](const FloatImage& f, const FloatImage* base) {
    std::vector<float> p(area * 3);
    std::vector<double> mn(3, 1e300), mx(3, -1e300);
    for (size_t i = 0; i < area; ++i)
      for (int c = 0; c < 3; ++c) {
        const double x = f.c[c][i] - (base ? base->c[c][i] : 0.0);
        p[3 * i + c] = static_cast<float>(x);
        mn[c] = std::min(mn[c], static_cast<double>(p[3 * i + c]));
        mx[c] = std::max(mx[c], static_cast<double>(p[3 * i + c]));
      }
    return add(p.data(), p.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, area, TINYGLTF_TARGET_ARRAY_BUFFER, mn, mx);
  };
  const size_t F = v.frames.size();
  std::vector<float> times(F);
  for (size_t k = 0; k < F; ++k) times[k] = static_cast<float>((k < v.display.size() ? v.display[k] : k) / v.fps);
  const int tin = add(times.data(), F * 4, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, F, 0, {0.0}, {static_cast<double>(times.back())});
  tinygltf::Scene scene;
  tinygltf::Animation anim;
  if (morph) {
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.indices = ia;
    prim.attributes["POSITION"] = positions(v.frames[0], nullptr);
    prim.attributes["TEXCOORD_0"] = ta;
    for (size_t k = 1; k < F; ++k) prim.targets.push_back({{"POSITION", positions(v.frames[k], &v.frames[0])}});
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
      // Frame k shows target k-1 alone (frame 0: the base).
      std::vector<float> w(F * (F - 1), 0.f);
      for (size_t k = 1; k < F; ++k) w[k * (F - 1) + (k - 1)] = 1.f;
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
      prim.attributes["POSITION"] = positions(v.frames[k], nullptr);
      prim.attributes["TEXCOORD_0"] = ta;
      tinygltf::Mesh mesh;
      mesh.primitives.push_back(prim);
      m.meshes.push_back(mesh);
      tinygltf::Node node;
      node.mesh = static_cast<int>(k);
      node.name = "frame " + std::to_string(k + 1);
      node.scale = {k == 0 ? 1.0 : 0.0, k == 0 ? 1.0 : 0.0, k == 0 ? 1.0 : 0.0};
      m.nodes.push_back(node);
      scene.nodes.push_back(static_cast<int>(k));
      std::vector<float> sc(F * 3, 0.f);
      for (int c = 0; c < 3; ++c) sc[k * 3 + c] = 1.f;
      tinygltf::AnimationSampler s;
      s.input = tin;
      s.output = add(sc.data(), sc.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, F, 0);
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
  const std::string s = os.str();
  write_file_atomic(path, std::vector<uint8_t>(s.begin(), s.end()));
}

}  // namespace gv
