// gv host: glTF 2.0 animation input (see gltf.hpp).
#include "host/gltf.hpp"

#include <meshoptimizer.h>
#include <tiny_gltf.h>

#include <Eigen/Dense>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>

namespace gv {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw std::runtime_error(path + ": " + what); }

// Reads accessor `index` as rows of `comps` doubles (normalized integers mapped to [0,1]/[-1,1]).
// Every offset, stride and count is checked against its buffer before any arithmetic that could
// overflow; an accessor with fewer than `min_comps` components is refused.
std::vector<std::vector<double>> read_accessor(const tinygltf::Model& m, int index, const std::string& path,
                                               const std::string& what, int min_comps) {
  if (index < 0 || index >= static_cast<int>(m.accessors.size())) fail(path, what + ": accessor " + std::to_string(index) + " does not exist");
  const tinygltf::Accessor& a = m.accessors[index];
  if (a.sparse.isSparse) fail(path, what + ": sparse accessors are not supported");
  if (a.bufferView < 0 || a.bufferView >= static_cast<int>(m.bufferViews.size())) fail(path, what + ": accessor without a buffer view");
  const tinygltf::BufferView& v = m.bufferViews[a.bufferView];
  if (v.buffer < 0 || v.buffer >= static_cast<int>(m.buffers.size())) fail(path, what + ": buffer view without a buffer");
  const std::vector<unsigned char>& buf = m.buffers[v.buffer].data;
  const int comps = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
  const int csize = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
  if (comps <= 0 || csize <= 0) fail(path, what + ": unknown accessor type");
  if (comps < min_comps) fail(path, what + ": accessor has " + std::to_string(comps) + " components, needs " + std::to_string(min_comps));
  const size_t elem = static_cast<size_t>(comps) * static_cast<size_t>(csize);
  const size_t stride = v.byteStride ? v.byteStride : elem;
  if (stride < elem || stride > 256) fail(path, what + ": buffer view byteStride " + std::to_string(v.byteStride) + " out of range");
  if (v.byteOffset > buf.size() || v.byteLength > buf.size() - v.byteOffset)
    fail(path, what + ": buffer view runs past its buffer");
  if (a.byteOffset > v.byteLength) fail(path, what + ": accessor byteOffset past its buffer view");
  const size_t room = v.byteLength - a.byteOffset;  // bytes of the view from the accessor's start
  if (a.count > 0 && (a.count - 1 > room / stride || (a.count - 1) * stride + elem > room))
    fail(path, what + ": accessor runs past its buffer");
  const size_t base = v.byteOffset + a.byteOffset;
  std::vector<std::vector<double>> out(a.count, std::vector<double>(comps));
  for (size_t i = 0; i < a.count; ++i)
    for (int c = 0; c < comps; ++c) {
      const unsigned char* p = buf.data() + base + i * stride + static_cast<size_t>(c) * csize;
      double x = 0;
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); x = f; break; }
        case TINYGLTF_COMPONENT_TYPE_DOUBLE: { double d; std::memcpy(&d, p, 8); x = d; break; }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: x = *p; if (a.normalized) x /= 255.0; break;
        case TINYGLTF_COMPONENT_TYPE_BYTE: x = static_cast<int8_t>(*p); if (a.normalized) x = std::max(x / 127.0, -1.0); break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t s; std::memcpy(&s, p, 2); x = s; if (a.normalized) x /= 65535.0; break; }
        case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t s; std::memcpy(&s, p, 2); x = s; if (a.normalized) x = std::max(x / 32767.0, -1.0); break; }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t u; std::memcpy(&u, p, 4); x = u; break; }
        case TINYGLTF_COMPONENT_TYPE_INT: { int32_t u; std::memcpy(&u, p, 4); x = u; break; }
        default: fail(path, what + ": unsupported component type");
      }
      out[i][c] = x;
    }
  return out;
}

