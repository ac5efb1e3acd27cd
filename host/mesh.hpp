// gv host: triangle-mesh animations (one connectivity, per-frame positions), their input from
// OBJ and PLY sequences, and validation (issue "From mesh animations to geometry images").
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace gv {

using Vec3 = std::array<double, 3>;
using Tri = std::array<int, 3>;

// A mesh animation: every frame has the same faces; positions[f][v] is vertex v in frame f.
struct MeshAnimation {
  std::string name;
  std::vector<Tri> faces;
  std::vector<std::vector<Vec3>> positions;
  std::vector<std::string> frame_files;  // where each frame came from (for messages)
  std::vector<std::string> notes;        // repairs made on input (triangulation, dropped vertices)
  size_t vertex_count() const { return positions.empty() ? 0 : positions[0].size(); }
  size_t frame_count() const { return positions.size(); }
};

// One frame from a file, as read (polygons already fan-triangulated).
struct MeshFrame {
  std::vector<Vec3> vertices;
  std::vector<Tri> faces;
  size_t polygons_split = 0;  // faces with more than three corners
};

MeshFrame read_obj(const std::string& path);
MeshFrame read_ply(const std::string& path);
MeshFrame read_mesh(const std::string& path);  // by extension: .obj, .ply

// Expands an input argument into frame files: a folder (its .obj/.ply files in natural numeric
// order: 2.obj before 10.obj), a glob such as 'frames/f*.obj' (natural order), a single file, or a
// comma-separated list of files.
std::vector<std::string> frame_files(const std::string& input);

// Reads every frame, checks that they share connectivity, drops unused vertices (with a note).
// Throws std::runtime_error naming the file and the element on bad input.
MeshAnimation load_animation(const std::string& input);
MeshAnimation load_frames(const std::vector<std::string>& files, const std::string& name);

// Drops the vertices no face uses, renumbering the faces (with a note).
void drop_unused_vertices(MeshAnimation& a);
// Drops the triangles without surface that welding coincident vertices leaves: those repeating a
// vertex, and coincident pairs of opposite orientation (a fold, as where a geometry image's
// border turns back at a corner). Returns how many were dropped.
size_t drop_folds(std::vector<Tri>& faces);

// Validation of one connectivity with positions: non-manifold edges and vertices, degenerate
// faces, NaN/Inf coordinates, several connected components. Throws with the element named.
void validate(const MeshAnimation& m);

// Natural order "2" < "10" < "a2" < "a10".
bool natural_less(const std::string& a, const std::string& b);

}  // namespace gv
