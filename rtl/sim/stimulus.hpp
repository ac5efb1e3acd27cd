// Streams no encoder makes, for the co-simulations: they reach the datapaths that encoded
// content leaves alone. Every coefficient is random within the idwt datapath range (§5.3) or
// a fraction of it, so the lifting steps clamp, the reconstruction saturates at both bounds,
// affine and blend outputs saturate, and stitch averages extreme values; the affine and blend
// coefficients are random within the ranges the syntax allows (§6).
#pragma once

#include <cstdint>
#include <vector>

#include "model/common.hpp"

namespace gv::sim {

// A valid stream of I, P and B frames (local and global transforms, local and global blends,
// an identity predictor) on an n x n torus (n = c * 2^3 + 1, 3 levels, 2 x 2 patches, a stitch
// table with a corner group and two folded edges), from the seed alone.
std::vector<uint8_t> stress_stream(int n, Filter filter, uint32_t seed);

}  // namespace gv::sim
