// Decoder throughput: each model kernel (one thread), a P-frame without entropy decoding
// (idwt x3 + affine with 16 patches + reconstruction + stitch), entropy decoding at 4 bits per
// vertex of a 3000-vertex mesh, and a whole decode_frame, at 65^2, 129^2 and 257^2. The frame
// benchmarks run each with the model's kernels, the fast kernels on one thread and the fast
// kernels threaded (table:0/1/2), so the baseline is in the same run; times are wall-clock.
// Rates: items_per_second = samples/s (3 channels x N^2 per frame), frames/s.
#include <benchmark/benchmark.h>

#include <cstring>
#include <string>
#include <map>
#include <memory>

#include "fast/kernels.hpp"
#include "host/encoder.hpp"
#include "host/synth.hpp"
#include "model/affine.hpp"
#include "model/blend.hpp"
#include "model/decoder.hpp"
#include "model/entropy_enc.hpp"
#include "model/idwt.hpp"
#include "model/stitch.hpp"

namespace {

using namespace gv;

// Per grid size: a torus P-frame (4x4 patches, overlap (N-1)/4 as in Table 6.2 at 257), its
// reference, the model's coefficients and weights, and the encoded stream.
struct Fixture {
  int n = 0, levels = 0;
  SequenceHeader h{};
  std::vector<uint8_t> seq;
  Frame ref, cur;
  std::vector<Coef> coefs[3];
  std::vector<WeightEntry> weights;
  std::vector<uint32_t> start, member;
  StitchPlan plan;
  std::vector<int32_t> affine16, blend16;
  std::vector<uint8_t> stream;        // I + P at 4 bpv of a 3000-vertex mesh
  std::vector<uint8_t> p_payload;     // the P-frame packet payload of `stream`
  EncodedChannel channel[3];          // I-frame channels, lossless
};

Fixture& fixture(int n) {
  static std::map<int, std::unique_ptr<Fixture>> cache;
  auto& slot = cache[n];
  if (slot) return *slot;
  slot = std::make_unique<Fixture>();
  Fixture& f = *slot;
  f.n = n;
  f.levels = default_levels(n);
  const GeometryVideo v = synth::torus(n, 2);
  const Quantizer q = Quantizer::fit(v, 16);
  f.ref = quantize(v.frames[0], q);
  f.cur = quantize(v.frames[1], q);
  SequenceParams sp;
  sp.n = n;
  sp.levels = f.levels;
  sp.patch_grid = 4;
  sp.overlap = (n - 1) / 4;
  sp.stitch = v.stitch;
  f.seq = write_sequence_payload(sp);
  parse_sequence_header(f.seq.data(), f.seq.size(), &f.h);
  f.start.resize(stitch_plan_words(n));
  f.member.resize(stitch_plan_words(n));
  f.plan = build_stitch_plan(f.h, 0, f.start.data(), f.member.data());
  f.weights.resize(weight_entries(n));
  std::vector<uint8_t> scratch(weights_scratch_bytes(n));
  derive_weights(f.h, f.plan, f.weights.data(), scratch.data(), scratch.size());
  std::vector<Coef> tmp(static_cast<size_t>(n) * n);
  for (int c = 0; c < 3; ++c) {
    f.coefs[c].assign(f.cur.c[c].begin(), f.cur.c[c].end());
    fdwt(f.coefs[c].data(), n, f.levels, f.h.filter, 16, tmp.data());
    const ChannelParams cp{n, f.levels, 16, f.h.shifts, 0};
    encode_channel(f.coefs[c].data(), cp, &f.channel[c]);
  }
  f.affine16.assign(16 * 12, 0);
  f.blend16.assign(16 * 9, 0);
  for (int p = 0; p < 16; ++p) {
    for (int k = 0; k < 12; ++k) f.affine16[p * 12 + k] = (k / 4 == k % 4) ? (1 << 20) - p : (k % 4 == 3 ? 40 * p : p);
    for (int k = 0; k < 9; ++k) f.blend16[p * 9 + k] = k % 3 == 2 ? p : (1 << 13);
  }
  // The stream: an I-frame and a local P-frame, each cut to 4 bits/vertex x 3000 vertices.
  StreamEncoder enc(sp);
  FramePlan i;
  i.budget_bytes = 3000 * 4 / 8;
  enc.add(i, f.ref);
  FramePlan p;
  p.type = FrameType::kP;
  p.display = 1;
  p.ref[0] = 0;
  p.tmode[0] = TransformMode::kLocal;
  p.budget_bytes = 3000 * 4 / 8;
  enc.add(p, f.cur);
  f.stream = enc.finish();
  const EncodedFrameInfo& pi = enc.frames()[1];
  f.p_payload.assign(f.stream.begin() + pi.offset + kPacketHeaderBytes,
                     f.stream.begin() + pi.offset + pi.bytes - 4);
  return f;
}

void rates(benchmark::State& st, int n) {
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations()) * 3 * n * n);
  st.counters["frames/s"] = benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}

