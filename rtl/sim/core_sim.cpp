// The decoder core under Verilator with its memory model (core_sim.hpp).
#include "rtl/sim/core_sim.hpp"

#include <cstdio>
#include <cstring>
#include <type_traits>

#include "Vgv_core.h"
#include "verilated.h"

namespace gv::sim {

CoreSim::CoreSim(size_t mem_bytes, const MemoryOptions& opt)
    : ctx_(new VerilatedContext),
      mem_((mem_bytes + 7) / 8, 0),
      mem_len_(mem_.size() * 8),
      opt_(opt),
      rng_(opt.seed),
      rd_rdy_(opt.read_ready),
      wr_rdy_(opt.write_ready) {
  if (opt_.latency < 1) opt_.latency = 1;
  ctx_->randReset(2);  // random initial state flushes out reset bugs
  ctx_->fatalOnError(false);  // a failed assertion becomes fault(), reported with the frame
  dut_.reset(new Vgv_core(ctx_.get()));
  dut_->reg_we_i = 0;
  dut_->reg_addr_i = 0;
  dut_->reg_wdata_i = 0;
  dut_->rd_req_ready_i = 0;
  dut_->rd_rsp_valid_i = 0;
  dut_->wr_ready_i = 0;
  dut_->clk_i = 0;
  dut_->rst_ni = 0;
  dut_->eval();
  for (int i = 0; i < 4; ++i) tick();
  dut_->rst_ni = 1;
  tick();
  // The port's beat (CAPS.BEAT): 16 << BEAT bits.
  beat_ = (16u << fw::field::kCapsBeat.get(read_reg(fw::kCaps))) / 8;
}

CoreSim::~CoreSim() { dut_->final(); }

void CoreSim::drive() {
  dut_->rd_req_ready_i = rd_rdy_(rng_);
  dut_->wr_ready_i = wr_rdy_(rng_);
  const bool rsp = queue_head_ < queue_.size() && queue_[queue_head_].due <= cycles_;
  dut_->rd_rsp_valid_i = rsp;
  dut_->rd_rsp_data_i = static_cast<std::remove_reference_t<decltype(dut_->rd_rsp_data_i)>>(rsp ? queue_[queue_head_].data : 0);
}

void CoreSim::tick() {
  drive();
  dut_->eval();
  const bool live = dut_->rst_ni;  // in reset the outputs are not yet defined
  const bool rd = live && dut_->rd_req_valid_o && dut_->rd_req_ready_i;
  const bool wr = live && dut_->wr_valid_o && dut_->wr_ready_i;
  const bool rsp = dut_->rd_rsp_valid_i;
  const uint32_t raddr = dut_->rd_req_addr_o, waddr = dut_->wr_addr_o;
  const uint64_t wdata = dut_->wr_data_o;
  const uint32_t strb = dut_->wr_strb_o;
  dut_->clk_i = 1;
  dut_->eval();
  dut_->clk_i = 0;
  dut_->eval();
  auto check = [&](uint32_t addr, const char* port) {
    if (addr % beat_ == 0 && addr + uint64_t{beat_} <= mem_len_) return true;
    if (fault_.empty()) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "%s port: address 0x%08x outside the %zu-byte memory or unaligned", port, addr,
                    mem_len_);
      fault_ = buf;
    }
    return false;
  };
  if (ctx_->gotError() && fault_.empty())
    fault_ = "an RTL assertion failed at cycle " + std::to_string(cycles_) + " (Verilator's message above names it)";
  if (rsp) ++queue_head_;
  // Beats are little-endian: byte b of the beat at address a is memory byte a + b.
  uint8_t* const bytes = mem();
  if (wr && check(waddr, "write")) {
    for (uint32_t b = 0; b < beat_; ++b)
      if (strb & (1u << b)) bytes[waddr + b] = static_cast<uint8_t>(wdata >> (8 * b));
  }
  if (rd) {
    uint64_t data = 0;
    if (check(raddr, "read"))
      for (uint32_t b = 0; b < beat_; ++b) data |= uint64_t{bytes[raddr + b]} << (8 * b);
    queue_.push_back({cycles_ + static_cast<uint64_t>(opt_.latency), data});
  }
  if (queue_head_ > 4096 && queue_head_ == queue_.size()) {
    queue_.clear();
    queue_head_ = 0;
  }
  ++cycles_;
}

