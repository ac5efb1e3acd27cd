// gv platform model: the firmware's cost model (mcu_cost.hpp). The coefficients are
// scripts/mcu_cost.sh's fit (2026-12-18, 128 frames):
//   instructions = 7209 + 964.43 bytes + 93.424 m^2 + 1.858 m^2 [P, B] - 5656 [I] + 98.272 bytes [I]
//   MD5: 265.6 .. 279.9 instructions per sample, median 266.5
#include "platform/mcu_cost.hpp"

#include <cmath>

namespace gv::platform {

uint64_t firmware_instructions(char type, uint32_t m, uint32_t bytes) {
  const double a = static_cast<double>(m) * m, b = bytes;
  const bool intra = type == 'I';
  const double v = 7209 + 964.43 * b + 93.424 * a + (intra ? -5656 + 98.272 * b : 1.858 * a);
  return v <= 0 ? 0 : static_cast<uint64_t>(std::llround(v));
}

uint64_t md5_instructions(uint32_t m) { return static_cast<uint64_t>(std::llround(266.5 * m * m)); }

// 27497450 / 65^2 = 6509, 111688347 / 129^2 = 6712, 448578376 / 257^2 = 6792 per sample.
uint64_t setup_instructions(uint32_t m) { return static_cast<uint64_t>(std::llround(6700.0 * m * m)); }

}  // namespace gv::platform
