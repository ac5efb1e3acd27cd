// gv platform model: the firmware's instructions, measured on RV32IMAC under QEMU and fitted
// (scripts/mcu_cost.sh): per frame from its packet's bytes and the grid, per frame digested
// (MD5), per sequence header (the weights and the member list).
#pragma once

#include <cstdint>

namespace gv::platform {

// A frame of type 'I', 'P' or 'B', m x m, whose packet is `bytes` long: the firmware's framing,
// CRC, parsing, side information, entropy decoding, table set-up and core driving. Over the 128
// frames scripts/mcu_cost.sh measures (17x17 to 257x257, 1 to 16 bits per vertex) the fit is
// 3.5% off on average, 17.6% at worst (the 33x33 vectors).
uint64_t firmware_instructions(char type, uint32_t m, uint32_t bytes);
// The MD5 of an m x m frame the FRAME reply carries.
uint64_t md5_instructions(uint32_t m);
// A sequence header: the weights and the member list derived for an m x m grid (docs/firmware.md:
// 27.5, 111.7 and 448.6 M instructions at 65, 129 and 257).
uint64_t setup_instructions(uint32_t m);

}  // namespace gv::platform
