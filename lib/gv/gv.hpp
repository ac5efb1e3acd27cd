// libgv: decode and encode geometry videos (.gv, docs/bitstream.md) from C++.
//
//   #include <gv/gv.hpp>
//   gv::Reader r = gv::Reader::open("anim.gv");      // or from_bytes(...); "-" is standard input
//   for (gv::VideoFrame f; r.next(f);)                  // decode order; f.display is its place
//     use(f.display, f.positions());                  // n*n vertices, x y z each
//
// Decoding is the reference model's, bit for bit (the samples are what every gv decoder must
// produce); a corrupt packet is recovered from at the next I-frame and reported in damage().
// Everything that fails throws gv::Error, whose message names the file and the element at fault.
// This header is the whole public interface: it includes nothing of gv's internals.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

// What libgv exports (everything else in the library is hidden).
#define GV_API __attribute__((visibility("default")))

namespace gv {

// The library's version ("MAJOR.MINOR.PATCH") and the bitstream version it reads and writes.
GV_API const char* version();
GV_API int bitstream_version();

class GV_API Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What a stream may ask of the decoder (docs/formats.md, "Decoding limits"): a sequence header
// past a limit is refused before anything is allocated for it.
struct Limits {
  int max_grid = 1025;
  int max_patches = 16;
  int max_overlap = 256;
  uint64_t max_setup = uint64_t{1} << 24;
  uint32_t max_frames = 1000000;
  uint64_t max_samples = uint64_t{1} << 34;
  size_t max_packet = size_t{64} << 20;
};

// A sequence header of the stream (docs/bitstream.md §4).
struct Sequence {
  uint32_t index = 0;   // 0-based among the stream's sequences
  size_t offset = 0;    // byte offset of its header packet
  int grid = 0;         // N: samples a side at full resolution
  int decoded_grid = 0; // samples a side at the level of detail decoded
  int levels = 0;       // wavelet levels; a level of detail is 0..levels
  std::string filter;   // legall53, dd97, dd137
  int bit_depth = 0;
  int patch_grid = 0;
  int overlap = 0;
  uint32_t frame_count = 0;
  int fps_num = 0, fps_den = 1;
  // Dequantization (§4.3): coordinate = (origin + sample * step) * 2^-exponent, per channel.
  std::array<int32_t, 3> origin{};
  std::array<int32_t, 3> step{};
  int exponent = 0;
};

// One decoded frame.
struct GV_API VideoFrame {
  uint32_t sequence = 0;         // which sequence it belongs to
  uint32_t display = 0;          // its position in display order
  char type = 'I';               // 'I', 'P' or 'B'
  int n = 0;                     // samples a side
  std::vector<int16_t> samples;  // the x, y and z planes, n*n each, row-major (§14)
  std::array<double, 3> scale{}, origin{};  // coordinate = origin + sample * scale, per channel

  // The n*n vertices as x, y, z triples (the sample at row r, column c is vertex r*n + c).
  std::vector<float> positions() const;
  // MD5 of the samples as int16 little-endian, x then y then z (gv decode --md5, §14).
  std::string md5() const;
};

// A corrupt packet, a frame that could not be decoded, or one skipped until the next I-frame.
struct Damage {
  size_t offset = 0;     // byte offset of the packet
  bool skipped = false;  // skipped while waiting for an I-frame
  std::string message;   // what went wrong
};

// A stream decoded frame by frame, reading the file in chunks: memory holds the reference
// frames and the frame returned, whatever the stream's length.
class GV_API Reader {
 public:
  // Opens `path` ("-": standard input) and checks its first packet. `lod` decodes at reduced
  // level of detail: (N-1)/2^lod + 1 samples a side.
  static Reader open(const std::string& path, int lod = 0, const Limits& limits = {});
  // The same over bytes in memory, `name` in messages.
  static Reader from_bytes(std::vector<uint8_t> bytes, int lod = 0, const Limits& limits = {},
                           const std::string& name = "<memory>");
  Reader(Reader&&) noexcept;
  Reader& operator=(Reader&&) noexcept;
  ~Reader();

