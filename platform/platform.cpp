// gv platform model (platform.hpp): the host, the MCU with the firmware, the shared memory and
// the decoder core as SystemC modules talking TLM-2.0 (blocking transport, loosely timed).
#include "platform/platform.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/simple_target_socket.h>

#include "firmware/core_regs.hpp"
#include "firmware/core_timing.hpp"
#include "firmware/device.hpp"
#include "firmware/soft_core.hpp"
#include "host/usb.hpp"
#include "model/syntax.hpp"
#include "platform/mcu_cost.hpp"
#ifdef GV_PLATFORM_RTL
#include "rtl/sim/core_sim.hpp"
#endif

namespace gv::platform {

namespace {

using sc_core::sc_event;
using sc_core::sc_module;
using sc_core::sc_module_name;
using sc_core::sc_time;
using sc_core::SC_SEC;
using tlm::tlm_generic_payload;

sc_time seconds(double s) { return sc_time(s, SC_SEC); }
double now() { return sc_core::sc_time_stamp().to_seconds(); }

// The link's addresses on the MCU's link socket: bulk OUT, bulk IN (data[0..1] = the packet's
// length, 0xFFFF none, then the packet), a vendor control request (data = the Setup).
constexpr uint64_t kBulkOut = 0, kBulkIn = 1, kControl = 2;
constexpr int kLowAreaMaxGrid = 65;

uint16_t max_packet(const Device& d) { return d.link == Link::kUsbHigh ? 512 : 64; }

// Time on the link for one packet of n bytes.
double packet_seconds(const Device& d, size_t n) {
  switch (d.link) {
    case Link::kUsbFull: return 1e-3 / 19;    // 19 bulk packets in a 1 ms frame
    case Link::kUsbHigh: return 125e-6 / 13;  // 13 in a 125 us microframe
    case Link::kSpi: break;
  }
  // A command byte, a 24-bit address, then the bytes, spi_lanes bits a clock.
  return static_cast<double>(4 + n) * 8 / (d.spi_mhz * 1e6 * std::max(1, d.spi_lanes));
}

// The shared memory: the buffer the firmware and the core share (a TLM target with DMI), timed
// for the MCU's path to it.
struct Memory : sc_module {
  tlm_utils::simple_target_socket<Memory> socket{"socket"};
  uint8_t* bytes;
  size_t len;
  double rate;  // bytes/s
  double busy = 0;  // seconds of transfers over the MCU's path

  Memory(sc_module_name name, uint8_t* data, size_t size, double mbps) : sc_module(name), bytes(data), len(size), rate(mbps * 1e6) {
    socket.register_b_transport(this, &Memory::b_transport);
    socket.register_get_direct_mem_ptr(this, &Memory::get_direct_mem_ptr);
  }
  uint8_t* data() { return bytes; }
  size_t size() const { return len; }
  // Reads and writes copy; TLM_IGNORE_COMMAND is a transfer the firmware already made through
  // its direct pointer, timed only. Each costs its bytes at the path's rate.
  void b_transport(tlm_generic_payload& gp, sc_time& delay) {
    const uint64_t at = gp.get_address();
    const size_t n = gp.get_data_length();
    const bool copies = gp.is_read() || gp.is_write();
    if (copies && (at > size() || n > size() - at)) {
      gp.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
      return;
    }
    if (gp.is_read()) std::memcpy(gp.get_data_ptr(), data() + at, n);
    if (gp.is_write()) std::memcpy(data() + at, gp.get_data_ptr(), n);
    const double t = static_cast<double>(n) / rate;
    busy += t;
    delay += seconds(t);
    gp.set_response_status(tlm::TLM_OK_RESPONSE);
  }
  bool get_direct_mem_ptr(tlm_generic_payload&, tlm::tlm_dmi& dmi) {
    dmi.set_dmi_ptr(data());
    dmi.set_start_address(0);
    dmi.set_end_address(size() - 1);
    dmi.allow_read_write();
    dmi.set_read_latency(seconds(1.0 / rate));
    dmi.set_write_latency(seconds(1.0 / rate));
    return true;
  }
};

// What decodes a START's frame, and the core's clocks for it.
struct CoreBackend {
  virtual ~CoreBackend() = default;
  virtual void write(uint32_t reg, uint32_t v) = 0;  // a START decodes the frame before returning
  virtual uint32_t read(uint32_t reg) = 0;
  virtual uint64_t clocks() = 0;  // of the last START
};

// The software core over the shared memory, timed by the core's calibrated model.
struct TimedCore : CoreBackend {
  std::vector<Coef> tmp;
  fw::SoftCore soft;
  TimedCore(uint8_t* mem, size_t len, int max_grid, const fw::CoreCosts* costs)
      : tmp(static_cast<size_t>(max_grid) * max_grid), soft(mem, len, tmp.data(), tmp.size()) {
    soft.set_timing(costs);
  }
  void write(uint32_t reg, uint32_t v) override { soft.write(reg, v); }
  uint32_t read(uint32_t reg) override { return soft.read(reg); }
  uint64_t clocks() override { return soft.read(fw::kCycles); }
};

#ifdef GV_PLATFORM_RTL
// The verilated fast core (rtl/sim/core_sim.hpp) over its memory model: a START runs it to the
// end, and its clocks are the clocks it took.
struct RtlCore : CoreBackend {
  sim::CoreSim& core;
  uint64_t last = 0;
  explicit RtlCore(sim::CoreSim& c) : core(c) {}
  void write(uint32_t reg, uint32_t v) override {
    const uint64_t c0 = core.cycles();
    core.write_reg(reg, v);
    if (reg == fw::kCtrl && fw::field::kCtrlStart.get(v)) {
      if (!core.wait_idle()) throw std::runtime_error("the verilated core: " + (core.fault().empty() ? std::string("a frame did not finish") : core.fault()));
      last = core.cycles() - c0;
    }
  }
  uint32_t read(uint32_t reg) override { return core.read_reg(reg); }
  uint64_t clocks() override { return last; }
};
#endif

// The decoder core's register port: the backend decodes a START's frame at once; the core is
// then BUSY for its clocks, and raises its interrupt when they have passed.
struct Core : sc_module {
  tlm_utils::simple_target_socket<Core> socket{"socket"};
  std::unique_ptr<CoreBackend> backend;
  double mhz;
  sc_time busy_until = sc_core::SC_ZERO_TIME;  // exact: the interrupt fires at this time
  double busy = 0;
  sc_event irq;
  uint64_t last_clocks = 0;

