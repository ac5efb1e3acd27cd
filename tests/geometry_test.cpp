// The pre-process (mesh animation -> geometry images): input, validation errors, topology and cut
// for every case, the parametrization, the stitch table against the model's validation, exact
// seams, the metric, and both shared sequences end to end (docs/formats.md; thesis ch. 3-4, 6.1.1).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "fast/kernels.hpp"
#include "host/cut.hpp"
#include "host/gim.hpp"
#include "host/metric.hpp"
#include "host/prepare.hpp"
#include "host/synth.hpp"
#include "model/syntax.hpp"
#include "model/syntax_enc.hpp"

namespace gv {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("gv_geometry_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(MeshInput, NaturalOrderTriangulationAndUnusedVertices) {
  const fs::path d = temp_dir("input");
  const std::string quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 5 5 5\nf 1 2 3 4\nf 1 5 2\nf -3 5 1\n";
  for (const char* name : {"10.obj", "2.obj", "1.obj"}) write(d / name, quad);
  const std::vector<std::string> files = frame_files(d.string());
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(fs::path(files[0]).filename(), "1.obj");
  EXPECT_EQ(fs::path(files[1]).filename(), "2.obj");
  EXPECT_EQ(fs::path(files[2]).filename(), "10.obj");
  const MeshAnimation m = load_animation(d.string());
  EXPECT_EQ(m.faces.size(), 4u);         // the quad became two triangles
  EXPECT_EQ(m.vertex_count(), 5u);       // vertex 6 is unused
  ASSERT_EQ(m.notes.size(), 2u);
  EXPECT_NE(m.notes[0].find("triangulated"), std::string::npos);
  EXPECT_NE(m.notes[1].find("unused"), std::string::npos);
  const std::vector<std::string> globbed = frame_files((d / "*.obj").string());
  ASSERT_EQ(globbed.size(), 3u);
  EXPECT_EQ(fs::path(globbed[2]).filename(), "10.obj");
  EXPECT_NE(error_of([&] { frame_files((d / "*.ply").string()); }).find("matches no file"), std::string::npos);
  EXPECT_TRUE(natural_less("frame2", "frame10"));
  EXPECT_TRUE(natural_less("0001.obj", "0002.obj"));
}

TEST(MeshInput, PlyAsciiAndBinaryMatchObj) {
  const fs::path d = temp_dir("ply");
  write(d / "a.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                     "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  {
    std::ofstream f(d / "b.ply", std::ios::binary);
    f << "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
         "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
    const double v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    f.write(reinterpret_cast<const char*>(v), sizeof v);
    const unsigned char n = 3;
    const int idx[3] = {0, 1, 2};
    f.write(reinterpret_cast<const char*>(&n), 1);
    f.write(reinterpret_cast<const char*>(idx), sizeof idx);
  }
  const MeshFrame a = read_ply((d / "a.ply").string()), b = read_ply((d / "b.ply").string());
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.faces, b.faces);
  write(d / "c.ply", "ply\nformat binary_big_endian 1.0\nend_header\n");
  EXPECT_NE(error_of([&] { read_ply((d / "c.ply").string()); }).find("not supported"), std::string::npos);
}

TEST(MeshInput, EveryValidationErrorNamesTheFileAndElement) {
  const fs::path d = temp_dir("errors");
  const std::string tet = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";
  write(d / "1.obj", tet);
  write(d / "2.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 2 3 4\nf 3 1 4\n");
  EXPECT_NE(error_of([&] { load_animation(d.string()); }).find("2.obj: face 1 differs from frame 1: connectivity differs"), std::string::npos);
  auto check = [&](const std::string& text, const std::string& want) {
    const fs::path f = d / "x.obj";
    write(f, text);
    const std::string e = error_of([&] { validate(load_animation(f.string())); });
    EXPECT_NE(e.find("x.obj"), std::string::npos) << e;
    EXPECT_NE(e.find(want), std::string::npos) << e;
  };
  check("v 0 0 0\nv 1 0 0\nv 0 1 0\nv nan 0 1\nf 1 2 3\nf 1 2 4\n", "vertex 4 has a non-finite coordinate");
  check("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1e39\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n", "vertex 4 has a coordinate beyond float32 range");
  check("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 0 0 -1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n", "edge 1-2 is non-manifold");
  // Two fans sharing only vertex 1 (a bowtie).
  check("v 0 0 0\nv 1 0 0\nv 1 1 0\nv -1 0 0\nv -1 -1 0\nf 1 2 3\nf 1 4 5\n", "vertex 1 is non-manifold");
  check("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "face 1 is degenerate (zero area");
  check("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 2\n", "face 1 is degenerate (repeats a vertex)");
  check("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 5\nf 1 2 9\n", "refers to no vertex");
  check("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 4 1\n", "inconsistent orientation");
  EXPECT_NE(error_of([&] { validate(synth::two_balls_mesh(1)); }).find("2 connected components"), std::string::npos);
}

struct Case {
  const char* name;
  int genus, loops;
};

TEST(Cut, TopologyAndInitialCutOpenEveryCaseIntoADisk) {
  for (const Case c : {Case{"ball", 0, 0}, Case{"torus", 1, 0}, Case{"tube", 0, 2}}) {
    const MeshAnimation m = synth::mesh_by_name(c.name, 2);
    validate(m);
    const Topology t = topology(m.faces, m.vertex_count());
    EXPECT_EQ(t.genus, c.genus) << c.name;
    EXPECT_EQ(t.boundary_loops, c.loops) << c.name;
    const std::set<Edge> cut = initial_cut(m.faces, m.vertex_count());
    for (const Edge& e : t.boundary) EXPECT_TRUE(cut.count(e)) << c.name << ": boundary edges join the cut";
    const CutMesh cm = cut_open(m.faces, m.vertex_count(), cut);
    EXPECT_TRUE(cm.disk) << c.name;
    if (c.genus == 1) {
      // 2g loops meeting at cut-nodes.
      EXPECT_FALSE(cut_nodes(cut, m.vertex_count()).empty());
    }
  }
}

TEST(Cut, GreedyAugmentationLowersTheFrameAveragedStretch) {
  const MeshAnimation m = synth::ball_mesh(3, 4);
  CutReport rep;
  const std::set<Edge> cut = global_cut(m, CutOptions{}, &rep);
  ASSERT_GE(rep.stretch.size(), 2u);
  for (size_t k = 1; k < rep.stretch.size(); ++k) EXPECT_LT(rep.stretch[k], rep.stretch[k - 1]);
  EXPECT_TRUE(cut_open(m.faces, m.vertex_count(), cut).disk);
}

// The cut and its stretch do not depend on the thread count (the frames are summed in fixed
// chunks).
TEST(Cut, TheThreadCountChangesNothing) {
  const MeshAnimation m = synth::ball_mesh(3, 9);
  std::vector<std::set<Edge>> cuts;
  std::vector<std::vector<double>> stretch;
  for (int t : {1, 2, 3}) {
    fast::set_threads(t);
    CutReport rep;
    cuts.push_back(global_cut(m, CutOptions{}, &rep));
    stretch.push_back(rep.stretch);
  }
  fast::set_threads(0);
  for (size_t k = 1; k < cuts.size(); ++k) {
    EXPECT_EQ(cuts[k], cuts[0]) << k + 1 << " threads";
    EXPECT_EQ(stretch[k], stretch[0]) << k + 1 << " threads";
  }
}

// Samples at complementary perimeter positions are the same surface point; cut-nodes sit on the
// coarse grid; the stitch table passes the model's own validation.
void check_prepared(const MeshAnimation& m, int n, double max_error_e4) {
  PrepareOptions opt;
  opt.gim.n = n;
  const Prepared p = prepare(m, opt);
  EXPECT_EQ(p.outside, 0u) << m.name;
  // No flipped face in the plane.
  for (const Tri& t : p.param.cm.faces) {
    const Vec2 &a = p.param.uv[t[0]], &b = p.param.uv[t[1]], &c = p.param.uv[t[2]];
    ASSERT_GT((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]), 0) << m.name;
  }
  SequenceParams sp;
  sp.n = n;
  sp.levels = 2;
  sp.patch_grid = 1;
  sp.overlap = 0;
  sp.stitch = p.video.stitch;
  const std::vector<uint8_t> pay = write_sequence_payload(sp);
  SequenceHeader h;
  ASSERT_EQ(parse_sequence_header(pay.data(), pay.size(), &h), Status::kOk) << m.name;
  const double diag = bbox_diagonal(m.positions[0]);
  const int per = 4 * (n - 1);
  auto sample = [&](const GeometryImage& f, int q) {
    int r, c;
    perimeter_rc(n, q, &r, &c);
    const size_t i = static_cast<size_t>(r) * n + c;
    return Vec3{f.c[0][i], f.c[1][i], f.c[2][i]};
  };
  for (const auto& g : p.video.stitch.groups)
    for (uint16_t q : g) EXPECT_EQ(q % 4, 0) << m.name << ": cut-node off the coarse grid";
  for (const GeometryImage& f : p.video.frames) {
    for (const StitchRun& r : p.video.stitch.runs)
      for (int k = 0; k < r.length; ++k) {
        const Vec3 a = sample(f, (r.a + k) % per), b = sample(f, (r.b - k + per) % per);
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(a[c], b[c], 1e-9 * diag) << m.name << " run pair " << k;
      }
    for (const auto& g : p.video.stitch.groups)
      for (uint16_t q : g)
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(sample(f, q)[c], sample(f, g[0])[c], 1e-9 * diag) << m.name;
  }
  // Resampling error of every frame.
  const std::vector<Tri> tris = grid_triangles(n);
  for (size_t t = 0; t < m.frame_count(); ++t) {
    TriMesh a{m.positions[t], m.faces}, b;
    b.f = tris;
    for (size_t i = 0; i < static_cast<size_t>(n) * n; ++i)
      b.v.push_back({p.video.frames[t].c[0][i], p.video.frames[t].c[1][i], p.video.frames[t].c[2][i]});
    const double e = 1e4 * surface_distance(a, b, 8000).rms() / diag;
    EXPECT_LT(e, max_error_e4) << m.name << " frame " << t;
  }
}

TEST(Prepare, SyntheticSequencesEndToEnd) {
  check_prepared(synth::ball_mesh(3, 3), 65, 40);
  check_prepared(synth::torus_mesh(48, 24, 3), 65, 40);
  check_prepared(synth::tube_mesh(32, 40, 3), 65, 60);
  check_prepared(synth::ball_mesh(3, 2), 129, 15);
}

TEST(Prepare, FilesRoundTrip) {
  const MeshAnimation m = synth::torus_mesh(24, 12, 2);
  PrepareOptions opt;
  opt.gim.n = 33;
  const Prepared p = prepare(m, opt);
  const fs::path d = temp_dir("files") / "out";
  write_prepared(d.string(), m, p);
  for (const char* f : {"prepare.json", "stitch.txt", "cut.txt", "param.obj", "preview.png", "frames/0001.gim", "frames/0002.gim"})
    EXPECT_TRUE(fs::exists(d / f)) << f;
  EXPECT_TRUE(is_prepared_dir(d.string()));
  const GeometryVideo v = read_prepared(d.string());
  ASSERT_EQ(v.frames.size(), 2u);
  EXPECT_EQ(v.stitch.groups, p.video.stitch.groups);
  ASSERT_EQ(v.stitch.runs.size(), p.video.stitch.runs.size());
  for (int c = 0; c < 3; ++c)
    for (size_t i = 0; i < v.frames[1].c[c].size(); ++i)
      ASSERT_EQ(v.frames[1].c[c][i], static_cast<double>(static_cast<float>(p.video.frames[1].c[c][i])));
  std::vector<uint8_t> bad = {'G', 'V', 'G', 'X'};
  std::ofstream(d / "bad.gim", std::ios::binary).write(reinterpret_cast<const char*>(bad.data()), 4);
  EXPECT_NE(error_of([&] { read_gim((d / "bad.gim").string()); }).find("bad.gim: not a geometry image"), std::string::npos);
}

TEST(GridTriangles, NoTriangleHasTwoBorderEdges) {
  const int n = 9;
  for (const Tri& t : grid_triangles(n)) {
    int border = 0;
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      const int ra = a / n, ca = a % n, rb = b / n, cb = b % n;
      const bool on = (ra == rb && (ra == 0 || ra == n - 1)) || (ca == cb && (ca == 0 || ca == n - 1));
      border += on;
    }
    EXPECT_LE(border, 1);
  }
  EXPECT_EQ(grid_triangles(n).size(), 2u * 8 * 8);
}

TEST(Metric, KnownDistances) {
  TriMesh plane{{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}}};
  TriMesh lifted = plane;
  for (Vec3& v : lifted.v) v[2] = 0.01;
  const SurfaceDistance same = surface_distance(plane, plane, 2000);
  EXPECT_LT(same.rms(), 1e-12);
  const SurfaceDistance d = surface_distance(plane, lifted, 2000);
  EXPECT_NEAR(d.rms(), 0.01, 1e-9);
  EXPECT_NEAR(d.hausdorff(), 0.01, 1e-9);
  // A small square over a big one: from the small one every point is 0.01 away; from the big
  // one, points far from the small square are farther.
  TriMesh small{{{0, 0, 0.01}, {0.1, 0, 0.01}, {0.1, 0.1, 0.01}, {0, 0.1, 0.01}}, {{0, 1, 2}, {0, 2, 3}}};
  const SurfaceDistance s = surface_distance(small, plane, 2000);
  EXPECT_NEAR(s.rms_ab, 0.01, 1e-9);
  EXPECT_GT(s.rms_ba, 0.3);
  // The sampled Hausdorff distance is a lower bound that approaches the true one (the far corner).
  const double corner = std::sqrt(0.9 * 0.9 * 2 + 0.01 * 0.01);
  EXPECT_LE(s.max_ba, corner + 1e-12);
  EXPECT_GT(s.max_ba, corner - 0.08);
}