struct Trs {
  Eigen::Vector3d t{0, 0, 0}, s{1, 1, 1};
  Eigen::Quaterniond r{1, 0, 0, 0};
  bool has_matrix = false;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d local() const {
    if (has_matrix) return m;
    Eigen::Matrix4d x = Eigen::Matrix4d::Identity();
    x.block<3, 3>(0, 0) = r.normalized().toRotationMatrix() * s.asDiagonal();
    x.block<3, 1>(0, 3) = t;
    return x;
  }
};

// Samples a channel's output at time t (LINEAR, STEP; CUBICSPLINE uses the value of each keyframe).
std::vector<double> sample_channel(const std::vector<std::vector<double>>& in, const std::vector<std::vector<double>>& out,
                                   const std::string& interp, double t, size_t width, bool quat) {
  const bool cubic = interp == "CUBICSPLINE";
  auto value = [&](size_t k) {
    std::vector<double> v(width);
    for (size_t c = 0; c < width; ++c) {
      // Outputs are flattened per keyframe; rows hold the accessor's components.
      const size_t flat = (cubic ? (3 * k + 1) * width : k * width) + c;
      const size_t comps = out[0].size();
      v[c] = out[flat / comps][flat % comps];
    }
    return v;
  };
  // Keyframe times are float32 in practice: a frame time within 1e-6 s of a keyframe is on it.
  constexpr double kEps = 1e-6;
  const size_t n = in.size();
  if (t <= in[0][0] + kEps) return value(0);
  if (t >= in[n - 1][0] - kEps) return value(n - 1);
  size_t k = 0;
  while (k + 1 < n && in[k + 1][0] <= t + kEps) ++k;
  if (in[k + 1][0] - t < kEps) return value(k + 1);
  if (interp == "STEP") return value(k);
  const double u = (t - in[k][0]) / (in[k + 1][0] - in[k][0]);
  std::vector<double> a = value(k), b = value(k + 1), r(width);
  if (quat) {
    Eigen::Quaterniond qa(a[3], a[0], a[1], a[2]), qb(b[3], b[0], b[1], b[2]);
    const Eigen::Quaterniond q = qa.slerp(u, qb);
    return {q.x(), q.y(), q.z(), q.w()};
  }
  for (size_t c = 0; c < width; ++c) r[c] = a[c] + u * (b[c] - a[c]);
  return r;
}

