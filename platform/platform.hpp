// gv platform model: a transaction-level model (SystemC TLM-2.0, loosely timed) of a device that
// plays gv streams, to estimate its frame rate before anyone builds it. It runs the real
// firmware (firmware/device.hpp, natively) on a real stream and produces the decoded frames,
// whose MD5s are the model's; time comes from annotated delays:
//
//   host --link--> MCU (firmware) --register bus--> decoder core
//                   \-------- shared memory --------/
//
//   - the link: USB full speed (64-byte bulk packets, 19 per 1 ms frame) or high speed (512-byte
//     packets, 13 per 125 us microframe), or SPI at a clock over 1 or 4 data lines; the stream
//     goes out and the replies come back over it;
//   - the MCU: the firmware's instructions per frame by a cost model measured on RV32 under QEMU
//     (mcu_cost.cpp), at a clock and cycles per instruction;
//   - the shared memory as the MCU reaches it (bytes/s: the coefficient planes and tables it
//     writes before each START, the frame it reads for the MD5);
//   - the decoder core: the software core (firmware/soft_core.hpp) decodes the frame, and the
//     timed model of the core (firmware/core_timing.hpp) gives its clocks for the configuration;
//     or (Device::rtl) the verilated fast core decodes it, cycle-accurate (rtl/sim/core_sim.hpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace gv::platform {

enum class Link { kUsbFull, kUsbHigh, kSpi };

struct Device {
  std::string name = "custom";
  Link link = Link::kUsbFull;
  double spi_mhz = 6;       // Link::kSpi: SCK
  int spi_lanes = 4;        // and data lines (1 or 4)
  double mcu_mhz = 133;     // the MCU's clock
  double mcu_cpi = 1.0;     // its clocks per instruction
  bool md5 = true;          // the firmware digests every frame it reports
  double mem_mbps = 3.0;    // the MCU's path to the shared memory, MB/s (SPI x4 at 6 MHz: 3)
  double core_mhz = 24;     // the decoder core's clock
  bool low_area = true;     // its configuration: the low-area core (UP5K) or the fast one
  bool rtl = false;         // the verilated fast core, cycle-accurate, instead of the timed model
  int lod = 0;              // level of detail decoded
};

// The devices `gv estimate --device` names: "up5k" (the 65x65 low-area core on an iCE40 UP5K at
// 24 MHz, its SPRAM reached over SPI x4, an RP2040-class MCU at 133 MHz, USB full speed) and
// "ext257" (the fast core at 100 MHz beside a 64-bit external memory the MCU maps directly,
// a 400 MHz MCU, USB high speed). Throws std::invalid_argument for another name.
Device preset(const std::string& name);
const char* link_name(Link l);

// One frame as the device decoded it. Times in seconds of simulated time.
struct FrameTime {
  uint32_t index = 0, display = 0;
  char type = '?';
  std::string md5;
  uint64_t core_clocks = 0, mcu_instructions = 0;
  double start = 0;  // the firmware began the frame (its packet in the buffer)
  double done = 0;   // its FRAME reply reached the host
  double mcu = 0, memory = 0, core = 0;  // time in each stage
};

struct Result {
  std::vector<FrameTime> frames;
  std::vector<std::string> errors;  // ERROR replies: "offset status"
  bool ended = false;                // the END reply came
  double seconds = 0;                // first byte sent to END received
  // Busy time of each stage over the run.
  double link = 0, mcu = 0, memory = 0, core = 0, setup = 0;
  uint64_t bytes_out = 0, bytes_in = 0;
};

// What a user asks of a run: the steady frame rate (between the first and the last FRAME reply,
// so the sequence set-up and the pipeline's fill are left out), the mean latency of a frame
// (from the firmware starting it to its FRAME reply at the host), each stage's time per frame,
// and the stage that bounds the rate: the link when it is slower than the device's serial chain
// (MCU, memory transfers, core), else the largest link of that chain.
struct Estimate {
  size_t frames = 0;
  double fps = 0, latency = 0;
  double link = 0, mcu = 0, memory = 0, core = 0;  // seconds per frame
  double setup = 0;                                // the sequence set-up, seconds
  std::string bound;
};
Estimate summarize(const Result& r);

// Simulates each (stream, device) on its own device, all in one SystemC simulation. SystemC
// elaborates once per process: call this once (a second call throws std::logic_error).
std::vector<Result> simulate(const std::vector<std::pair<std::vector<uint8_t>, Device>>& jobs);

}  // namespace gv::platform
