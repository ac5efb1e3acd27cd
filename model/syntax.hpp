// gv reference model: packets, the sequence header, the stitch sideband and frame headers
// (docs/bitstream.md §3, §4, §6). Parsers validate every field and never read out of bounds.
#pragma once

#include "common.hpp"

namespace gv {

inline constexpr uint8_t kSync[4] = {'G', 'V', 'P', 'K'};
inline constexpr size_t kPacketHeaderBytes = 10;  // sync(4) type(1) reserved(1) length(4)
inline constexpr size_t kPacketOverhead = kPacketHeaderBytes + 4;  // + crc32
inline constexpr uint8_t kFooterMagic[4] = {'G', 'V', 'I', 'X'};
inline constexpr size_t kFooterBytes = 12;  // u64 index offset + magic
inline constexpr uint8_t kVersion = 1;
inline constexpr int kMaxOverlap = 256;

// kMesh and kVertices carry the optional original-connectivity layer (§17); a decoder of geometry
// images passes them over.
enum class PacketType : uint8_t { kSequence = 1, kFrame = 2, kIndex = 3, kMesh = 4, kVertices = 5 };

struct Packet {
  PacketType type;
  const uint8_t* payload;
  uint32_t payload_len;
  size_t total_len;  // bytes from sync through crc
};

// Parses the packet at data[0, len): sync, type, length, CRC. Returns kTruncated if the packet
// does not fit, kBadSync, kBadPacketType, kBadPayloadLength or kBadCrc.
Status parse_packet(const uint8_t* data, size_t len, Packet* out);

struct StitchRun {
  uint16_t a, b;     // perimeter positions of the first pair
  uint16_t length;   // pairs in the run (>= 1)
  uint8_t dir;       // 0: pair i is (a+i, b-i); 1: pair i is (a+i, b+i)
};

struct SequenceHeader {
  uint8_t version;
  uint16_t n;            // grid side N = c*2^L + 1
  uint8_t levels;        // L
  Filter filter;
  uint8_t bit_depth;     // B
  uint8_t shifts[kMaxLevels + 1];  // shifts[l-1]: details of level l; shifts[L]: LL band
  int32_t origin[kChannels];       // coordinate = (origin + sample * step) * 2^-exponent
  uint32_t step[kChannels];
  uint8_t exponent;
  uint16_t fps_num, fps_den;
  uint32_t frame_count;  // informative
  uint8_t patch_grid;    // P: P x P patches
  uint16_t overlap;      // O, samples
  uint16_t weight_table[kMaxOverlap];  // raw weight at distance d = 1..O is weight_table[d-1]
  // Stitch sideband, validated, kept as a view into the packet payload (§4.6).
  uint16_t group_count;
  uint16_t run_count;
  const uint8_t* stitch_groups;  // group_count x {u8 count, count x u16 position}
  const uint8_t* stitch_runs;    // run_count x {u16 a, u16 b, u16 length, u8 dir}
};

inline int perimeter(int n) { return 4 * (n - 1); }
// Row and column of perimeter position q (clockwise from (0,0), §4.6).
void perimeter_rc(int n, int q, int* row, int* col);

Status parse_sequence_header(const uint8_t* payload, size_t len, SequenceHeader* out);
uint16_t stitch_group_size(const SequenceHeader& h, int g, const uint8_t** positions);
StitchRun stitch_run(const SequenceHeader& h, int r);

struct FrameHeader {
  FrameType type;
  uint32_t display;
  uint32_t ref[2];              // display indices of the references (P: ref[0]; B: both)
  TransformMode tmode[2];
  BlendMode bmode;
  uint8_t affine_frac;          // F: linear coefficients are Q(F)
  uint8_t translation_frac;     // Ft: translation in sample units, Q(Ft)
  uint8_t blend_frac;           // Fb: alpha, beta are Q(Fb)
  uint8_t gamma_frac;           // Fg: gamma in sample units, Q(Fg)
  const uint8_t* side;          // Exp-Golomb coded coefficients
  uint32_t side_len;
  uint8_t top_plane[kChannels];
  const uint8_t* payload[kChannels];
  uint32_t payload_len[kChannels];
};

Status parse_frame_header(const uint8_t* payload, size_t len, FrameHeader* out);

inline int patch_count(const SequenceHeader& h) { return h.patch_grid * h.patch_grid; }
inline int transform_count(const SequenceHeader& h, TransformMode m) {
  return m == TransformMode::kIdentity ? 0 : (m == TransformMode::kGlobal ? 1 : patch_count(h));
}
inline int blend_count(const SequenceHeader& h, BlendMode m) {
  return m == BlendMode::kGlobal ? 1 : patch_count(h);
}

inline constexpr int kAffineCoefs = 12;  // row-major 3x4: a00 a01 a02 t0 a10 ... t2
inline constexpr int kBlendCoefs = 9;    // per channel c: alpha_c beta_c gamma_c

// The patch whose coefficients predict patch p's (§6.3): the left neighbour, else the upper one,
// else none (-1) for the first patch.
inline int neighbour_patch(int p, int grid) {
  if (p % grid > 0) return p - 1;
  if (p >= grid) return p - grid;
  return -1;
}

// Decodes the side information: transforms for each used reference into affine[r]
// (transform_count x 12) and, for B frames, blend (blend_count x 9). Checks every range (§6.3).
Status parse_side(const SequenceHeader& h, const FrameHeader& f, int32_t* affine0,
                  int32_t* affine1, int32_t* blend);

struct IndexEntry {
  uint32_t display;
  FrameType type;
  uint64_t offset;  // byte offset of the frame packet in the stream
};
// Index packet payload: u32 count, then count x {u32 display, u8 type, u64 offset}.
Status parse_index_count(const uint8_t* payload, size_t len, uint32_t* count);
Status parse_index_entry(const uint8_t* payload, size_t len, uint32_t i, IndexEntry* out);

}  // namespace gv