  Core(sc_module_name name, std::unique_ptr<CoreBackend> b, double core_mhz) : sc_module(name), backend(std::move(b)), mhz(core_mhz) {
    socket.register_b_transport(this, &Core::b_transport);
  }
  bool running() const { return sc_core::sc_time_stamp() < busy_until; }
  void b_transport(tlm_generic_payload& gp, sc_time& delay) {
    uint32_t v = 0;
    const uint32_t reg = static_cast<uint32_t>(gp.get_address());
    if (gp.get_data_length() != 4) {
      gp.set_response_status(tlm::TLM_BURST_ERROR_RESPONSE);
      return;
    }
    if (gp.is_write()) {
      std::memcpy(&v, gp.get_data_ptr(), 4);
      const bool start = reg == fw::kCtrl && fw::field::kCtrlStart.get(v);
      if (start && running()) {
        // The RTL refuses a START while BUSY (ERROR.BUSY); the firmware never sends one.
      } else {
        backend->write(reg, v);
        if (start) {
          last_clocks = backend->clocks();
          const double t = static_cast<double>(last_clocks) / (mhz * 1e6);
          const sc_time after = delay + seconds(t);
          busy_until = sc_core::sc_time_stamp() + after;
          busy += t;
          irq.notify(after);
        }
      }
    } else {
      v = backend->read(reg);
      if (reg == fw::kStatus && running()) v = static_cast<uint32_t>(fw::field::kStatusBusy.put(1));
      std::memcpy(gp.get_data_ptr(), &v, 4);
    }
    gp.set_response_status(tlm::TLM_OK_RESPONSE);
  }
};

// The stream's frame packets in order (their bytes on the link), for the firmware's cost model,
// and the longest packet (the firmware's stream buffer must hold it).
std::vector<uint32_t> frame_packet_bytes(const std::vector<uint8_t>& s, size_t* longest) {
  std::vector<uint32_t> out;
  size_t at = 0;
  *longest = 0;
  while (at + kPacketOverhead <= s.size()) {
    Packet p;
    if (parse_packet(s.data() + at, s.size() - at, &p) != Status::kOk) break;
    if (p.type == PacketType::kFrame) out.push_back(static_cast<uint32_t>(p.total_len));
    *longest = std::max(*longest, p.total_len);
    at += p.total_len;
  }
  return out;
}

// The MCU: the firmware's device program (firmware/device.hpp) over a bus whose registers are
// the core's socket and whose memory is the shared memory's direct pointer. Time: the cost
// model's instructions, the memory transfers, the core's BUSY.
struct Mcu : sc_module {
  tlm_utils::simple_target_socket<Mcu> link{"link"};
  tlm_utils::simple_initiator_socket<Mcu> regs{"regs"};
  tlm_utils::simple_initiator_socket<Mcu> mem{"mem"};
  const Device dev_cfg;
  Core& core;
  std::vector<uint8_t> rx, tx;
  std::unique_ptr<fw::Device> dev;
  std::vector<uint32_t> packet_bytes;
  uint32_t reg_shadow[fw::kNumRegs] = {};
  size_t starts = 0;
  sc_event data_in, space, replies;
  std::vector<FrameTime> frames;
  double busy = 0, setup_busy = 0;
  uint32_t side;  // the decoded grid side, for the sequence set-up's cost
  bool finishing = false;  // the time of the work poll() did (set-up, MD5) is being spent