void CoreSim::write_reg(uint32_t addr, uint32_t value) {
  written_[(addr >> 2) % 64] = value;
  dut_->reg_we_i = 1;
  dut_->reg_addr_i = static_cast<uint8_t>(addr);
  dut_->reg_wdata_i = value;
  tick();
  dut_->reg_we_i = 0;
}

uint32_t CoreSim::read_reg(uint32_t addr) {
  dut_->reg_addr_i = static_cast<uint8_t>(addr);
  dut_->eval();
  return dut_->reg_rdata_o;
}

bool CoreSim::wait_idle() {
  const uint64_t limit = cycles_ + opt_.frame_limit;
  for (;;) {
    const uint32_t status = read_reg(fw::kStatus);
    const uint32_t step = static_cast<uint32_t>(fw::field::kStatusStep.get(status));
    if (step != step_ && on_step_) on_step_(static_cast<fw::Step>(step));
    step_ = step;
    if (!fw::field::kStatusBusy.get(status)) return true;
    if (cycles_ >= limit || !fault_.empty()) return false;
    tick();
  }
}

fw::CoreBus CoreSim::bus() {
  fw::CoreBus b;
  b.ctx = this;
  b.write = [](void* c, uint32_t r, uint32_t v) { static_cast<CoreSim*>(c)->write_reg(r, v); };
  b.read = [](void* c, uint32_t r) { return static_cast<CoreSim*>(c)->read_reg(r); };
  b.wait = [](void* c) { return static_cast<CoreSim*>(c)->wait_idle(); };
  b.mem = mem();
  b.mem_len = mem_len_;
  return b;
}

}  // namespace gv::sim

// ---------------------------------------------------------------------------------------------
// Lockstep decoding against the model.

#include <chrono>

#include "host/export.hpp"
#include "model/stitch.hpp"

