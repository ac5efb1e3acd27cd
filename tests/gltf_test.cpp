// glTF 2.0 input: files made here with TinyGLTF's writer, loaded back, and compared with the
// positions the glTF specification defines for them (morph targets, skinning, node transforms).
#include <gtest/gtest.h>

#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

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