  SC_HAS_PROCESS(Mcu);
  Mcu(sc_module_name name, const Device& d, Core& c, Memory& m, std::vector<uint32_t> bytes, size_t longest, int side_)
      : sc_module(name),
        dev_cfg(d),
        core(c),
        rx(std::max<size_t>(256u << 10, longest + 2 * max_packet(d))),
        tx(64u << 10),
        packet_bytes(std::move(bytes)),
        side(static_cast<uint32_t>(side_)) {
    link.register_b_transport(this, &Mcu::b_transport);
    fw::CoreBus bus;
    bus.ctx = this;
    bus.write = [](void* ctx, uint32_t reg, uint32_t v) { static_cast<Mcu*>(ctx)->write_reg(reg, v); };
    bus.read = [](void* ctx, uint32_t reg) { return static_cast<Mcu*>(ctx)->read_reg(reg); };
    bus.wait = [](void* ctx) { return static_cast<Mcu*>(ctx)->wait_core(); };
    bus.mem = m.data();
    bus.mem_len = m.size();
    dev = std::make_unique<fw::Device>(bus, rx.data(), rx.size(), tx.data(), tx.size(), max_packet(d));
    if (!d.md5 || d.lod) {
      uint8_t none[1];
      const uint16_t options = static_cast<uint16_t>((d.md5 ? 0 : fw::usb::kNoMd5) | ((d.lod << fw::usb::kLodShift) & fw::usb::kLodMask));
      dev->control(fw::usb::Setup{fw::usb::kVendorOut, fw::usb::kSetOptions, options, 0, 0}, none, 0);
    }
    SC_THREAD(main_loop);
  }