// The shared sequences (../shared/data): skipped with a message where they are not present.
fs::path shared_data() {
  for (fs::path p : {fs::path(GV_SOURCE_DIR) / ".." / "shared" / "data", fs::path("../shared/data")})
    if (fs::exists(p / "cowheavy")) return p;
  return {};
}

// --stretch auto: both maps are measured, and the one kept is the one that measured nearer, by
// an independent measure of the kept geometry images (the probe's frames, more samples).
TEST(Prepare, TheStretchChoiceKeepsTheMapThatMeasuresNearer) {
  const MeshAnimation m = synth::tube_mesh(32, 40, 12);
  PrepareOptions opt;
  opt.gim.n = 33;
  const Prepared fixed = prepare(m, opt);
  EXPECT_EQ(fixed.probe_l2_first, 0) << "not measured without choose_stretch";
  EXPECT_FALSE(fixed.stretch_all_frames);
  opt.choose_stretch = true;
  const Prepared p = prepare(m, opt);
  ASSERT_GT(p.probe_l2_first, 0);
  ASSERT_GT(p.probe_l2_all, 0);
  EXPECT_NE(p.probe_l2_first, p.probe_l2_all);
  EXPECT_EQ(p.stretch_all_frames, p.probe_l2_all < p.probe_l2_first);
  PrepareOptions other = opt;
  other.choose_stretch = false;
  other.gim.stretch.all_frames = !p.stretch_all_frames;
  const Prepared q = prepare(m, other);
  const std::vector<Tri> tris = grid_triangles(opt.gim.n);
  auto l2 = [&](const Prepared& x) {
    double s = 0;
    for (size_t f = 0; f < m.frame_count(); ++f) {
      TriMesh b{{}, tris};
      for (size_t i = 0; i < x.video.frames[f].c[0].size(); ++i)
        b.v.push_back({x.video.frames[f].c[0][i], x.video.frames[f].c[1][i], x.video.frames[f].c[2][i]});
      s += surface_distance(TriMesh{m.positions[f], m.faces}, b, 20000, 7).rms();
    }
    return s;
  };
  EXPECT_LT(l2(p), l2(q)) << "the map kept measures nearer on every frame, at another seed";
}

