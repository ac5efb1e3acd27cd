// gv host: decoded output: a whole stream through the model's stream decoder, frame digests, and
// decoded geometry videos as meshes (OBJ or PLY per frame, or one glTF 2.0 file with a morph
// target per frame or a mesh per frame).
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "host/decode.hpp"
#include "host/frame.hpp"
#include "host/io.hpp"
#include "host/mesh.hpp"
#include "host/metric.hpp"
#include "model/decoder.hpp"
#include "model/syntax.hpp"

namespace gv {

// MD5 of a frame's samples as int16 little-endian, x plane then y then z, row-major
// (bitstream.md §14): the digest of `gv decode --md5` and of the conformance vectors.
std::string frame_md5(const Frame& f);
std::string frame_md5(const DecodedFrame& f);
// MD5 of a frame's original vertices (§17) as int64 little-endian Q4 sample units, x y z per vertex.
std::string vertices_md5(const VertexFrame& v);
Frame to_frame(const DecodedFrame& f);

// A one-sequence stream decoded into memory (for tests and small tools; gv decode streams).
struct StreamFrames {
  SequenceHeader header{};
  std::map<uint32_t, Frame> frames;                   // by display index
  std::vector<std::pair<uint32_t, std::string>> md5;  // display index and frame_md5, decode order
  std::vector<StreamError> errors;
  StreamSummary summary;
};
// Decodes a stream held in memory at level of detail `lod` (with limits.kernels: the fast kernels
// unless it names the model's). Throws, naming
// `path`, if the first packet is not a valid sequence header, lod is out of range, or the stream
// holds more than one sequence.
StreamFrames decode_frames(const std::string& path, const std::vector<uint8_t>& data, int lod = 0,
                           Progress* progress = nullptr, const DecodeLimits& limits = {});

// Decoded frames in coordinates (bitstream.md §4.3), in display order.
struct DecodedVideo {
  // Frames of the original-connectivity layer (§17): each FloatImage's planes hold the original
  // vertices (n = 0) and `faces` their triangles; empty for geometry images.
  std::vector<std::array<uint32_t, 3>> faces;
  int n = 0;
  double fps = 30;
  std::vector<uint32_t> display;
  std::vector<FloatImage> frames;
};

FloatImage dequantize(const Frame& f, const SequenceHeader& h);
// The original vertices of a frame of the original-connectivity layer, in coordinates (§17.3).
std::vector<Vec3> vertex_coordinates(const VertexFrame& v, const SequenceHeader& h);
// The original mesh of such a frame as a mesh file's bytes, by extension (.obj, .ply).
std::vector<uint8_t> original_mesh_file(const std::vector<Vec3>& v, const MeshHeader& h, const std::string& ext, uint64_t number);
FloatImage dequantize(const DecodedFrame& f, const SequenceHeader& h);

// A stream decoded and measured against the original frames it shows (gv eval, libgv's evaluate):
// per display index the thesis' L2 shape distance and the Hausdorff distance, x 1e-4 of the
// diagonal of original[0]'s bounding box, `samples` points per direction. Measured on the
// original mesh where the stream has the original-connectivity layer (§17), with the vertex RMS
// where the original has as many vertices; else on the geometry image as a grid mesh.
struct StreamMeasure {
  std::map<uint32_t, std::pair<double, double>> rows;  // display: L2, Hausdorff
  std::map<uint32_t, double> vertex_rms;                // display: vertex RMS, the layer's frames
  bool layer = false;                                   // measured on the original mesh
  DecodeReport report;
};
// `decode` runs decode_file or decode_bytes into the consumer it is given. A second sequence, or
// a display index past the original's frames, throws naming `name` (the stream) and `original_name`.
StreamMeasure measure_stream(const std::vector<TriMesh>& original, int samples, const std::string& name,
                             const std::string& original_name, const std::function<DecodeReport(FrameConsumer&)>& decode);
// The decoded frames of `s` in coordinates, display order; `lod` as they were decoded.
DecodedVideo coordinates(const StreamFrames& s, int lod);

// One frame as a mesh file's bytes, by extension (.obj, .ply): the regular grid triangulation
// of §14 with texture coordinates at the grid position; `number` goes into its comment line.
std::vector<uint8_t> mesh_file(const FloatImage& f, const std::string& ext, uint64_t number);
// How decoded frames become glTF (docs/formats.md).
struct GltfExport {
  bool morph = true;     // the first frame as the base mesh, every frame a morph target animated with
                         // STEP weights; false: one mesh node per frame shown in turn (STEP scale)
  bool weld = false;     // border samples equal in every frame (the cut's copies) become one vertex,
                         // and the triangles that then repeat a vertex are dropped
  bool normals = false;  // area-weighted unit vertex normals of every frame (NORMAL, in each target)
};
// Writes one .glb, or one .gltf with its buffer in gltf_bin_name(path) beside it. Frame k is shown
// from time display[k] / fps (a missing frame holds the one before it) and the clip ends at
// (last display index + 1) / fps. No texture coordinates: a geometry image's grid position is
// not one per welded vertex, and no material would use them. With `staged`, both files are staged
// there and appear on its commit; otherwise each is written atomically in place.
void write_gltf(const DecodedVideo& v, const std::string& path, const GltfExport& o = {}, StagedFiles* staged = nullptr);
// "DIR/anim.gltf" -> "DIR/anim.bin"; empty for a .glb.
std::string gltf_bin_name(const std::string& path);

}  // namespace gv