  void spend(double instructions, double* stage) {
    const double t = instructions * dev_cfg.mcu_cpi / (dev_cfg.mcu_mhz * 1e6);
    busy += t;
    if (stage) *stage += t;
    wait(seconds(t));
  }
  // A transfer over the MCU's path to the shared memory (made already through the pointer).
  double transfer(uint64_t bytes) {
    if (!bytes) return 0;
    tlm_generic_payload gp;
    uint8_t dummy = 0;
    gp.set_command(tlm::TLM_IGNORE_COMMAND);
    gp.set_address(0);
    gp.set_data_ptr(&dummy);
    gp.set_data_length(static_cast<unsigned>(bytes));
    gp.set_streaming_width(gp.get_data_length());
    sc_time delay = sc_core::SC_ZERO_TIME;
    mem->b_transport(gp, delay);
    wait(delay);
    return delay.to_seconds();
  }
  void reg_access(uint32_t reg, uint32_t* v, bool write) {
    tlm_generic_payload gp;
    gp.set_command(write ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND);
    gp.set_address(reg);
    gp.set_data_ptr(reinterpret_cast<uint8_t*>(v));
    gp.set_data_length(4);
    gp.set_streaming_width(4);
    // A register access over the memory's path: an address and the word.
    sc_time delay = seconds(8.0 / (dev_cfg.mem_mbps * 1e6));
    regs->b_transport(gp, delay);
    wait(delay);
  }
  void write_reg(uint32_t reg, uint32_t v) {
    if (reg / 4 < fw::kNumRegs) reg_shadow[reg / 4] = v;
    if (reg == fw::kCtrl && fw::field::kCtrlStart.get(v)) {
      // Before the START: the firmware's work on the frame (parsing, entropy decoding, the
      // tables) and its writes of the coefficient planes and tables into the shared memory.
      FrameTime f;
      f.index = static_cast<uint32_t>(starts);
      f.start = now();
      const fw::CoreWork w = fw::core_work(reg_shadow, nullptr, 0, static_cast<uint32_t>(fw::field::kCapsBeat.put(2)));
      const uint32_t bytes = starts < packet_bytes.size() ? packet_bytes[starts] : 0;
      const char type = fw::field::kOpsBlend.get(reg_shadow[fw::kOps / 4])              ? 'B'
                        : fw::field::kOpsReconPred.get(reg_shadow[fw::kOps / 4]) ? 'P'
                                                                                  : 'I';
      f.type = type;
      f.mcu_instructions = firmware_instructions(type, w.m, bytes);
      spend(static_cast<double>(f.mcu_instructions), &f.mcu);
      f.memory += transfer(uint64_t{4} * w.samples + 8 * w.table_words);
      frames.push_back(f);
      ++starts;
    }
    reg_access(reg, &v, true);
    if (reg == fw::kCtrl && fw::field::kCtrlStart.get(v) && !frames.empty()) {
      frames.back().core_clocks = core.last_clocks;
      frames.back().core = static_cast<double>(core.last_clocks) / (dev_cfg.core_mhz * 1e6);
    }
  }
  uint32_t read_reg(uint32_t reg) {
    uint32_t v = 0;
    reg_access(reg, &v, false);
    return v;
  }
  bool wait_core() {
    if (core.running()) wait(core.irq);
    return true;
  }
  void b_transport(tlm_generic_payload& gp, sc_time& delay) {
    uint8_t* p = gp.get_data_ptr();
    const size_t n = gp.get_data_length();
    // The USB peripheral is served by interrupts, also while the firmware decodes: it waits only
    // at the bus, where the device's buffers are consistent (out() appends past what poll()
    // holds, in() takes replies poll() has finished).
    switch (gp.get_address()) {
      case kBulkOut:
        while (!dev->out_ready()) wait(space);  // NAK until the buffer has room
        dev->out(p, n);
        data_in.notify(delay);
        break;
      case kBulkIn: {
        // A frame's replies are queued once its MD5 is computed: the time poll() has not spent.
        while (finishing) wait(space);
        const int k = n >= 2 + max_packet(dev_cfg) ? dev->in(p + 2) : -1;
        p[0] = static_cast<uint8_t>(k < 0 ? 0xFF : k);
        p[1] = static_cast<uint8_t>(k < 0 ? 0xFF : k >> 8);
        break;
      }
      case kControl: {
        fw::usb::Setup s{};
        std::memcpy(&s, p, std::min(n, sizeof s));
        uint8_t none[64];
        dev->control(s, none, sizeof none);
        data_in.notify(delay);
        break;
      }
      default: gp.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE); return;
    }
    gp.set_response_status(tlm::TLM_OK_RESPONSE);
  }
  void main_loop() {
    while (true) {
      const size_t before = starts;
      const uint32_t sequences = dev->summary().sequences;
      const bool did = dev->poll();
      finishing = did;
      if (did && dev->summary().sequences != sequences) {
        // A sequence header: the firmware derives the weights and the member list into the
        // shared memory (a weight word per sample).
        const double t0 = now();
        spend(static_cast<double>(setup_instructions(side)), nullptr);
        transfer(uint64_t{8} * side * side);
        setup_busy += now() - t0;
      }
      if (did && starts > before && dev_cfg.md5) {
        // The frame read back from the shared memory for the MD5 the FRAME reply carries.
        FrameTime& f = frames.back();
        const uint32_t m = static_cast<uint32_t>(fw::field::kGridM.get(reg_shadow[fw::kGrid / 4]));
        f.memory += transfer(uint64_t{6} * m * m);
        spend(static_cast<double>(md5_instructions(m)), &f.mcu);
      }
      finishing = false;
      replies.notify(sc_core::SC_ZERO_TIME);
      space.notify(sc_core::SC_ZERO_TIME);
      if (!did) wait(data_in);
    }
  }
};

// The host: sends the stream in link packets, ends it, and reads the replies back.
struct Host : sc_module {
  tlm_utils::simple_initiator_socket<Host> socket{"socket"};
  const std::vector<uint8_t>& stream;
  const Device cfg;
  Mcu& mcu;
  Result& out;
  std::vector<uint8_t> in;
  bool done = false;