// --size auto: the larger grid only where the smaller one's probe is above the floor and the
// larger's samples fit the memory bound; where both are measured, the one kept is nearer by an
// independent measure (every frame, more samples, another seed) of both grids' geometry images.
TEST(Prepare, TheGridChoiceKeepsTheSmallerUnlessTheLargerMeasuresNearer) {
  const MeshAnimation m = synth::tube_mesh(32, 40, 6);
  PrepareOptions opt;
  opt.choose_size = true;
  opt.auto_grid = {17, 33};
  opt.auto_grid_floor_e4 = 1e9;
  const Prepared within = prepare(m, opt);
  EXPECT_EQ(within.param.n, 17);
  EXPECT_GT(within.probe_l2_size[0], 0);
  EXPECT_EQ(within.probe_l2_size[1], 0) << "the larger grid is not tried when the smaller is within the floor";
  opt.auto_grid_floor_e4 = 0;
  opt.auto_grid_max_bytes = 6.0 * 33 * 33 * 3 * sizeof(GeometryImage::value_type) - 1;
  const Prepared bounded = prepare(m, opt);
  EXPECT_EQ(bounded.param.n, 17);
  EXPECT_EQ(bounded.probe_l2_size[1], 0);
  EXPECT_NE(bounded.grid_choice.find("--size 33"), std::string::npos) << bounded.grid_choice;
  opt.auto_grid_max_bytes = 6.0 * 33 * 33 * 3 * sizeof(GeometryImage::value_type);
  const Prepared p = prepare(m, opt);
  ASSERT_GT(p.probe_l2_size[1], 0);
  EXPECT_EQ(p.probe_l2_size[0], within.probe_l2_size[0]) << "the smaller grid's probe is the same";
  const int kept = p.probe_l2_size[1] < p.probe_l2_size[0] ? 33 : 17;
  EXPECT_EQ(p.param.n, kept);
  EXPECT_EQ(p.video.n, kept);
  PrepareOptions other;
  other.gim.n = kept == 33 ? 17 : 33;
  const Prepared q = prepare(m, other);
  auto l2 = [&](const Prepared& x) {
    const std::vector<Tri> tris = grid_triangles(x.video.n);
    double s = 0;
    for (size_t f = 0; f < m.frame_count(); ++f)
      s += surface_distance(TriMesh{m.positions[f], m.faces}, grid_mesh(x.video.frames[f], tris), 20000, 7).rms();
    return s;
  };
  EXPECT_LT(l2(p), l2(q)) << "the grid kept measures nearer on every frame, at another seed";
}

