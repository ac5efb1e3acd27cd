// checkasm for gv, after dav1d's: every function of every fast-kernel table this CPU runs
// (fast/kernels.hpp: each instruction-set build, on one thread and threaded) against the model's
// function (model/kernels.hpp), on random inputs from a printed seed, word for word. --bench
// times each against the model in the same run.
//
//   checkasm [--seed N] [--cases N] [--bench] [--function idwt|affine|blend|reconstruct]
//
// The seed is GV_SEED's if set, else the time; a failure prints it with the function, the
// variant, the case and the first differing word, and the exit status is 1.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "fast/kernels.hpp"
#include "model/idwt.hpp"

namespace {

using namespace gv;

std::mt19937_64 rng;
int64_t uniform(int64_t lo, int64_t hi) { return std::uniform_int_distribution<int64_t>(lo, hi)(rng); }

struct Failure {
  int count = 0;
  void report(const char* fn, const Kernels& k, int variant_case, const std::string& where, int64_t want, int64_t got) {
    if (++count <= 10)
      std::printf("FAIL %s [%s%s] case %d: %s: model %lld, fast %lld\n", fn, k.name, k.lanes > 1 ? ", threaded" : "",
                  variant_case, where.c_str(), static_cast<long long>(want), static_cast<long long>(got));
  }
} failures;

std::vector<const Kernels*> tables() {
  std::vector<const Kernels*> t;
  for (int v = 0; v < fast::variant_count(); ++v) {
    if (!fast::variant_usable(v)) {
      std::printf("  %s: not run by this CPU, skipped\n", fast::variant_name(v));
      continue;
    }
    t.push_back(&fast::kernels(v, false));
    t.push_back(&fast::kernels(v, true));
  }
  return t;
}

// A value drawn mostly from [lo, hi] and sometimes at its ends, so saturation is reached.
int64_t edgy(int64_t lo, int64_t hi) {
  const int r = static_cast<int>(uniform(0, 15));
  if (r == 0) return lo;
  if (r == 1) return hi;
  return uniform(lo, hi);
}

// ---- idwt ---------------------------------------------------------------------------------------
struct Grid {
  int n, levels;
};
Grid random_grid(bool big) {
  static const Grid grids[] = {{3, 1}, {5, 2}, {9, 3}, {17, 4}, {33, 5}, {65, 6}, {13, 2}, {25, 3}, {49, 4}, {97, 5}, {129, 7}, {257, 8}};
  const int count = sizeof(grids) / sizeof(grids[0]);
  Grid g = grids[uniform(0, big ? count - 1 : count - 3)];
  g.levels = static_cast<int>(uniform(1, g.levels));
  return g;
}

int check_idwt(int cases) {
  int checked = 0;
  for (const Kernels* k : tables())
    for (int c = 0; c < cases; ++c) {
      const Grid g = random_grid(c % 4 == 0);
      const Filter f = static_cast<Filter>(uniform(0, kFilterCount - 1));
      const int bd = static_cast<int>(uniform(4, kMaxBitDepth));
      const int32_t lim = 1 << (bd + kDatapathHeadroom);
      // Coefficients of a real range (the bit depth) or of the whole datapath (saturating).
      const int64_t amp = c % 3 == 0 ? lim - 1 : (int64_t{1} << (bd - 1));
      const size_t area = static_cast<size_t>(g.n) * g.n;
      std::vector<Coef> in(area), want, got, tmp(area);
      for (auto& v : in) v = static_cast<Coef>(edgy(-amp - (c % 3 == 0), amp));
      want = in;
      got = in;
      idwt(want.data(), g.n, g.levels, f, bd, tmp.data());
      k->idwt(got.data(), g.n, g.levels, f, bd, tmp.data());
      for (size_t i = 0; i < area; ++i)
        if (want[i] != got[i]) {
          failures.report("idwt", *k, c,
                          "n " + std::to_string(g.n) + ", " + std::to_string(g.levels) + " levels, filter " +
                              std::to_string(static_cast<int>(f)) + ", B " + std::to_string(bd) + ", sample (" +
                              std::to_string(i / g.n) + ", " + std::to_string(i % g.n) + ")",
                          want[i], got[i]);
          break;
        }
      ++checked;
    }
  return checked;
}

// ---- affine and blend ---------------------------------------------------------------------------
// Weight entries as derive_weights makes them: K entries summing to 256, in any patch < patches.
std::vector<WeightEntry> random_weights(size_t samples, int patches) {
  std::vector<WeightEntry> w(samples * kWeightsPerSample);
  for (size_t i = 0; i < samples; ++i) {
    int rest = kWeightOne;
    for (int k = kWeightsPerSample - 1; k >= 0; --k) {
      const int v = k == 0 ? rest : static_cast<int>(uniform(0, uniform(0, 3) == 0 ? 0 : rest / 2));
      rest -= v;
      w[i * kWeightsPerSample + k] = WeightEntry{static_cast<uint16_t>(v), static_cast<uint8_t>(uniform(0, patches - 1)), 0};
    }
  }
  return w;
}

struct Planes {
  std::vector<Sample> c[kChannels];
  Planes(size_t n, int bd, bool random) {
    for (auto& p : c) {
      p.resize(n);
      for (auto& v : p) v = random ? static_cast<Sample>(edgy(sample_min(bd), sample_max(bd))) : 0;
    }
  }
  const Sample* in(int k, size_t off = 0) const { return c[k].data() + off; }
  Sample* out(int k) { return c[k].data(); }
};

bool compare_planes(const char* fn, const Kernels& k, int cs, const Planes& want, const Planes& got, size_t n,
                    const std::string& what) {
  for (int ch = 0; ch < kChannels; ++ch)
    for (size_t i = 0; i < n; ++i)
      if (want.c[ch][i] != got.c[ch][i]) {
        failures.report(fn, k, cs, what + ", channel " + std::to_string(ch) + ", sample " + std::to_string(i), want.c[ch][i],
                        got.c[ch][i]);
        return false;
      }
  return true;
}

int random_patches(int c) {
  static const int choice[] = {1, 4, 9, 16, 16, 25, 64};
  return choice[c % 7];
}

int check_affine(int cases) {
  int checked = 0;
  for (const Kernels* k : tables())
    for (int c = 0; c < cases; ++c) {
      const size_t n = static_cast<size_t>(uniform(1, c % 5 == 0 ? 70000 : 3000));
      const int bd = static_cast<int>(uniform(4, kMaxBitDepth));
      const int frac = static_cast<int>(uniform(kMinAffineFrac, kMaxAffineFrac));
      const bool global = c % 6 == 0;
      const int patches = global ? 1 : random_patches(c);
      // Coefficients within the syntax's ranges; now and then beyond them, which the fast path
      // hands to the model.
      const bool wild = c % 11 == 5;
      std::vector<AffineRow> rows(static_cast<size_t>(patches) * kChannels);
      const int64_t amax = wild ? (int64_t{1} << 40) : (int64_t{1} << (frac + 4)) - 1;
      for (auto& r : rows) {
        r.a0 = edgy(-amax, amax);
        r.a1 = edgy(-amax, amax);
        r.a2 = edgy(-amax, amax);
        r.b = edgy(-(int64_t{1} << (frac + 20)), int64_t{1} << (frac + 20));
      }
      const Planes ref(n, bd, true);
      const std::vector<WeightEntry> w = random_weights(n, patches);
      Planes want(n, bd, false), got(n, bd, false);
      const Sample* r[kChannels] = {ref.in(0), ref.in(1), ref.in(2)};
      Sample* wo[kChannels] = {want.out(0), want.out(1), want.out(2)};
      Sample* go[kChannels] = {got.out(0), got.out(1), got.out(2)};
      affine_rows(r, wo, n, bd, frac, rows.data(), global ? nullptr : w.data());
      k->affine(r, go, n, bd, frac, rows.data(), patches, global ? nullptr : w.data());
      compare_planes("affine", *k, c, want, got, n,
                     std::to_string(n) + " samples, " + std::to_string(patches) + " patches, F " + std::to_string(frac));
      ++checked;
    }
  return checked;
}

int check_blend(int cases) {
  int checked = 0;
  for (const Kernels* k : tables())
    for (int c = 0; c < cases; ++c) {
      const size_t n = static_cast<size_t>(uniform(1, c % 5 == 0 ? 70000 : 3000));
      const int bd = static_cast<int>(uniform(4, kMaxBitDepth));
      const int frac = static_cast<int>(uniform(kMinBlendFrac, kMaxBlendFrac));
      const bool global = c % 6 == 0;
      const int patches = global ? 1 : random_patches(c);
      const bool wild = c % 11 == 5;
      std::vector<BlendRow> rows(static_cast<size_t>(patches) * kChannels);
      const int64_t amax = wild ? (int64_t{1} << 40) : (int64_t{1} << (frac + 2)) - 1;
      for (auto& r : rows) {
        r.alpha = edgy(-amax, amax);
        r.beta = edgy(-amax, amax);
        r.b = edgy(-(int64_t{1} << (frac + 18)), int64_t{1} << (frac + 18));
      }
      const Planes p0(n, bd, true), p1(n, bd, true);
      const std::vector<WeightEntry> w = random_weights(n, patches);
      Planes want(n, bd, false), got = p0;  // out = p0, as the decoder calls it
      const Sample* a[kChannels] = {p0.in(0), p0.in(1), p0.in(2)};
      const Sample* z[kChannels] = {p1.in(0), p1.in(1), p1.in(2)};
      const Sample* ga[kChannels] = {got.in(0), got.in(1), got.in(2)};
      Sample* wo[kChannels] = {want.out(0), want.out(1), want.out(2)};
      Sample* go[kChannels] = {got.out(0), got.out(1), got.out(2)};
      blend_rows(a, z, wo, n, bd, frac, rows.data(), global ? nullptr : w.data());
      k->blend(ga, z, go, n, bd, frac, rows.data(), patches, global ? nullptr : w.data());
      compare_planes("blend", *k, c, want, got, n,
                     std::to_string(n) + " samples, " + std::to_string(patches) + " patches, F " + std::to_string(frac));
      ++checked;
    }
  return checked;
}

int check_reconstruct(int cases) {
  int checked = 0;
  for (const Kernels* k : tables())
    for (int c = 0; c < cases; ++c) {
      const size_t n = static_cast<size_t>(uniform(1, c % 5 == 0 ? 70000 : 3000));
      const int bd = static_cast<int>(uniform(4, kMaxBitDepth));
      const bool intra = c % 4 == 0;
      std::vector<Sample> pred(n), want(n), got(n);
      std::vector<Coef> res(n);
      const int32_t lim = 1 << (bd + kDatapathHeadroom);
      for (size_t i = 0; i < n; ++i) {
        pred[i] = static_cast<Sample>(edgy(sample_min(bd), sample_max(bd)));
        res[i] = static_cast<Coef>(edgy(-lim, lim - 1));
      }
      reconstruct(intra ? nullptr : pred.data(), res.data(), want.data(), n, bd);
      k->reconstruct(intra ? nullptr : pred.data(), res.data(), got.data(), n, bd);
      for (size_t i = 0; i < n; ++i)
        if (want[i] != got[i]) {
          failures.report("reconstruct", *k, c, std::to_string(n) + " samples, sample " + std::to_string(i), want[i], got[i]);
          break;
        }
      ++checked;
    }
  return checked;
}

// ---- bench --------------------------------------------------------------------------------------
template <class F>
double micros(F&& f) {
  // Best of 5 rounds of enough calls to take ~50 ms.
  using clk = std::chrono::steady_clock;
  int reps = 1;
  for (;;) {
    const auto t0 = clk::now();
    for (int i = 0; i < reps; ++i) f();
    const double us = std::chrono::duration<double, std::micro>(clk::now() - t0).count();
    if (us > 50000 || reps > (1 << 20)) break;
    reps *= 2;
  }
  double best = 1e30;
  for (int round = 0; round < 5; ++round) {
    const auto t0 = clk::now();
    for (int i = 0; i < reps; ++i) f();
    best = std::min(best, std::chrono::duration<double, std::micro>(clk::now() - t0).count() / reps);
  }
  return best;
}

void bench() {
  const int n = 257, levels = 8, bd = 16, patches = 16;
  const size_t area = static_cast<size_t>(n) * n;
  std::vector<Coef> coef(area), work(area), tmp(area);
  for (auto& v : coef) v = static_cast<Coef>(uniform(-2000, 2000));
  const Planes ref(area, bd, true), p1(area, bd, true);
  Planes out(area, bd, false);
  const std::vector<WeightEntry> w = random_weights(area, patches);
  std::vector<AffineRow> arows(patches * kChannels);
  std::vector<BlendRow> brows(patches * kChannels);
  for (auto& r : arows) r = AffineRow{(1 << 20) - 3, 5, -7, int64_t{1} << 19};
  for (auto& r : brows) r = BlendRow{1 << 13, 1 << 13, int64_t{1} << 13};
  const Sample* r[kChannels] = {ref.in(0), ref.in(1), ref.in(2)};
  const Sample* z[kChannels] = {p1.in(0), p1.in(1), p1.in(2)};
  Sample* o[kChannels] = {out.out(0), out.out(1), out.out(2)};
  std::printf("\n%-34s %12s %12s %8s   (257x257, 3 channels where a kernel takes them, %d threads)\n", "function [variant]",
              "model us", "fast us", "speedup", fast::threads());
  for (const Kernels* k : tables()) {
    const Kernels& m = reference_kernels();
    auto row = [&](const char* fn, double base, double fast) {
      std::printf("%-34s %12.1f %12.1f %7.2fx\n", (std::string(fn) + " [" + k->name + (k->lanes > 1 ? ", threaded]" : "]")).c_str(),
                  base, fast, base / fast);
    };
    auto idwt_of = [&](const Kernels& t) {
      return micros([&] {
        std::memcpy(work.data(), coef.data(), area * sizeof(Coef));
        t.idwt(work.data(), n, levels, Filter::kDD137, bd, tmp.data());
      });
    };
    row("idwt 13/7, 1 channel", idwt_of(m), idwt_of(*k));
    auto affine_of = [&](const Kernels& t) { return micros([&] { t.affine(r, o, area, bd, 20, arows.data(), patches, w.data()); }); };
    row("affine, 16 patches", affine_of(m), affine_of(*k));
    auto blend_of = [&](const Kernels& t) { return micros([&] { t.blend(r, z, o, area, bd, 14, brows.data(), patches, w.data()); }); };
    row("blend, 16 patches", blend_of(m), blend_of(*k));
    auto rec_of = [&](const Kernels& t) { return micros([&] { t.reconstruct(ref.in(0), coef.data(), o[0], area, bd); }); };
    row("reconstruct, 1 channel", rec_of(m), rec_of(*k));
  }
}

}  // namespace

