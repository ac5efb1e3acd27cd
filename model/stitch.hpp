// gv reference model, kernel `stitch`: closes the cut after lossy decoding by replacing every
// stitch group (a cut-node group or a complementary pair) with its rounded average
// (thesis section 6.1.2; docs/bitstream.md §9).
#pragma once

#include "common.hpp"
#include "syntax.hpp"

namespace gv {

// The stitch sideband expanded to sample offsets: group g has members member[start[g] ..
// start[g+1]) in a row-major grid.
struct StitchPlan {
  uint32_t groups = 0;
  const uint32_t* start = nullptr;
  const uint32_t* member = nullptr;
};

// Words needed for `start` and for `member`: at most one group and one member per perimeter
// position.
inline size_t stitch_plan_words(int n) { return static_cast<size_t>(perimeter(n)) + 1; }

// Expands the (already validated) sideband of `h` for level of detail `lod`: a position takes part
// only if it is a multiple of 2^lod, and a group takes part only if two or more members do (§9.1).
StitchPlan build_stitch_plan(const SequenceHeader& h, int lod, uint32_t* start, uint32_t* member);

// avg = floor((sum + floor(count/2)) / count) over each group, written to every member, per channel.
void stitch(Sample* const planes[kChannels], const StitchPlan& plan);

}  // namespace gv
