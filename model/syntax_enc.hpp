// gv encoder half: writers for packets, headers and side information (docs/bitstream.md §3-§6).
#pragma once

#include <string>
#include <vector>

#include "entropy_enc.hpp"
#include "syntax.hpp"

namespace gv {

struct StitchTable {
  std::vector<std::vector<uint16_t>> groups;  // cut-node groups: perimeter positions
  std::vector<StitchRun> runs;                // complementary-pair runs
};

struct SequenceParams {
  int n = 257;
  int levels = 8;
  Filter filter = Filter::kDD137;
  int bit_depth = 16;
  std::vector<uint8_t> shifts;   // levels + 1 entries; empty: default_shifts(filter, levels)
  int32_t origin[kChannels] = {0, 0, 0};
  uint32_t step[kChannels] = {1, 1, 1};
  int exponent = 0;
  int fps_num = 30, fps_den = 1;
  uint32_t frame_count = 0;
  int patch_grid = 4;
  int overlap = 64;
  std::vector<uint16_t> weight_table;  // empty: default_weight_table(overlap)
  StitchTable stitch;
};

// Subband weight shifts: round(log2) of each subband's synthesis-basis norm relative to the
// finest HH band, so bit planes are coded in order of their contribution to sample error.
std::vector<uint8_t> default_shifts(Filter f, int levels);
// The thesis' error-function decay (Table 6.2): weight about 0.1 at 70% of the overlap.
std::vector<uint16_t> default_weight_table(int overlap);

std::vector<uint8_t> write_sequence_payload(const SequenceParams& p);

struct FrameParams {
  FrameType type = FrameType::kI;
  uint32_t display = 0;
  uint32_t ref[2] = {0, 0};
  TransformMode tmode[2] = {TransformMode::kIdentity, TransformMode::kIdentity};
  BlendMode bmode = BlendMode::kGlobal;
  // Q16 linear part (2^-16 of 32768 samples is half a step), quarter-sample translations.
  int affine_frac = 16, translation_frac = 2, blend_frac = 12, gamma_frac = 2;
  std::vector<int32_t> affine[2];  // transform_count x 12 each
  std::vector<int32_t> blend;      // blend_count x 9
  EncodedChannel channel[kChannels];
  uint32_t cut[kChannels] = {UINT32_MAX, UINT32_MAX, UINT32_MAX};  // payload bytes to keep
};

std::vector<uint8_t> write_side(const FrameParams& f);
std::vector<uint8_t> write_frame_payload(const FrameParams& f);

// Appends sync, type, length, payload and CRC-32.
void append_packet(std::vector<uint8_t>& out, PacketType type, const std::vector<uint8_t>& payload);

// Appends the index packet for `entries` and the footer that points at it.
void append_index(std::vector<uint8_t>& out, const std::vector<IndexEntry>& entries);

}  // namespace gv
