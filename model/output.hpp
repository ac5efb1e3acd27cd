// gv reference model: the output of decoding that every tool shares (docs/bitstream.md §14):
// the regular triangulation of the grid. Allocation-free: the caller provides the buffer.
#pragma once

#include <cstddef>
#include <cstdint>

namespace gv {

// Triangles of an n x n grid (n >= 2): 2 (n-1)^2.
inline constexpr size_t grid_triangle_count(int n) { return 2 * static_cast<size_t>(n - 1) * static_cast<size_t>(n - 1); }

// The triangles of §14, three vertex indices each (vertex (r, c) is r*n + c), row by row and
// quad by quad: quad (r, c)-(r+1, c+1) is split along that diagonal, except the top-right
// (r = 0, c = n-2) and bottom-left (r = n-2, c = 0) quads, split along the other so that no
// triangle has two edges on the border (thesis figure 6-4). out holds 3 grid_triangle_count(n).
void grid_triangles(int n, uint32_t* out);

}  // namespace gv