// A first frame with every vertex at one point gives the measures no scale: the choices are not
// made on NaN (the smaller grid and the map as set are kept, and said why), and the measures
// refuse it naming the input.
TEST(Prepare, AFirstFrameAtOnePointIsNotMeasured) {
  MeshAnimation m = synth::tube_mesh(32, 40, 4);
  for (Vec3& v : m.positions[0]) v = {0.5, 0.5, 0.5};
  PrepareOptions opt;
  opt.choose_size = opt.choose_stretch = true;
  opt.auto_grid = {17, 33};
  opt.auto_grid_floor_e4 = 0;
  const Prepared p = prepare(m, opt);
  EXPECT_EQ(p.param.n, 17);
  EXPECT_EQ(p.probe_l2_first, 0);
  EXPECT_EQ(p.probe_l2_size[0], 0);
  EXPECT_NE(p.grid_choice.find("all at one point"), std::string::npos) << p.grid_choice;
  try {
    measure_diagonal(m.positions[0], "collapsed");
    ADD_FAILURE() << "measured against a first frame with no extent";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("collapsed: the first frame's vertices are all at one point"), std::string::npos) << e.what();
  }
  EXPECT_NEAR(measure_diagonal(m.positions[1], "x"), bbox_diagonal(m.positions[1]), 0);
}

TEST(SharedData, CowheavyAndHorsePrepare) {
  const fs::path d = shared_data();
  if (d.empty()) GTEST_SKIP() << "../shared/data not present (a fresh clone has no shared data)";
  for (const char* seq : {"cowheavy", "horse-gallop"}) {
    std::vector<std::string> files = frame_files((d / seq).string());
    files.resize(8);  // a slice keeps the suite fast; `gv prepare` runs the whole sequence
    MeshAnimation m = load_frames(files, seq);
    validate(m);
    check_prepared(m, 129, 12);
  }
}

}  // namespace
}  // namespace gv