struct Planes {
  std::vector<Sample> c[3];
  Sample* p[3];
  explicit Planes(int n) {
    for (int k = 0; k < 3; ++k) { c[k].assign(static_cast<size_t>(n) * n, 0); p[k] = c[k].data(); }
  }
};

void BM_idwt(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  std::vector<Coef> work(f.coefs[0].size()), tmp(static_cast<size_t>(f.n) * f.n);
  for (auto _ : st)
    for (int c = 0; c < 3; ++c) {
      std::memcpy(work.data(), f.coefs[c].data(), work.size() * sizeof(Coef));  // fresh input
      idwt(work.data(), f.n, f.levels, f.h.filter, 16, tmp.data());
      benchmark::DoNotOptimize(work.data());
    }
  rates(st, f.n);
}

void BM_affine(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  const int count = static_cast<int>(st.range(1));
  Planes out(f.n);
  const Sample* ref[3] = {f.ref.plane(0), f.ref.plane(1), f.ref.plane(2)};
  std::vector<int32_t> ctr(static_cast<size_t>(count) * 3);
  affine_centers(ref, f.n, 0, 4, count, ctr.data());
  const AffineParams ap{f.affine16.data(), ctr.data(), count, 20, 8};
  for (auto _ : st) {
    affine(ref, out.p, f.n, 16, ap, f.weights.data());
    benchmark::DoNotOptimize(out.p[0]);
  }
  rates(st, f.n);
}

void BM_blend(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  const int count = static_cast<int>(st.range(1));
  Planes out(f.n);
  const Sample* a[3] = {f.ref.plane(0), f.ref.plane(1), f.ref.plane(2)};
  const Sample* b[3] = {f.cur.plane(0), f.cur.plane(1), f.cur.plane(2)};
  const BlendParams bp{f.blend16.data(), count, 14, 8};
  for (auto _ : st) {
    blend(a, b, out.p, f.n, 16, bp, f.weights.data());
    benchmark::DoNotOptimize(out.p[0]);
  }
  rates(st, f.n);
}

void BM_stitch(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  Planes fr(f.n);
  for (int c = 0; c < 3; ++c) fr.c[c] = f.cur.c[c];
  for (auto _ : st) {
    stitch(fr.p, f.plan);
    benchmark::DoNotOptimize(fr.p[0]);
  }
  rates(st, f.n);
}

// The kernel tables compared: the model's, and the fast kernels' best build on one thread and
// threaded (fast/kernels.hpp). Arg 1 of the frame benchmarks: 0 model, 1 fast, 2 fast threaded.
const Kernels& table(int64_t which) {
  if (which == 0) return reference_kernels();
  int v = fast::variant_count() - 1;
  while (v > 0 && !fast::variant_usable(v)) --v;
  return fast::kernels(v, which == 2);
}
void label(benchmark::State& st, const Kernels& k) {
  st.SetLabel(std::string(k.name) + (k.lanes > 1 ? ", " + std::to_string(fast::threads()) + " threads" : ", 1 thread"));
}