int main(int argc, char** argv) {
  uint64_t seed = std::chrono::steady_clock::now().time_since_epoch().count() % 1000000;
  if (const char* e = std::getenv("GV_SEED")) seed = std::strtoull(e, nullptr, 10);
  int cases = 200;
  bool run_bench = false;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seed" && i + 1 < argc) seed = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--cases" && i + 1 < argc) cases = std::atoi(argv[++i]);
    else if (a == "--bench") run_bench = true;
    else if (a == "--function" && i + 1 < argc) only = argv[++i];
    else if (a == "--threads" && i + 1 < argc) fast::set_threads(std::atoi(argv[++i]));
    else {
      std::printf("usage: checkasm [--seed N] [--cases N] [--bench] [--threads N] [--function idwt|affine|blend|reconstruct]\n"
                  "Checks every fast kernel this CPU runs against the model on random inputs; --bench times both.\n");
      return a == "--help" || a == "-h" ? 0 : 2;
    }
  }
  rng.seed(seed);
  std::printf("checkasm: seed %llu, %d cases a function and variant\n", static_cast<unsigned long long>(seed), cases);
  struct Fn {
    const char* name;
    int (*check)(int);
  } fns[] = {{"idwt", check_idwt}, {"affine", check_affine}, {"blend", check_blend}, {"reconstruct", check_reconstruct}};
  for (const Fn& f : fns) {
    if (!only.empty() && only != f.name) continue;
    const int before = failures.count;
    const int n = f.check(cases);
    std::printf("  %-12s %s (%d checks)\n", f.name, failures.count == before ? "ok" : "FAILED", n);
  }
  if (failures.count) {
    std::printf("checkasm: %d failures (seed %llu)\n", failures.count, static_cast<unsigned long long>(seed));
    return 1;
  }
  if (run_bench) bench();
  return 0;
}
