// glTF 2.0 input: files made here with TinyGLTF's writer, loaded back, and compared with the
// positions the glTF specification defines for them (morph targets, skinning, node transforms).
#include <gtest/gtest.h>

#include <meshoptimizer.h>
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <fstream>
#include <nlohmann/json.hpp>

#include "host/gltf.hpp"
#include "host/mesh.hpp"

namespace gv {
namespace {

namespace fs = std::filesystem;

// Appends float data to buffer 0 and returns a new accessor over it.
int add_floats(tinygltf::Model& m, const std::vector<float>& data, int type, bool with_minmax = false) {
  if (m.buffers.empty()) m.buffers.emplace_back();
  auto& b = m.buffers[0].data;
  while (b.size() % 4) b.push_back(0);
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = b.size();
  v.byteLength = data.size() * 4;
  const size_t at = b.size();
  b.resize(at + data.size() * 4);
  std::memcpy(b.data() + at, data.data(), data.size() * 4);
  m.bufferViews.push_back(v);
  tinygltf::Accessor a;
  a.bufferView = static_cast<int>(m.bufferViews.size() - 1);
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.type = type;
  a.count = data.size() / tinygltf::GetNumComponentsInType(static_cast<uint32_t>(type));
  if (with_minmax) {
    a.minValues = {-10, -10, -10};
    a.maxValues = {10, 10, 10};
  }
  m.accessors.push_back(a);
  return static_cast<int>(m.accessors.size() - 1);
}

int add_indices(tinygltf::Model& m, const std::vector<uint16_t>& idx) {
  auto& b = m.buffers[0].data;
  while (b.size() % 4) b.push_back(0);
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = b.size();
  v.byteLength = idx.size() * 2;
  const size_t at = b.size();
  b.resize(at + idx.size() * 2);
  std::memcpy(b.data() + at, idx.data(), idx.size() * 2);
  m.bufferViews.push_back(v);
  tinygltf::Accessor a;
  a.bufferView = static_cast<int>(m.bufferViews.size() - 1);
  a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  a.type = TINYGLTF_TYPE_SCALAR;
  a.count = idx.size();
  m.accessors.push_back(a);
  return static_cast<int>(m.accessors.size() - 1);
}

// A tetrahedron whose vertex 0 is duplicated (as glTF exporters do at seams): 5 vertices.
const std::vector<float> kTet = {0, 0, 1, 1, 0, 0, 0, 1, 0, -1, -1, 0, 0, 0, 1};
const std::vector<uint16_t> kTetIdx = {0, 2, 1, 4, 1, 3, 0, 3, 2, 1, 2, 3};

void save(const tinygltf::Model& m, const fs::path& p, bool binary) {
  tinygltf::TinyGLTF w;
  ASSERT_TRUE(w.WriteGltfSceneToFile(&m, p.string(), true, true, true, binary)) << p;
}

TEST(Gltf, MorphTargetAnimation) {
  tinygltf::Model m;
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] = add_floats(m, kTet, TINYGLTF_TYPE_VEC3, true);
  prim.indices = add_indices(m, kTetIdx);
  // Target 0 lifts the apex (both copies) by 1 in z.
  std::vector<float> d(15, 0.f);
  d[2] = d[14] = 1;
  prim.targets.push_back({{"POSITION", add_floats(m, d, TINYGLTF_TYPE_VEC3, true)}});
  tinygltf::Mesh mesh;
  mesh.primitives.push_back(prim);
  mesh.weights = {0};
  m.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  node.translation = {10, 0, 0};
  m.nodes.push_back(node);
  tinygltf::Scene sc;
  sc.nodes = {0};
  m.scenes.push_back(sc);
  m.defaultScene = 0;
  tinygltf::Animation an;
  tinygltf::AnimationSampler s;
  s.input = add_floats(m, {0.f, 1.f}, TINYGLTF_TYPE_SCALAR);
  m.accessors[s.input].minValues = {0};
  m.accessors[s.input].maxValues = {1};
  s.output = add_floats(m, {0.f, 1.f}, TINYGLTF_TYPE_SCALAR);
  an.samplers.push_back(s);
  tinygltf::AnimationChannel ch;
  ch.sampler = 0;
  ch.target_node = 0;
  ch.target_path = "weights";
  an.channels.push_back(ch);
  m.animations.push_back(an);
  m.asset.version = "2.0";
  const fs::path dir = fs::temp_directory_path() / "gv_gltf_test";
  fs::create_directories(dir);
  for (bool binary : {false, true}) {
    const fs::path p = dir / (binary ? "morph.glb" : "morph.gltf");
    save(m, p, binary);
    GltfOptions o;
    o.fps = 4;
    const MeshAnimation a = load_gltf(p.string(), o);
    ASSERT_EQ(a.frame_count(), 5u);
    ASSERT_EQ(a.vertex_count(), 4u) << "the duplicated apex is welded";
    EXPECT_EQ(a.faces.size(), 4u);
    for (size_t f = 0; f < 5; ++f) {
      EXPECT_NEAR(a.positions[f][0][2], 1 + 0.25 * f, 1e-6);  // apex rises with the weight
      EXPECT_NEAR(a.positions[f][0][0], 10, 1e-6);           // node translation applies
      EXPECT_NEAR(a.positions[f][1][2], 0, 1e-6);
    }
    validate(a);  // a closed manifold after welding
    // Through the generic entry point too.
    EXPECT_EQ(load_animation(p.string()).frame_count(), 31u);  // default 30 frames per second
  }
}

TEST(Gltf, SkinnedAnimation) {
  tinygltf::Model m;
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] = add_floats(m, kTet, TINYGLTF_TYPE_VEC3, true);
  prim.indices = add_indices(m, kTetIdx);
  // Apex copies follow joint 1, the base joint 0.
  prim.attributes["JOINTS_0"] = add_floats(m, {1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0}, TINYGLTF_TYPE_VEC4);
  // JOINTS_0 must be integer in glTF; convert the accessor to unsigned short.
  {
    tinygltf::Accessor& ja = m.accessors.back();
    std::vector<uint16_t> j = {1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0};
    auto& bv = m.bufferViews[ja.bufferView];
    std::memcpy(m.buffers[0].data.data() + bv.byteOffset, j.data(), j.size() * 2);
    bv.byteLength = j.size() * 2;
    ja.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  }
  prim.attributes["WEIGHTS_0"] = add_floats(m, {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, TINYGLTF_TYPE_VEC4);
  tinygltf::Mesh mesh;
  mesh.primitives.push_back(prim);
  m.meshes.push_back(mesh);
  tinygltf::Node meshnode, j0, j1;
  meshnode.mesh = 0;
  meshnode.skin = 0;
  j0.children = {2};
  j0.name = "j0";  // (TinyGLTF 2.7 writes a node with no members as null)
  j1.name = "j1";
  m.nodes = {meshnode, j0, j1};
  tinygltf::Skin skin;
  skin.joints = {1, 2};
  m.skins.push_back(skin);
  tinygltf::Scene sc;
  sc.nodes = {0, 1};
  m.scenes.push_back(sc);
  // Joint 1 rotates a quarter turn about y over one second.
  tinygltf::Animation an;
  tinygltf::AnimationSampler s;
  s.input = add_floats(m, {0.f, 1.f}, TINYGLTF_TYPE_SCALAR);
  m.accessors[s.input].minValues = {0};
  m.accessors[s.input].maxValues = {1};
  const float h = static_cast<float>(std::sqrt(0.5));
  s.output = add_floats(m, {0, 0, 0, 1, 0, h, 0, h}, TINYGLTF_TYPE_VEC4);
  an.samplers.push_back(s);
  tinygltf::AnimationChannel ch;
  ch.sampler = 0;
  ch.target_node = 2;
  ch.target_path = "rotation";
  an.channels.push_back(ch);
  m.animations.push_back(an);
  m.asset.version = "2.0";
  const fs::path p = fs::temp_directory_path() / "gv_gltf_test" / "skin.gltf";
  fs::create_directories(p.parent_path());
  save(m, p, false);
  GltfOptions o;
  o.fps = 2;
  const MeshAnimation a = load_gltf(p.string(), o);
  ASSERT_EQ(a.frame_count(), 3u);
  // Apex (0,0,1) turned by 90 degrees about y ends at (1,0,0); halfway at 45 degrees.
  EXPECT_NEAR(a.positions[2][0][0], 1, 1e-6);
  EXPECT_NEAR(a.positions[2][0][2], 0, 1e-6);
  EXPECT_NEAR(a.positions[1][0][0], std::sqrt(0.5), 1e-6);
  EXPECT_NEAR(a.positions[1][0][2], std::sqrt(0.5), 1e-6);
  EXPECT_NEAR(a.positions[2][1][0], 1, 1e-6);  // base vertex (1,0,0) stays with joint 0
}

// A .glb in the form gltfpack -c writes (EXT_meshopt_compression): the tetrahedron's positions
// and triangles compressed by meshoptimizer's encoder into the binary chunk, an empty fallback
// buffer standing in for them. `edit` changes the JSON before it is written.
void write_meshopt_glb(const fs::path& p, const std::function<void(nlohmann::json&)>& edit = {}) {
  using nlohmann::json;
  std::vector<unsigned char> vtx(meshopt_encodeVertexBufferBound(5, 12)), idx(meshopt_encodeIndexBufferBound(12, 5));
  vtx.resize(meshopt_encodeVertexBuffer(vtx.data(), vtx.size(), kTet.data(), 5, 12));
  idx.resize(meshopt_encodeIndexBuffer(idx.data(), idx.size(), reinterpret_cast<const unsigned int*>(std::vector<unsigned>(kTetIdx.begin(), kTetIdx.end()).data()), 12));
  std::vector<unsigned char> bin = vtx;
  while (bin.size() % 4) bin.push_back(0);
  const size_t idx_at = bin.size();
  bin.insert(bin.end(), idx.begin(), idx.end());
  while (bin.size() % 4) bin.push_back(0);
  json doc = {
      {"asset", {{"version", "2.0"}}},
      {"extensionsUsed", {"EXT_meshopt_compression"}},
      {"extensionsRequired", {"EXT_meshopt_compression"}},
      {"buffers", {{{"byteLength", bin.size()}}, {{"byteLength", 60 + 24}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}}}},
      {"bufferViews",
       {{{"buffer", 1}, {"byteOffset", 0}, {"byteLength", 60}, {"byteStride", 12},
         {"extensions", {{"EXT_meshopt_compression", {{"buffer", 0}, {"byteOffset", 0}, {"byteLength", vtx.size()}, {"byteStride", 12}, {"count", 5}, {"mode", "ATTRIBUTES"}}}}}},
        {{"buffer", 1}, {"byteOffset", 60}, {"byteLength", 24},
         {"extensions", {{"EXT_meshopt_compression", {{"buffer", 0}, {"byteOffset", idx_at}, {"byteLength", idx.size()}, {"byteStride", 2}, {"count", 12}, {"mode", "TRIANGLES"}}}}}}}},
      {"accessors",
       {{{"bufferView", 0}, {"componentType", 5126}, {"count", 5}, {"type", "VEC3"}, {"min", {-1, -1, 0}}, {"max", {1, 1, 1}}},
        {{"bufferView", 1}, {"componentType", 5123}, {"count", 12}, {"type", "SCALAR"}}}},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
      {"nodes", {{{"mesh", 0}, {"translation", {10, 0, 0}}}}},
      {"scenes", {{{"nodes", {0}}}}},
      {"scene", 0}};
  if (edit) edit(doc);
  std::string text = doc.dump();
  while (text.size() % 4) text.push_back(' ');
  std::ofstream o(p, std::ios::binary);
  auto put = [&](uint32_t x) { o.write(reinterpret_cast<const char*>(&x), 4); };
  o.write("glTF", 4);
  put(2);
  put(static_cast<uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
  put(static_cast<uint32_t>(text.size()));
  put(0x4E4F534A);
  o << text;
  put(static_cast<uint32_t>(bin.size()));
  put(0x004E4942);
  o.write(reinterpret_cast<const char*>(bin.data()), static_cast<std::streamsize>(bin.size()));
}

TEST(Gltf, MeshoptCompressedGlbReadsAsItsUncompressedData) {
  const fs::path dir = fs::temp_directory_path() / "gv_gltf_test";
  fs::create_directories(dir);
  write_meshopt_glb(dir / "meshopt.glb");
  const MeshAnimation a = load_gltf((dir / "meshopt.glb").string());
  ASSERT_EQ(a.frame_count(), 1u);
  ASSERT_EQ(a.vertex_count(), 4u) << "the duplicated apex is welded";
  ASSERT_EQ(a.faces.size(), 4u);
  // The vertices as kTet places them, moved by the node's translation.
  for (size_t v = 0; v < 4; ++v)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(a.positions[0][v][c], kTet[3 * v + c] + (c == 0 ? 10 : 0)) << v << " " << c;
  validate(a);
}

TEST(Gltf, MalformedMeshoptDataGivesClearErrors) {
  const fs::path dir = fs::temp_directory_path() / "gv_gltf_test";
  fs::create_directories(dir);
  using nlohmann::json;
  auto view = [](json& d, int k) -> json& { return d["bufferViews"][k]["extensions"]["EXT_meshopt_compression"]; };
  const std::vector<std::pair<std::function<void(json&)>, std::string>> cases = {
      {[&](json& d) { view(d, 0)["byteLength"] = view(d, 0)["byteLength"].get<int>() - 3; }, "buffer view 0: the compressed data is malformed"},
      {[&](json& d) { view(d, 1)["byteOffset"] = 1 << 20; }, "buffer view 1: the compressed range lies outside the binary chunk"},
      {[&](json& d) { view(d, 0)["count"] = uint64_t{1} << 62; }, "buffer view 0: count 4611686018427387904 x byteStride 12 does not fit"},
      {[&](json& d) { view(d, 0)["byteStride"] = 6; d["bufferViews"][0]["byteStride"] = 6; view(d, 0)["count"] = 10; },
       "buffer view 0: ATTRIBUTES with byteStride 6, not a multiple of 4"},
      {[&](json& d) { view(d, 1)["mode"] = "LINES"; }, "buffer view 1: unknown mode 'LINES'"},
      {[&](json& d) { view(d, 0)["filter"] = "QUATERNION"; }, "filter QUATERNION does not apply to ATTRIBUTES with byteStride 12"},
      {[&](json& d) { view(d, 0)["count"] = -5; }, "buffer view 0: count is not a non-negative integer"},
      {[&](json& d) { d["buffers"][1]["byteLength"] = (uint64_t{1} << 30) + 1; }, "exceed the reader's limit of 1024 MiB"},
      {[&](json& d) { d["bufferViews"][0]["buffer"] = 0; }, "buffer view 0: its buffer 0 is not a fallback buffer"},
      {[&](json& d) { view(d, 1)["mode"] = 7; }, "a field has the wrong type"},
      {[&](json& d) { view(d, 0)["filter"] = json::array(); }, "a field has the wrong type"},
  };
  for (const auto& [edit, want] : cases) {
    write_meshopt_glb(dir / "bad_meshopt.glb", edit);
    try {
      load_gltf((dir / "bad_meshopt.glb").string());
      ADD_FAILURE() << "no error; expected: " << want;
    } catch (const std::exception& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("bad_meshopt.glb: glTF EXT_meshopt_compression: "), std::string::npos) << m;
      EXPECT_NE(m.find(want), std::string::npos) << m;
    }
  }
}

TEST(Gltf, BadFilesGiveClearErrors) {
  const fs::path dir = fs::temp_directory_path() / "gv_gltf_test";
  fs::create_directories(dir);
  std::ofstream(dir / "junk.gltf") << "{ not json";
  try {
    load_gltf((dir / "junk.gltf").string());
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("junk.gltf: glTF"), std::string::npos) << e.what();
  }
  try {
    load_animation((dir / "missing.glb").string());
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("missing.glb: no such file"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gv