// EXT_meshopt_compression (as gltfpack -c/-cc writes): a .glb whose buffer views are stored
// compressed in its binary chunk, with an empty "fallback" buffer standing in for the data. The
// views are decoded by Debian's meshoptimizer into their fallback buffers, which are appended to
// the binary chunk, and the file is rebuilt as a plain .glb for TinyGLTF. Every count, stride and
// range is checked before decoding, and the decoded bytes are bounded by `max_bytes`; the
// decoder itself refuses malformed data. Returns false (nothing to do) when the file does not
// use the extension.
bool decode_meshopt_glb(const std::string& path, std::vector<unsigned char>& glb, size_t max_bytes) {
  using nlohmann::json;
  auto u32 = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, glb.data() + at, 4);
    return v;
  };
  if (glb.size() < 20 || std::memcmp(glb.data(), "glTF", 4) != 0) return false;  // TinyGLTF names the fault
  const size_t json_len = u32(12);
  if (u32(16) != 0x4E4F534A || json_len > glb.size() - 20) return false;
  json doc = json::parse(glb.begin() + 20, glb.begin() + 20 + static_cast<std::ptrdiff_t>(json_len), nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return false;
  auto uses = [&](const char* list) {
    if (!doc.contains(list) || !doc[list].is_array()) return false;
    for (const auto& e : doc[list])
      if (e == "EXT_meshopt_compression") return true;
    return false;
  };
  if (!uses("extensionsUsed") && !uses("extensionsRequired")) return false;
  const std::string what = "glTF EXT_meshopt_compression: ";
  // The binary chunk: buffer 0, without a uri.
  const size_t bin_at = 20 + ((json_len + 3) & ~size_t{3});
  std::vector<unsigned char> bin;
  if (bin_at + 8 <= glb.size()) {
    const size_t len = u32(bin_at);
    if (u32(bin_at + 4) != 0x004E4942 || len > glb.size() - bin_at - 8) fail(path, what + "malformed binary chunk");
    bin.assign(glb.begin() + static_cast<std::ptrdiff_t>(bin_at + 8), glb.begin() + static_cast<std::ptrdiff_t>(bin_at + 8 + len));
  }
  json& buffers = doc["buffers"];
  json& views = doc["bufferViews"];
  if (!buffers.is_array() || buffers.empty() || buffers[0].contains("uri") || !views.is_array())
    fail(path, what + "the compressed data must be in the .glb's binary chunk (buffer 0)");
  auto number = [&](const json& o, const char* k, uint64_t d, const std::string& where) -> uint64_t {
    if (!o.contains(k)) return d;
    if (!o[k].is_number_unsigned()) fail(path, what + where + ": " + k + " is not a non-negative integer");
    return o[k].get<uint64_t>();
  };
  // Fallback buffers: decoded into, then appended to the binary chunk.
  std::map<size_t, std::vector<unsigned char>> fallback;
  size_t total = 0;
  for (size_t b = 1; b < buffers.size(); ++b) {
    const json& e = buffers[b];
    if (!e.is_object() || !e.contains("extensions") || !e["extensions"].contains("EXT_meshopt_compression")) continue;
    const uint64_t len = number(e, "byteLength", 0, "buffer " + std::to_string(b));
    if (len > max_bytes - total) fail(path, what + "the decoded buffers exceed the reader's limit of " + std::to_string(max_bytes >> 20) + " MiB");
    total += len;
    fallback[b].assign(len, 0);
  }
  for (size_t k = 0; k < views.size(); ++k) {
    json& v = views[k];
    if (!v.is_object() || !v.contains("extensions") || !v["extensions"].contains("EXT_meshopt_compression")) continue;
    const json& x = v["extensions"]["EXT_meshopt_compression"];
    const std::string where = "buffer view " + std::to_string(k);
    const uint64_t src = number(x, "buffer", 0, where), off = number(x, "byteOffset", 0, where), len = number(x, "byteLength", 0, where);
    const uint64_t stride = number(x, "byteStride", 0, where), count = number(x, "count", 0, where);
    const uint64_t dst = number(v, "buffer", 0, where), doff = number(v, "byteOffset", 0, where), dlen = number(v, "byteLength", 0, where);
    const std::string mode = x.value("mode", std::string()), filter = x.value("filter", std::string("NONE"));
    if (src != 0 || off > bin.size() || len > bin.size() - off) fail(path, what + where + ": the compressed range lies outside the binary chunk");
    auto out = fallback.find(dst);
    if (out == fallback.end()) fail(path, what + where + ": its buffer " + std::to_string(dst) + " is not a fallback buffer");
    if (stride == 0 || stride > 256 || count > max_bytes / stride || count * stride > dlen || doff > out->second.size() ||
        dlen > out->second.size() - doff)
      fail(path, what + where + ": count " + std::to_string(count) + " x byteStride " + std::to_string(stride) + " does not fit its " +
                     std::to_string(dlen) + " bytes");
    unsigned char* to = out->second.data() + doff;
    const unsigned char* from = bin.data() + off;
    int rc = -1;
    if (mode == "ATTRIBUTES") {
      if (stride % 4) fail(path, what + where + ": ATTRIBUTES with byteStride " + std::to_string(stride) + ", not a multiple of 4");
      rc = meshopt_decodeVertexBuffer(to, count, stride, from, len);
    } else if (mode == "TRIANGLES" || mode == "INDICES") {
      if (stride != 2 && stride != 4) fail(path, what + where + ": " + mode + " with byteStride " + std::to_string(stride) + ", not 2 or 4");
      if (mode == "TRIANGLES" && count % 3) fail(path, what + where + ": TRIANGLES with a count not a multiple of 3");
      rc = mode == "TRIANGLES" ? meshopt_decodeIndexBuffer(to, count, stride, from, len) : meshopt_decodeIndexSequence(to, count, stride, from, len);
    } else {
      fail(path, what + where + ": unknown mode '" + mode + "'");
    }
    if (rc != 0) fail(path, what + where + ": the compressed data is malformed (meshoptimizer: " + std::to_string(rc) + ")");
    if (filter == "OCTAHEDRAL" && mode == "ATTRIBUTES" && (stride == 4 || stride == 8)) meshopt_decodeFilterOct(to, count, stride);
    else if (filter == "QUATERNION" && mode == "ATTRIBUTES" && stride == 8) meshopt_decodeFilterQuat(to, count, stride);
    else if (filter == "EXPONENTIAL" && mode == "ATTRIBUTES") meshopt_decodeFilterExp(to, count, stride);
    else if (filter != "NONE") fail(path, what + where + ": filter " + filter + " does not apply to " + mode + " with byteStride " + std::to_string(stride));
    v["extensions"].erase("EXT_meshopt_compression");
  }
  // Rebuild: the fallback buffers follow the binary chunk (4-byte aligned); the other buffers
  // keep their order.
  std::map<size_t, size_t> at;
  for (auto& [b, data] : fallback) {
    while (bin.size() % 4) bin.push_back(0);
    at[b] = bin.size();
    bin.insert(bin.end(), data.begin(), data.end());
  }
  std::vector<size_t> renumber(buffers.size());
  json kept = json::array();
  for (size_t b = 0; b < buffers.size(); ++b) {
    if (fallback.count(b)) { renumber[b] = 0; continue; }
    renumber[b] = kept.size();
    kept.push_back(buffers[b]);
  }
  kept[0]["byteLength"] = bin.size();
  for (auto& v : views) {
    if (!v.is_object()) continue;
    const uint64_t b = number(v, "buffer", 0, "a buffer view");
    if (b >= buffers.size()) continue;  // TinyGLTF names the fault
    if (fallback.count(b)) v["byteOffset"] = at[b] + number(v, "byteOffset", 0, "a buffer view");
    v["buffer"] = renumber[b];
  }
  doc["buffers"] = kept;
  for (const char* list : {"extensionsUsed", "extensionsRequired"})
    if (doc.contains(list) && doc[list].is_array()) {
      json l = json::array();
      for (const auto& e : doc[list])
        if (e != "EXT_meshopt_compression") l.push_back(e);
      doc[list] = l;
    }
  std::string text = doc.dump(-1, ' ', false, json::error_handler_t::replace);  // invalid UTF-8 in a name is no reason to refuse
  while (text.size() % 4) text.push_back(' ');
  while (bin.size() % 4) bin.push_back(0);
  std::vector<unsigned char> out;
  auto put = [&](uint32_t x) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<unsigned char>(x >> (8 * i)));
  };
  out.insert(out.end(), {'g', 'l', 'T', 'F'});
  put(2);
  put(static_cast<uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
  put(static_cast<uint32_t>(text.size()));
  put(0x4E4F534A);
  out.insert(out.end(), text.begin(), text.end());
  put(static_cast<uint32_t>(bin.size()));
  put(0x004E4942);
  out.insert(out.end(), bin.begin(), bin.end());
  glb.swap(out);
  return true;
}

}  // namespace