namespace gv::sim {

uint64_t timed_clocks(const FrameStats& f, const fw::CoreCosts& c) {
  uint64_t t = 0;
  for (const FrameStats::Start& s : f.starts) t += fw::core_cycles(s.work, c);
  return t;
}

namespace {

const char* type_name(FrameType t) { return t == FrameType::kI ? "I" : (t == FrameType::kP ? "P" : "B"); }

uint64_t ideal_cycles(const SequenceHeader& h, const FrameHeader& fh, int lod, uint32_t members) {
  const uint64_t m = static_cast<uint64_t>(lod_size(h.n, lod)), area = m * m;
  uint64_t lines = 0;
  for (int l = h.levels - lod; l >= 1; --l) {
    const uint64_t g = ((m - 1) >> (l - 1)) + 1;
    lines += 2 * g * g;
  }
  uint64_t ideal = 3 * lines + 3 * static_cast<uint64_t>(members);
  const int nrefs = fh.type == FrameType::kB ? 2 : (fh.type == FrameType::kP ? 1 : 0);
  for (int r = 0; r < nrefs; ++r)
    if (fh.tmode[r] != TransformMode::kIdentity) ideal += 3 * area;
  if (nrefs == 2) ideal += 3 * area;
  return ideal;
}

}  // namespace

CycleSummary summarize(const Lockstep& r) {
  CycleSummary s;
  for (const auto& f : r.frames) {
    const int t = static_cast<int>(f.type);
    s.cycles[t] += f.cycles.total;
    s.ideal[t] += f.ideal;
    ++s.frames[t];
    s.total += f.cycles.total;
    s.total_ideal += f.ideal;
  }
  return s;
}

std::string describe(const CycleSummary& s) {
  std::string out;
  char buf[128];
  for (int t = 0; t < 3; ++t) {
    if (!s.frames[t]) continue;
    std::snprintf(buf, sizeof buf, "%s%c %llu cycles/frame (ideal %llu, %.3fx)", out.empty() ? "" : ", ", "IPB"[t],
                  static_cast<unsigned long long>(s.cycles[t] / s.frames[t]),
                  static_cast<unsigned long long>(s.ideal[t] / s.frames[t]),
                  static_cast<double>(s.cycles[t]) / static_cast<double>(s.ideal[t]));
    out += buf;
  }
  return out;
}

namespace {

// A copy of a frame's three planes at one stage, taken whole or (a frame decoded channel by
// channel) a plane at a time; seen when all three are.
struct Snapshot {
  bool seen = false;
  int have = 0;  // a bit per channel taken
  std::vector<Sample> c[kChannels];
  const Sample* ptrs[kChannels] = {};
  void take_plane(int k, const Sample* plane, int m) {
    c[k].assign(plane, plane + static_cast<size_t>(m) * m);
    ptrs[k] = c[k].data();
    have |= 1 << k;
    seen = have == 7;
  }
  void take(const Sample* const* planes, int m) {
    for (int k = 0; k < kChannels; ++k) take_plane(k, planes[k], m);
  }
  void clear() { seen = false, have = 0; }
};

// What the model's own stream decoder does with a stream: its frames (display and MD5) and its
// events, in the form run_lockstep records them.
struct ModelRun {
  std::vector<std::pair<uint32_t, std::string>> md5;
  std::vector<std::string> events;
  std::vector<uint8_t> ws;
};

ModelRun model_run(const std::vector<uint8_t>& stream, int lod) {
  ModelRun m;
  StreamSink k;
  k.ctx = &m;
  k.sequence = [](void* c, const SequenceHeader&, size_t, size_t bytes, uint8_t** ws) {
    ModelRun& r = *static_cast<ModelRun*>(c);
    r.ws.assign(bytes, 0);
    *ws = r.ws.data();
    return Status::kOk;
  };
  k.frame = [](void* c, const DecodedFrame& f, size_t) { static_cast<ModelRun*>(c)->md5.push_back({f.display, frame_md5(f)}); };
  k.error = [](void* c, size_t at, Status st, bool skipped) {
    static_cast<ModelRun*>(c)->events.push_back("byte " + std::to_string(at) + ": " +
                                                (skipped ? std::string("frame skipped until the next I-frame") : status_text(st)));
  };
  decode_stream(stream.data(), stream.size(), lod, k, nullptr);
  return m;
}

}  // namespace

Lockstep run_lockstep(const std::vector<uint8_t>& stream, int lod, const MemoryOptions& opt, Progress* progress,
                      fw::CorePlan core_plan) {
  Lockstep r;
  const auto t0 = std::chrono::steady_clock::now();
  Decoder model;
  fw::CoreDriver drv;
  std::unique_ptr<CoreSim> sim;
  std::vector<uint8_t> ws;
  std::vector<uint32_t> plan_start, plan_member;
  StitchPlan plan{};
  // The stages of the frame being compared (Stage: affine 0, affine 1, reconstruction before
  // stitch), as the model and as the core left them; the core's prediction as the last idwt pass
  // found it (the channel plan overwrites it with the reconstruction).
  Snapshot model_stage[3], core_stage[3], core_pred;
  std::vector<FrameStats::Start> starts;  // the frame's STARTs so far
  StageObserver watch;
  watch.ctx = model_stage;
  watch.seen = [](void* c, Stage s, const Sample* const* planes, int m) {
    static_cast<Snapshot*>(c)[static_cast<int>(s)].take(planes, m);
  };
  model.observe(watch);
  fw::Step prev_step = fw::Step::kIdle;
  SequenceHeader h{};
  uint32_t index = 0;
  char buf[512];
  PacketReader reader;
  bool started = false, need_i = true;
  auto event = [&](size_t at, const std::string& what) { r.events.push_back("byte " + std::to_string(at) + ": " + what); };
  auto recover = [&] {  // §13: empty the reference buffer, frames resume at the next I-frame
    need_i = true;
    model.reset_references();
    drv.reset_references();
  };
  for (;;) {
    const PacketEvent e = reader.next(stream.data() + reader.offset(), stream.size() - reader.offset(), true);
    if (e.kind == PacketEvent::kEnd) break;
    const size_t pos = e.at;
    if (e.kind == PacketEvent::kCorrupt) {
      event(pos, status_text(e.status));
      recover();
      continue;
    }
    const Packet& pk = e.packet;
    Status st = Status::kOk;
    if (pk.type == PacketType::kSequence) {
      started = false;
      need_i = true;
      st = parse_sequence_header(pk.payload, pk.payload_len, &h);
      if (st == Status::kOk && (lod < 0 || lod > h.levels)) st = Status::kBadGrid;
      if (st == Status::kOk) {
        ws.assign(Decoder::workspace_bytes(h, lod), 0);
        st = model.start(h, lod, ws.data(), ws.size());
      }
      if (st != Status::kOk) {
        event(pos, status_text(st));
        continue;
      }
      const size_t mem = fw::CoreDriver::memory_bytes(h, lod);
      if (!sim || sim->mem_len() < mem) {  // a larger sequence: a larger memory
        sim = std::make_unique<CoreSim>(mem, opt);
        // The core's stages: an affine pass's output once the pass is over, the prediction as
        // the idwt passes begin, the reconstruction as the stitch passes begin (with ONE_CHAN,
        // the channel's plane). And each START: its work as it begins, its counters as it ends.
        sim->on_step([&, s = sim.get()](fw::Step step) {
          const int m = static_cast<int>(fw::field::kGridM.get(s->written(fw::kGrid)));
          const uint32_t plane = s->written(fw::kPlane), ops = s->written(fw::kOps);
          const bool one = fw::field::kOpsOneChan.get(ops);
          const int chan = static_cast<int>(fw::field::kOpsChan.get(ops));
          auto take = [&](Snapshot& snap, uint32_t reg) {
            const uint32_t base = s->written(reg);
            if (base + uint64_t{one ? 1u : kChannels} * plane > s->mem_len()) {  // never from the firmware
              if (r.error.empty()) r.error = "a stage buffer outside the simulated memory";
              return;
            }
            auto at = [&](uint32_t k) { return reinterpret_cast<const Sample*>(s->mem() + base + k * plane); };
            if (one) {
              snap.take_plane(chan, at(0), m);
            } else {
              const Sample* p[kChannels] = {at(0), at(1), at(2)};
              snap.take(p, m);
            }
          };
          if (prev_step == fw::Step::kIdle && step != fw::Step::kIdle) {
            uint32_t regs[fw::kNumRegs];
            for (uint32_t k = 0; k < fw::kNumRegs; ++k) regs[k] = s->written(4 * k);
            starts.push_back({fw::core_work(regs, s->mem(), s->mem_len(), s->read_reg(fw::kCaps)), {}});
          }
          if (prev_step == fw::Step::kAff0) take(core_stage[0], fw::kAff0Dst);
          if (prev_step == fw::Step::kAff1) take(core_stage[1], fw::kAff1Dst);
          if (step == fw::Step::kIdwt && fw::field::kOpsReconPred.get(ops)) take(core_pred, fw::kPred);
          if (step == fw::Step::kStitch) take(core_stage[2], fw::kRec);
          if (step == fw::Step::kIdle && !starts.empty())
            starts.back().cycles = fw::CoreCycles{s->read_reg(fw::kCycles), s->read_reg(fw::kCycPred),
                                                  s->read_reg(fw::kCycIdwt), s->read_reg(fw::kCycStitch)};
          prev_step = step;
        });
      }
      st = drv.start(h, lod, sim->bus(), core_plan);
      if (st != Status::kOk) {
        std::snprintf(buf, sizeof buf, "sequence header at byte %zu: the firmware refused it: %s", pos, status_text(st));
        r.error = buf;
        break;
      }
      started = true;
      plan_start.assign(stitch_plan_words(h.n), 0);
      plan_member.assign(stitch_plan_words(h.n), 0);
      plan = build_stitch_plan(h, lod, plan_start.data(), plan_member.data());
      h.stitch_groups = h.stitch_runs = nullptr;
    } else if (pk.type == PacketType::kIndex) {
      uint32_t count;
      st = parse_index_count(pk.payload, pk.payload_len, &count);
      if (st != Status::kOk) event(pos, status_text(st));
    } else if (pk.type == PacketType::kFrame) {
      if (!started) {
        event(pos, status_text(Status::kNoSequenceHeader));
        continue;
      }
      if (need_i && (pk.payload_len < 1 || pk.payload[0] != 0)) {
        event(pos, "frame skipped until the next I-frame");
        continue;
      }
      FrameHeader fh;
      st = parse_frame_header(pk.payload, pk.payload_len, &fh);
      const int m = lod_size(h.n, lod);
      const size_t area = static_cast<size_t>(m) * m;
      DecodedFrame mf{}, cf{};
      for (Snapshot& s : model_stage) s.clear();
      for (Snapshot& s : core_stage) s.clear();
      core_pred.clear();
      starts.clear();
      if (st == Status::kOk) st = model.decode_frame(pk.payload, pk.payload_len, &mf);
      const Sample* const* mp = st == Status::kOk ? model.prediction() : nullptr;
      if (st != Status::kOk) {
        event(pos, status_text(st));
        recover();
        continue;
      }
      need_i = false;
      st = drv.decode_frame(pk.payload, pk.payload_len, &cf);
      if (st != Status::kOk) {
        std::string why = status_text(st);
        for (uint32_t b = 1; b <= fw::kErrStitch; b <<= 1)
          if (drv.core_error() & b) why += std::string("; core ERROR: ") + fw::core_error_text(b);
        if (!sim->fault().empty()) why += "; simulation: " + sim->fault();
        std::snprintf(buf, sizeof buf, "frame %u (display %u, %s) through the core: %s", index, fh.display,
                      type_name(fh.type), why.c_str());
        r.error = buf;
        break;
      }
      if (!sim->fault().empty()) {
        r.error = "frame " + std::to_string(index) + ": simulation: " + sim->fault();
        break;
      }
      // Compare stage by stage, so the report names the kernel whose output differs first:
      // each affine output, the prediction (blend for B-frames), the reconstruction before
      // stitch (idwt), the frame (stitch).
      const char* kernel = nullptr;
      const char* stage = nullptr;
      const Sample* want_planes[kChannels] = {};
      const Sample* got_planes[kChannels] = {};
      int ch = 0;
      size_t at = 0;
      auto differ = [&](const Sample* const* want, const Sample* const* got, const char* k, const char* s) {
        if (kernel) return;
        for (int c = 0; c < kChannels; ++c)
          for (size_t i = 0; i < area; ++i)
            if (want[c][i] != got[c][i]) {
              kernel = k;
              stage = s;
              ch = c;
              at = i;
              for (int j = 0; j < kChannels; ++j) {
                want_planes[j] = want[j];
                got_planes[j] = got[j];
              }
              return;
            }
      };
      static const char* const kAffineStage[2] = {"affine output of reference 0", "affine output of reference 1"};
      for (int s = 0; s < 2; ++s)
        if (model_stage[s].seen && core_stage[s].seen)
          differ(model_stage[s].ptrs, core_stage[s].ptrs, "affine", kAffineStage[s]);
      if (mp) {
        if (!core_pred.seen) {
          r.error = "frame " + std::to_string(index) + ": the core's prediction was not seen";
          break;
        }
        differ(mp, core_pred.ptrs, fh.type == FrameType::kB ? "blend" : "affine", "prediction");
      }
      const Snapshot& mr = model_stage[2];
      const Snapshot& cr = core_stage[2];
      if (mr.seen && cr.seen) differ(mr.ptrs, cr.ptrs, "idwt", "reconstruction before stitch");
      const Sample* mfp[kChannels] = {mf.plane[0], mf.plane[1], mf.plane[2]};
      const Sample* cfp[kChannels] = {cf.plane[0], cf.plane[1], cf.plane[2]};
      // Without a stitch pass the core's reconstruction is the frame.
      differ(mfp, cfp, cr.seen ? "stitch" : "idwt", "frame");
      if (kernel) {
        std::snprintf(buf, sizeof buf,
                      "kernel %s: frame %u (display %u, %s), %s, channel %d, sample %zu (row %zu, col %zu): model %d, "
                      "RTL %d",
                      kernel, index, fh.display, type_name(fh.type), stage, ch, at, at / m, at % m, want_planes[ch][at],
                      got_planes[ch][at]);
        r.mismatch = buf;
        break;
      }
      Frame f;
      f.n = m;
      for (int c = 0; c < kChannels; ++c) f.c[c].assign(cf.plane[c], cf.plane[c] + area);
      r.md5.push_back({fh.display, frame_md5(f)});
      r.frames.push_back({fh.display, fh.type, drv.cycles(), ideal_cycles(h, fh, lod, plan.start[plan.groups]), starts});
      ++index;
      if (progress) progress->tick(index);
    }
  }
  if (progress) progress->finish();
  if (r.mismatch.empty() && r.error.empty()) {
    // The recovery: the same frames and the same events as the model's own stream decoder.
    const ModelRun want = model_run(stream, lod);
    if (want.events != r.events || want.md5 != r.md5) {
      size_t i = 0;
      while (i < want.events.size() && i < r.events.size() && want.events[i] == r.events[i]) ++i;
      size_t j = 0;
      while (j < want.md5.size() && j < r.md5.size() && want.md5[j] == r.md5[j]) ++j;
      r.mismatch = "recovery differs from the model's stream decoder: event " + std::to_string(i) + ": model '" +
                   (i < want.events.size() ? want.events[i] : "(none)") + "', core '" +
                   (i < r.events.size() ? r.events[i] : "(none)") + "'; frame " + std::to_string(j) + " of " +
                   std::to_string(want.md5.size());
    }
  }
  if (sim) r.sim_cycles = sim->cycles();
  r.sim_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace gv::sim