  SC_HAS_PROCESS(Host);
  Host(sc_module_name name, const std::vector<uint8_t>& s, const Device& d, Mcu& m, Result& r)
      : sc_module(name), stream(s), cfg(d), mcu(m), out(r) {
    SC_THREAD(run);
  }
  void send(uint64_t address, uint8_t* data, size_t n, bool read) {
    tlm_generic_payload gp;
    gp.set_command(read ? tlm::TLM_READ_COMMAND : tlm::TLM_WRITE_COMMAND);
    gp.set_address(address);
    gp.set_data_ptr(data);
    gp.set_data_length(static_cast<unsigned>(n));
    gp.set_streaming_width(static_cast<unsigned>(n));
    sc_time delay = sc_core::SC_ZERO_TIME;
    socket->b_transport(gp, delay);
    wait(delay);
  }
  // Reads every IN packet the device has; false if there was none.
  bool drain() {
    bool any = false;
    std::vector<uint8_t> p(2 + 512);
    while (true) {
      send(kBulkIn, p.data(), p.size(), true);
      const unsigned k = p[0] | p[1] << 8;
      if (k == 0xFFFF) break;
      any = true;
      wait(seconds(packet_seconds(cfg, k)));
      out.link += packet_seconds(cfg, k);
      out.bytes_in += k;
      in.insert(in.end(), p.begin() + 2, p.begin() + 2 + k);
    }
    std::vector<usb::Reply> replies;
    const size_t used = usb::parse_replies(in.data(), in.size(), &replies);
    in.erase(in.begin(), in.begin() + static_cast<long>(used));
    for (const usb::Reply& r : replies) {
      if (r.kind == fw::usb::kFrame) {
        if (r.index < mcu.frames.size()) {
          FrameTime& f = mcu.frames[r.index];
          f.display = r.display;
          f.md5 = r.md5;
          f.done = now();
        }
      } else if (r.kind == fw::usb::kError) {
        out.errors.push_back(std::to_string(r.offset) + " " + status_text(static_cast<Status>(r.status)));
      } else if (r.kind == fw::usb::kEnd) {
        out.ended = true;
        done = true;
      }
    }
    return any;
  }
  void run() {
    const size_t mp = max_packet(cfg);
    size_t at = 0;
    bool ended = false;
    const double t0 = now();
    while (!done) {
      const bool got = drain();
      if (at < stream.size()) {
        const size_t n = std::min(mp, stream.size() - at);
        std::vector<uint8_t> p(stream.begin() + static_cast<long>(at), stream.begin() + static_cast<long>(at + n));
        wait(seconds(packet_seconds(cfg, n)));
        out.link += packet_seconds(cfg, n);
        send(kBulkOut, p.data(), n, false);
        out.bytes_out += n;
        at += n;
      } else if (!ended) {
        fw::usb::Setup s{fw::usb::kVendorOut, fw::usb::kEndStream, 0, 0, 0};
        send(kControl, reinterpret_cast<uint8_t*>(&s), sizeof s, false);
        ended = true;
      } else if (!got) {
        wait(mcu.replies);
      }
    }
    out.seconds = now() - t0;
  }
};

// One device: host, MCU, memory, core.
struct Platform {
  std::vector<uint64_t> storage;  // the shared memory, unless the verilated core holds it
#ifdef GV_PLATFORM_RTL
  std::unique_ptr<sim::CoreSim> rtl;
#endif
  std::unique_ptr<Memory> memory;
  std::unique_ptr<Core> core;
  std::unique_ptr<Mcu> mcu;
  std::unique_ptr<Host> host;
  Platform(int k, const std::vector<uint8_t>& s, const Device& d, Result& r) {
    SequenceHeader h{};
    const bool have = peek_sequence_header(s.data(), s.size(), &h) == Status::kOk;
    const int n = have ? h.n : kMinGrid, side = lod_size(n, std::min(d.lod, have ? h.levels : 0));
    const std::string id = "device" + std::to_string(k);
    const size_t bytes = have ? std::max<size_t>(fw::CoreDriver::memory_bytes(h, d.lod), 1u << 16) : (1u << 16);
    std::unique_ptr<CoreBackend> backend;
    uint8_t* mem = nullptr;
    size_t len = 0;
    if (d.rtl) {
#ifdef GV_PLATFORM_RTL
      if (d.low_area) throw std::invalid_argument("the verilated core in the platform model is the fast one (--core fast)");
      rtl = std::make_unique<sim::CoreSim>(bytes);
      mem = rtl->mem();
      len = rtl->mem_len();
      backend = std::make_unique<RtlCore>(*rtl);
#else
      throw std::invalid_argument("this build has no verilated core (GV_BUILD_RTL=OFF)");
#endif
    } else {
      storage.assign((bytes + 7) / 8, 0);
      mem = reinterpret_cast<uint8_t*>(storage.data());
      len = storage.size() * 8;
      // The low-area core takes grids up to 65 (CAPS.MAX_GRID, rtl/CMakeLists.txt): the firmware
      // refuses a larger sequence, as on the board.
      const int max_grid = d.low_area ? std::min(side, kLowAreaMaxGrid) : side;
      backend = std::make_unique<TimedCore>(mem, len, std::max(max_grid, kMinGrid),
                                            d.low_area ? &fw::kLowAreaCoreCosts : &fw::kFastCoreCosts);
    }
    memory = std::make_unique<Memory>((id + "_memory").c_str(), mem, len, d.mem_mbps);
    core = std::make_unique<Core>((id + "_core").c_str(), std::move(backend), d.core_mhz);
    size_t longest = 0;
    std::vector<uint32_t> frames = frame_packet_bytes(s, &longest);
    mcu = std::make_unique<Mcu>((id + "_mcu").c_str(), d, *core, *memory, std::move(frames), longest, side);
    host = std::make_unique<Host>((id + "_host").c_str(), s, d, *mcu, r);
    host->socket.bind(mcu->link);
    mcu->regs.bind(core->socket);
    mcu->mem.bind(memory->socket);
  }
};

bool simulated = false;

}  // namespace

