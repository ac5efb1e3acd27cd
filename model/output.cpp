// gv reference model: the grid triangulation of docs/bitstream.md §14.
#include "output.hpp"

namespace gv {

void grid_triangles(int n, uint32_t* out) {
  for (int r = 0; r + 1 < n; ++r)
    for (int c = 0; c + 1 < n; ++c) {
      const uint32_t a = static_cast<uint32_t>(r * n + c), b = a + 1, d = a + static_cast<uint32_t>(n), e = d + 1;
      const bool flip = (r == 0 && c == n - 2) || (r == n - 2 && c == 0);
      const uint32_t t[6] = {a, e, b, a, d, e}, u[6] = {a, d, b, b, d, e};
      for (int k = 0; k < 6; ++k) *out++ = flip ? u[k] : t[k];
    }
}

}  // namespace gv