MeshAnimation load_gltf(const std::string& path, const GltfOptions& opt) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  bool ok = false;
  if (ext == ".glb") {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path, "cannot open");
    std::vector<unsigned char> glb((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) fail(path, "read error");
    try {
      decode_meshopt_glb(path, glb, opt.max_decoded_bytes);
    } catch (const nlohmann::json::exception& e) {  // a field of the wrong JSON type
      fail(path, std::string("glTF EXT_meshopt_compression: a field has the wrong type (") + e.what() + ")");
    }
    const std::string dir = std::filesystem::path(path).parent_path().string();
    ok = loader.LoadBinaryFromMemory(&model, &err, &warn, glb.data(), static_cast<unsigned>(glb.size()), dir.empty() ? "." : dir);
  } else {
    ok = loader.LoadASCIIFromFile(&model, &err, &warn, path);
  }
  if (!ok) fail(path, "glTF: " + (err.empty() ? std::string("cannot load") : err));
  // The first node that holds a mesh.
  int mesh_node = -1;
  for (size_t i = 0; i < model.nodes.size(); ++i)
    if (model.nodes[i].mesh >= 0) { mesh_node = static_cast<int>(i); break; }
  if (mesh_node < 0) fail(path, "glTF: no node holds a mesh");
  const tinygltf::Node& node = model.nodes[mesh_node];
  if (node.mesh >= static_cast<int>(model.meshes.size())) fail(path, "glTF: node refers to a missing mesh");
  const tinygltf::Mesh& mesh = model.meshes[node.mesh];

  // Geometry of all triangle primitives, with their morph targets and skin attributes.
  std::vector<Eigen::Vector3d> base;
  std::vector<std::vector<Eigen::Vector3d>> targets;  // [target][vertex]
  std::vector<Eigen::Vector4i> joints;
  std::vector<Eigen::Vector4d> weights;
  std::vector<Tri> faces;
  size_t ntargets = 0;
  for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
    const tinygltf::Primitive& p = mesh.primitives[pi];
    if (p.mode != -1 && p.mode != TINYGLTF_MODE_TRIANGLES) continue;
    const std::string what = "mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(pi);
    auto pos_it = p.attributes.find("POSITION");
    if (pos_it == p.attributes.end()) fail(path, what + ": no POSITION");
    const auto pos = read_accessor(model, pos_it->second, path, what + " POSITION", 3);
    const size_t off = base.size();
    for (const auto& r : pos) base.push_back({r[0], r[1], r[2]});
    if (pi == 0) { ntargets = p.targets.size(); targets.assign(ntargets, {}); }
    if (p.targets.size() != ntargets) fail(path, what + ": primitives have different numbers of morph targets");
    for (size_t t = 0; t < ntargets; ++t) {
      auto it = p.targets[t].find("POSITION");
      std::vector<std::vector<double>> d;
      if (it != p.targets[t].end()) d = read_accessor(model, it->second, path, what + " target " + std::to_string(t), 3);
      if (!d.empty() && d.size() != pos.size()) fail(path, what + " target " + std::to_string(t) + ": wrong vertex count");
      for (size_t v = 0; v < pos.size(); ++v) targets[t].push_back(d.empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(d[v][0], d[v][1], d[v][2]));
    }
    auto ji = p.attributes.find("JOINTS_0"), wi = p.attributes.find("WEIGHTS_0");
    if (node.skin >= 0 && ji != p.attributes.end() && wi != p.attributes.end()) {
      const auto J = read_accessor(model, ji->second, path, what + " JOINTS_0", 4);
      const auto W = read_accessor(model, wi->second, path, what + " WEIGHTS_0", 4);
      if (J.size() != pos.size() || W.size() != pos.size()) fail(path, what + ": skin attributes of the wrong length");
      for (size_t v = 0; v < pos.size(); ++v) {
        Eigen::Vector4i j;
        for (int k = 0; k < 4; ++k) {
          if (!(J[v][k] >= 0 && J[v][k] < 65536)) fail(path, what + ": vertex " + std::to_string(v) + " has joint index out of range");
          j[k] = static_cast<int>(J[v][k]);
        }
        joints.push_back(j);
        weights.push_back({W[v][0], W[v][1], W[v][2], W[v][3]});
      }
    }
    if (p.indices >= 0) {
      const auto idx = read_accessor(model, p.indices, path, what + " indices", 1);
      if (idx.size() % 3) fail(path, what + ": index count is not a multiple of three");
      for (size_t k = 0; k < idx.size(); k += 3) {
        Tri t{};
        for (int j = 0; j < 3; ++j) {
          const double x = idx[k + j][0];
          if (!(x >= 0 && x < static_cast<double>(pos.size())))
            fail(path, what + ": index " + std::to_string(x) + " beyond its " + std::to_string(pos.size()) + " vertices");
          t[j] = static_cast<int>(off + static_cast<size_t>(x));
        }
        faces.push_back(t);
      }
    } else {
      for (size_t k = 0; k + 2 < pos.size(); k += 3)
        faces.push_back({static_cast<int>(off + k), static_cast<int>(off + k + 1), static_cast<int>(off + k + 2)});
    }
  }
  if (faces.empty()) fail(path, "glTF: the mesh has no triangles");
  const bool skinned = node.skin >= 0 && joints.size() == base.size();

  // Node hierarchy and animation.
  std::vector<int> parent(model.nodes.size(), -1);
  for (size_t i = 0; i < model.nodes.size(); ++i)
    for (int c : model.nodes[i].children)
      if (c >= 0 && c < static_cast<int>(parent.size())) parent[c] = static_cast<int>(i);
  std::vector<Trs> rest(model.nodes.size());
  for (size_t i = 0; i < model.nodes.size(); ++i) {
    const tinygltf::Node& n = model.nodes[i];
    if (n.matrix.size() == 16) {
      rest[i].has_matrix = true;
      for (int k = 0; k < 16; ++k) rest[i].m(k % 4, k / 4) = n.matrix[k];  // column-major
    }
    if (n.translation.size() == 3) rest[i].t = {n.translation[0], n.translation[1], n.translation[2]};
    if (n.scale.size() == 3) rest[i].s = {n.scale[0], n.scale[1], n.scale[2]};
    if (n.rotation.size() == 4) rest[i].r = Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
  }
  std::vector<double> rest_weights(ntargets, 0.0);
  for (size_t t = 0; t < ntargets && t < mesh.weights.size(); ++t) rest_weights[t] = mesh.weights[t];
  for (size_t t = 0; t < ntargets && t < node.weights.size(); ++t) rest_weights[t] = node.weights[t];

  const tinygltf::Animation* anim = nullptr;
  double t0 = 0, t1 = 0;
  struct Chan { int node; std::string path, interp; std::vector<std::vector<double>> in, out; };
  std::vector<Chan> chans;
  if (!model.animations.empty()) {
    if (opt.animation < 0 || opt.animation >= static_cast<int>(model.animations.size()))
      fail(path, "glTF: animation " + std::to_string(opt.animation) + " does not exist");
    anim = &model.animations[opt.animation];
    bool first = true;
    for (const auto& c : anim->channels) {
      if (c.sampler < 0 || c.sampler >= static_cast<int>(anim->samplers.size())) fail(path, "glTF: channel without sampler");
      const auto& s = anim->samplers[c.sampler];
      Chan ch{c.target_node, c.target_path, s.interpolation, read_accessor(model, s.input, path, "animation input", 1),
              read_accessor(model, s.output, path, "animation output", 1)};
      if (ch.in.empty() || ch.out.empty()) continue;
      const size_t width = ch.path == "rotation" ? 4 : ch.path == "weights" ? ntargets : ch.path == "translation" || ch.path == "scale" ? 3 : 0;
      if (width == 0) continue;  // a path gv does not animate
      const size_t values = ch.out.size() * ch.out[0].size(), need = (ch.interp == "CUBICSPLINE" ? 3 : 1) * ch.in.size() * width;
      if (values < need)
        fail(path, "glTF: animation sampler output has " + std::to_string(values) + " values, its input needs " + std::to_string(need));
      for (const auto& k : ch.in)
        if (!std::isfinite(k[0])) fail(path, "glTF: animation input time is not finite");
      if (first) { t0 = ch.in.front()[0]; t1 = ch.in.back()[0]; first = false; }
      t0 = std::min(t0, ch.in.front()[0]);
      t1 = std::max(t1, ch.in.back()[0]);
      chans.push_back(std::move(ch));
    }
  }
  constexpr double kMaxFrames = 100000;
  const double span = (t1 - t0) * opt.fps;
  if (anim && !(span >= 0 && span < kMaxFrames))
    fail(path, "glTF: the animation runs from " + std::to_string(t0) + " to " + std::to_string(t1) + " s: more than " +
                   std::to_string(static_cast<int>(kMaxFrames)) + " frames at " + std::to_string(opt.fps) + " frames/s");
  int frames = anim ? static_cast<int>(std::floor(span + 1e-9)) + 1 : 1;
  // A clip whose every channel ends with a STEP key repeating the key before it (a hold, as gv
  // decode writes so that players show the last frame for its time) ends there: the sample at
  // that time is the clip's end, not one more frame.
  bool hold = anim && !chans.empty() && frames > 1 && std::fabs(t0 + (frames - 1) / opt.fps - t1) < 1e-6;
  for (const Chan& c : chans) {
    std::vector<double> flat;
    for (const auto& o : c.out) flat.insert(flat.end(), o.begin(), o.end());
    const size_t keys = c.in.size(), width = flat.size() / keys;
    hold = hold && c.interp == "STEP" && keys >= 2 && std::fabs(c.in.back()[0] - t1) < 1e-6 &&
           std::equal(flat.end() - static_cast<std::ptrdiff_t>(width), flat.end(), flat.end() - static_cast<std::ptrdiff_t>(2 * width));
  }
  if (hold) --frames;
  if (static_cast<double>(frames) * static_cast<double>(base.size() + model.nodes.size()) > opt.max_work)
    fail(path, "glTF: " + std::to_string(frames) + " frames of " + std::to_string(base.size()) + " vertices and " +
                   std::to_string(model.nodes.size()) + " nodes exceed the reader's limit of " +
                   std::to_string(static_cast<long long>(opt.max_work)) + " vertex-or-node samples");

  MeshAnimation out;
  out.name = path;
  for (int f = 0; f < frames; ++f) {
    const double t = t0 + f / opt.fps;
    std::vector<Trs> trs = rest;
    std::vector<double> w = rest_weights;
    for (const Chan& c : chans) {
      if (c.node < 0 || c.node >= static_cast<int>(trs.size())) continue;
      if (c.path == "translation") { auto v = sample_channel(c.in, c.out, c.interp, t, 3, false); trs[c.node].t = {v[0], v[1], v[2]}; trs[c.node].has_matrix = false; }
      else if (c.path == "scale") { auto v = sample_channel(c.in, c.out, c.interp, t, 3, false); trs[c.node].s = {v[0], v[1], v[2]}; trs[c.node].has_matrix = false; }
      else if (c.path == "rotation") { auto v = sample_channel(c.in, c.out, c.interp, t, 4, true); trs[c.node].r = Eigen::Quaterniond(v[3], v[0], v[1], v[2]); trs[c.node].has_matrix = false; }
      else if (c.path == "weights" && c.node == mesh_node && ntargets) w = sample_channel(c.in, c.out, c.interp, t, ntargets, false);
    }
    std::vector<Eigen::Matrix4d> global(trs.size());
    std::vector<char> done(trs.size(), 0);
    std::function<const Eigen::Matrix4d&(int)> world = [&](int i) -> const Eigen::Matrix4d& {
      if (!done[i]) {
        global[i] = parent[i] >= 0 ? Eigen::Matrix4d(world(parent[i]) * trs[i].local()) : trs[i].local();
        done[i] = 1;
      }
      return global[i];
    };
    std::vector<Eigen::Matrix4d> jm;
    if (skinned) {
      const tinygltf::Skin& sk = model.skins[node.skin];
      std::vector<std::vector<double>> ibm;
      if (sk.inverseBindMatrices >= 0) ibm = read_accessor(model, sk.inverseBindMatrices, path, "inverseBindMatrices", 16);
      for (size_t j = 0; j < sk.joints.size(); ++j) {
        Eigen::Matrix4d inv = Eigen::Matrix4d::Identity();
        if (j < ibm.size())
          for (int k = 0; k < 16; ++k) inv(k % 4, k / 4) = ibm[j][k];
        jm.push_back(world(sk.joints[j]) * inv);
      }
    }
    const Eigen::Matrix4d nodeworld = world(mesh_node);
    std::vector<Vec3> pos(base.size());
    for (size_t v = 0; v < base.size(); ++v) {
      Eigen::Vector3d p = base[v];
      for (size_t k = 0; k < ntargets; ++k) p += w[k] * targets[k][v];
      Eigen::Vector4d h(p[0], p[1], p[2], 1);
      if (skinned) {
        Eigen::Matrix4d s = Eigen::Matrix4d::Zero();
        for (int k = 0; k < 4; ++k) {
          const int j = joints[v][k];
          if (weights[v][k] == 0) continue;
          if (j < 0 || j >= static_cast<int>(jm.size())) fail(path, "glTF: vertex " + std::to_string(v) + " names joint " + std::to_string(j) + ", which the skin lacks");
          s += weights[v][k] * jm[j];
        }
        h = s * h;
      } else {
        h = nodeworld * h;
      }
      pos[v] = {h[0], h[1], h[2]};
    }
    if (std::all_of(pos.begin(), pos.end(), [&](const Vec3& p) { return p == pos[0]; }))
      fail(path, "glTF: frame " + std::to_string(f + 1) + " puts every vertex of the mesh at one point (its node is scaled "
                 "to nothing: one mesh per frame, as gv decode --gltf-meshes writes, is not an animation of one mesh; "
                 "gv reads morph targets, node transforms and skins of the first mesh)");
    out.positions.push_back(std::move(pos));
    out.frame_files.push_back(path + " frame " + std::to_string(f + 1));
  }
  // Weld vertices that coincide in the rest pose and move together (glTF splits vertices at
  // attribute seams), so the surface is one connected manifold.
  std::map<std::vector<double>, int> key_to;
  std::vector<int> remap(base.size());
  std::vector<int> kept;
  for (size_t v = 0; v < base.size(); ++v) {
    std::vector<double> key;
    for (const auto& fr : out.positions) key.insert(key.end(), fr[v].begin(), fr[v].end());
    auto [it, fresh] = key_to.emplace(key, static_cast<int>(kept.size()));
    if (fresh) kept.push_back(static_cast<int>(v));
    remap[v] = it->second;
  }
  if (kept.size() != base.size())
    out.notes.push_back(std::to_string(base.size() - kept.size()) + " coincident glTF vertices welded");
  for (auto& fr : out.positions) {
    std::vector<Vec3> k(kept.size());
    for (size_t i = 0; i < kept.size(); ++i) k[i] = fr[kept[i]];
    fr.swap(k);
  }
  for (Tri& t : faces)
    for (int& v : t) v = remap[v];
  // Welding can leave triangles without surface (gv decode's own glTF, unwelded, folds at the
  // corners where its border turns back); they go, and the vertices only they used.
  if (const size_t folds = drop_folds(faces))
    out.notes.push_back(std::to_string(folds) + " triangles without surface after welding dropped");
  out.faces = std::move(faces);
  drop_unused_vertices(out);
  if (!warn.empty()) out.notes.push_back("glTF: " + warn);
  return out;
}

}  // namespace gv