// The target frame: idwt of three residual channels, local affine prediction from the
// reference (16 patches), reconstruction with saturation, stitch. No entropy decoding. The work
// goes as the decoder sends it: the prediction and the channels at once when the table is threaded.
void BM_frame_P_no_entropy(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  const Kernels& k = table(st.range(1));
  const size_t area = static_cast<size_t>(f.n) * f.n;
  struct Work {
    Fixture* f;
    const Kernels* k;
    std::vector<Coef> coef[3], tmp[3];
    Planes pred, rec;
    explicit Work(Fixture& fx, const Kernels& kk) : f(&fx), k(&kk), pred(fx.n), rec(fx.n) {
      for (int c = 0; c < 3; ++c) { coef[c].resize(static_cast<size_t>(fx.n) * fx.n); tmp[c].resize(coef[c].size()); }
    }
  } w(f, k);
  const Sample* ref[3] = {f.ref.plane(0), f.ref.plane(1), f.ref.plane(2)};
  std::vector<int32_t> ctr(16 * 3);
  affine_centers(ref, f.n, 0, 4, 16, ctr.data());
  const AffineParams ap{f.affine16.data(), ctr.data(), 16, 20, 8};
  AffineRow rows[16 * 3];
  affine_fold(ap, rows);
  // Task 0 the prediction, tasks 1..3 the channels' idwt; then reconstruction and stitch.
  struct Job {
    Work* w;
    const Sample* const* ref;
    const AffineRow* rows;
    int frac;
  };
  auto task = [](void* arg, int t) {
    const Job& j = *static_cast<const Job*>(arg);
    Work& w = *j.w;
    const size_t area = w.coef[0].size();
    if (t == 0) {
      w.k->affine(j.ref, w.pred.p, area, 16, j.frac, j.rows, 16, w.f->weights.data());
      return;
    }
    const int c = t - 1;
    std::memcpy(w.coef[c].data(), w.f->coefs[c].data(), area * sizeof(Coef));
    w.k->idwt(w.coef[c].data(), w.f->n, w.f->levels, w.f->h.filter, 16, w.tmp[c].data());
  };
  auto frame = [&](Work& w) {
    Job j{&w, ref, rows, ap.frac};
    if (w.k->parallel) w.k->parallel(4, task, &j);
    else for (int t = 0; t < 4; ++t) task(&j, t);
    for (int c = 0; c < 3; ++c) w.k->reconstruct(w.pred.p[c], w.coef[c].data(), w.rec.p[c], area, 16);
    stitch(w.rec.p, f.plan);
  };
  for (auto _ : st) {
    frame(w);
    benchmark::DoNotOptimize(w.rec.p[0]);
  }
  // The fast tables must give the model's frame.
  Work m(f, reference_kernels());
  frame(m);
  for (int c = 0; c < 3; ++c)
    if (m.rec.c[c] != w.rec.c[c]) st.SkipWithError("the frame differs from the model's");
  rates(st, f.n);
  label(st, k);
}

// Entropy decoding of an I-frame cut to 4 bits/vertex x 3000 vertices (1500 bytes, 500 a channel).
void BM_entropy_decode_4bpv_3000v(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  std::vector<Coef> out(f.coefs[0].size());
  std::vector<uint8_t> work(entropy_workspace_bytes(f.n, f.levels));
  uint64_t bins = 0;
  for (auto _ : st)
    for (int c = 0; c < 3; ++c) {
      const ChannelParams cp{f.n, f.levels, 16, f.h.shifts, f.channel[c].top_plane};
      ChannelStats s;
      decode_channel(f.channel[c].bytes.data(), std::min<size_t>(500, f.channel[c].bytes.size()), cp,
                     out.data(), work.data(), work.size(), &s);
      bins += s.bins;
      benchmark::DoNotOptimize(out.data());
    }
  rates(st, f.n);
  st.counters["bins/frame"] = static_cast<double>(bins) / static_cast<double>(st.iterations());
}

// A whole P-frame through Decoder::decode_frame: parse, entropy decode, idwt, affine, stitch.
void BM_decode_frame_P_4bpv_3000v(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  const Kernels& k = table(st.range(1));
  Decoder dec(&k);
  std::vector<uint8_t> ws(dec.workspace_needed(f.h, 0));
  dec.start(f.h, 0, ws.data(), ws.size());
  Packet ip;
  parse_packet(f.stream.data() + kPacketOverhead + f.seq.size(), f.stream.size(), &ip);
  DecodedFrame out;
  dec.decode_frame(ip.payload, ip.payload_len, &out);  // the reference
  for (auto _ : st) {
    // Decoding the P-frame makes it a reference; re-seat the I-frame, untimed.
    st.PauseTiming();
    dec.reset_references();
    dec.decode_frame(ip.payload, ip.payload_len, &out);
    st.ResumeTiming();
    if (dec.decode_frame(f.p_payload.data(), f.p_payload.size(), &out) != Status::kOk) st.SkipWithError("decode");
  }
  rates(st, f.n);
  label(st, k);
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int n : {65, 129, 257}) b->Arg(n);
}
void sizes_tables(benchmark::internal::Benchmark* b) {
  for (int n : {65, 129, 257})
    for (int t : {0, 1, 2}) b->Args({n, t});
}
void sizes_patches(benchmark::internal::Benchmark* b) {
  for (int n : {65, 129, 257})
    for (int p : {1, 16}) b->Args({n, p});
}

BENCHMARK(BM_idwt)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_affine)->Apply(sizes_patches)->ArgNames({"n", "patches"})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_blend)->Apply(sizes_patches)->ArgNames({"n", "patches"})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_stitch)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_frame_P_no_entropy)->Apply(sizes_tables)->ArgNames({"n", "table"})->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_entropy_decode_4bpv_3000v)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_decode_frame_P_4bpv_3000v)->Apply(sizes_tables)->ArgNames({"n", "table"})->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