const char* link_name(Link l) {
  switch (l) {
    case Link::kUsbFull: return "USB full speed";
    case Link::kUsbHigh: return "USB high speed";
    case Link::kSpi: return "SPI";
  }
  return "?";
}

Device preset(const std::string& name) {
  Device d;
  d.name = name;
  if (name == "up5k") {
    return d;  // the defaults: Device's field comments
  }
  if (name == "ext257") {
    d.link = Link::kUsbHigh;
    d.mcu_mhz = 400;
    d.mem_mbps = 400;  // a 64-bit memory the MCU maps, 50 M words/s
    d.core_mhz = 100;
    d.low_area = false;
    return d;
  }
  throw std::invalid_argument("unknown device '" + name + "' (up5k, ext257)");
}

Estimate summarize(const Result& r) {
  Estimate e;
  e.frames = r.frames.size();
  if (r.frames.empty()) return e;
  const double n = static_cast<double>(r.frames.size());
  for (const FrameTime& f : r.frames) {
    e.latency += (f.done - f.start) / n;
    e.mcu += f.mcu / n;
    e.memory += f.memory / n;
    e.core += f.core / n;
  }
  e.link = r.link / n;
  e.setup = r.setup;
  double first = r.frames.front().done, last = first;
  for (const FrameTime& f : r.frames) {
    first = std::min(first, f.done);
    last = std::max(last, f.done);
  }
  e.fps = r.frames.size() > 1 && last > first ? (n - 1) / (last - first) : (e.latency > 0 ? 1 / e.latency : 0);
  const double chain = e.mcu + e.memory + e.core;
  if (e.link > chain) e.bound = "link";
  else if (e.mcu >= e.memory && e.mcu >= e.core) e.bound = "MCU";
  else e.bound = e.memory >= e.core ? "memory" : "core";
  return e;
}

std::vector<Result> simulate(const std::vector<std::pair<std::vector<uint8_t>, Device>>& jobs) {
  if (simulated) throw std::logic_error("gv::platform::simulate: SystemC elaborates once per process");
  simulated = true;
  std::vector<Result> results(jobs.size());
  std::vector<std::unique_ptr<Platform>> devices;
  for (size_t k = 0; k < jobs.size(); ++k)
    devices.push_back(std::make_unique<Platform>(static_cast<int>(k), jobs[k].first, jobs[k].second, results[k]));
  sc_core::sc_start();
  for (size_t k = 0; k < jobs.size(); ++k) {
    Result& r = results[k];
    Platform& p = *devices[k];
    r.frames = p.mcu->frames;
    r.mcu = p.mcu->busy;
    r.memory = p.memory->busy;
    r.core = p.core->busy;
    r.setup = p.mcu->setup_busy;
  }
  return results;
}

}  // namespace gv::platform

// libsystemc.so holds a main() that calls sc_main(), so every program linking SystemC must
// define one. The programs that link the platform model (gv, its tests) have their own main()
// and call simulate(); SystemC's main() and this sc_main are never run.
int sc_main(int, char*[]) {
  std::fprintf(stderr, "gv platform: sc_main is not an entry point (use gv estimate)\n");
  return 2;
}