  // The next decoded frame, in decode order; false at the end of the stream.
  bool next(VideoFrame& frame);
  // The sequences whose header has been read so far.
  const std::vector<Sequence>& sequences() const;
  // The damage recovered from so far.
  const std::vector<Damage>& damage() const;
  // Display indices of sequence `s` not decoded (up to its frame_count); final once next() has
  // returned false.
  std::vector<uint32_t> missing(uint32_t s) const;
  // Bytes read so far.
  size_t bytes() const;

 private:
  struct Impl;
  explicit Reader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The frames of a one-sequence stream in display order (a convenience over Reader). Throws if
// the stream is damaged or holds several sequences.
GV_API std::vector<VideoFrame> decode(const std::string& path, int lod = 0, const Limits& limits = {});

// A triangle-mesh animation: one connectivity, positions per frame.
struct Animation {
  std::vector<std::array<int, 3>> faces;                   // vertex indices, 0-based
  std::vector<std::vector<std::array<double, 3>>> frames;  // frames[f][v]: vertex v in frame f
};

// Reads a mesh animation as gv prepare does: a folder of .obj/.ply frames (natural order), one
// file, a comma-separated list, a quoted glob, or a glTF 2.0 animation (.gltf/.glb, sampled at
// 30 frames/s). Unused vertices are dropped.
GV_API Animation read_animation(const std::string& input);

// The defaults are gv encode's.
struct EncodeOptions {
  int size = 0;            // geometry-image side N = c*2^L + 1; 0: chosen as gv prepare --size auto (257 or 513)
  double bpv = 4;          // bits per original vertex per frame, averaged over a GOP
  double quality = 0;      // > 0: constant quality instead, an RMS sample error in quantization steps
  bool lossless = false;   // every coefficient bit plane
  int gop = 250;           // most frames from one I-frame to the next
  int bframes = 1;         // B-frames between reference frames, 0..16
  double pbits = 0;        // a P-frame's share of the bits (an I-frame's being 1); 0: the one of 0.2, 0.25 and 0.3
                           // that leaves the least sample error, as gv encode --pbits auto
  double bbits = 0.06;     // a B-frame's share
  bool repeats = true;     // a frame equal to an earlier one of its GOP up to rounding coded as a copy of it
  // slope: each P- and B-frame cut at one steered rate-distortion slope where that lands within 1%
  // of the rate with less sample error (gv encode --allocate slope); shares: every frame at its share
  std::string allocate = "slope";
  int patches = 4;         // patch grid of the affine prediction
  std::string predict = "auto";  // auto (chosen per frame), identity, global, local
  std::string filter = "dd137";  // legall53, dd97, dd137
  std::string stretch = "auto";  // the stretch minimized over the first frame, all frames, or auto (both, nearer kept)
};

// Prepares the animation (global cut, parametrization, geometry images, stitch table) and
// encodes it closed loop: gv encode. Returns the .gv stream.
GV_API std::vector<uint8_t> encode(const Animation& a, const EncodeOptions& options = {});

// The thesis' L2 shape distance and the Hausdorff distance of one frame (x 1e-4 of the
// bounding-box diagonal of the original's first frame, as gv eval).
struct Distance {
  uint32_t display = 0;
  double l2_e4 = 0, hausdorff_e4 = 0;
};
struct Evaluation {
  std::vector<Distance> frames;  // display order
  double mean_l2_e4 = 0, mean_hausdorff_e4 = 0;
  double bpvf = 0;  // bits per original vertex per frame, every byte of the stream counted
  bool original_connectivity = false;  // measured on the stream's original mesh (its layer), not the grid
};
// Decodes `stream` and measures it against `original`, whose frames its display indices are:
// gv eval (the original mesh where the stream carries it, else the geometry images). `samples`
// surface points per direction.
GV_API Evaluation evaluate(const Animation& original, const std::vector<uint8_t>& stream, int samples = 40000);

}  // namespace gv
