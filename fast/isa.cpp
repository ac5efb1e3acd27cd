// gv fast kernels, one instruction set's build. This file is compiled once per instruction set
// (fast/CMakeLists.txt) with GV_FAST_ISA naming it, so the same source gives a baseline build
// and an AVX-512 build side by side, and fast/kernels.cpp picks the best one the CPU runs.
//
// Every function computes exactly the words of its model twin (model/idwt.cpp, affine.cpp,
// blend.cpp, kernels.cpp); tests/checkasm/checkasm.cpp checks each against it on random input.
#include "fast/isa.hpp"

#include <cstring>

#include "model/idwt.hpp"

#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512VL__)
#include <immintrin.h>
#define GV_FAST_AVX512 1
#endif

namespace gv::fast::GV_FAST_ISA {

namespace {

inline int32_t clampi(int32_t v, int32_t lo, int32_t hi) { return v < lo ? lo : (v > hi ? hi : v); }

// ---- idwt -------------------------------------------------------------------------------------
// The model lifts the level grid where it lies (stride 2^(l-1)) and transposes it for the
// horizontal pass. Here every level is lifted as a contiguous g x g grid (the finest in place,
// the coarser ones gathered into tmp and scattered back), the vertical steps as whole-row vector
// operations and the horizontal ones on each row split into its s and d halves, padded by the
// same symmetric extension. One channel is one task: the decoder runs the channels at once.
// (Splitting a channel's passes into tasks was measured slower on 2 cores: the barriers between
// steps cost more than they save.)

// One vertical lifting step of synthesis, whole rows: its targets i0 .. i1-1 (the d rows 2i+1
// of the prediction, the s rows 2i of the update) of a contiguous grid.
template <int F, bool kPredict>
void vstep(Coef* grid, size_t stride, int g, int i0, int i1, int32_t lo, int32_t hi) {
  constexpr LiftStep sp = kPredict ? kLiftFilters[F].predict : kLiftFilters[F].update;
  const int m = (g - 1) / 2;
  const int x0 = 0, x1 = g;
  for (int i = i0; i < i1; ++i) {
    Coef* __restrict t = grid + static_cast<size_t>(kPredict ? 2 * i + 1 : 2 * i) * stride;
    const Coef* a[4] = {};
    for (int k = 0; k < sp.taps; ++k) {
      const int row = kPredict ? 2 * mirror_s(i + sp.off[k], m) : 2 * mirror_d(i + sp.off[k], m) + 1;
      a[k] = grid + static_cast<size_t>(row) * stride;
    }
    const Coef* __restrict a0 = a[0];
    const Coef* __restrict a1 = a[1];
    const Coef* __restrict a2 = sp.taps > 2 ? a[2] : a[0];
    const Coef* __restrict a3 = sp.taps > 3 ? a[3] : a[0];
    for (int x = x0; x < x1; ++x) {
      int32_t acc = sp.round + sp.coef[0] * a0[x] + sp.coef[1] * a1[x];
      if constexpr (sp.taps > 2) acc += sp.coef[2] * a2[x] + sp.coef[3] * a3[x];
      // Synthesis undoes analysis: the update is subtracted, the prediction added.
      t[x] = clampi(kPredict ? t[x] + (acc >> sp.shift) : t[x] - (acc >> sp.shift), lo, hi);
    }
  }
}

constexpr int kPad = 4;  // symmetric extension each side: the taps reach 2 past either end

// The horizontal synthesis of a row of g samples, in two halves: split the row into its s and d
// samples and lift the update (half 1), then lift the prediction and interleave them back
// (half 2). A task runs half 1 of row y before half 2 of row y - 1, so the prediction's
// unaligned loads of s never wait on the update's stores of it still in flight (a
// store-to-load forwarding stall that otherwise costs a third of this pass).
struct RowHalves {
  Coef sb[(kMaxGrid + 1) / 2 + 2 * kPad], db[(kMaxGrid + 1) / 2 + 2 * kPad];
  Coef* s() { return sb + kPad; }
  Coef* d() { return db + kPad; }
};

template <int F>
void hrow_update(const Coef* row, int g, int32_t lo, int32_t hi, RowHalves& h) {
  constexpr LiftStep up = kLiftFilters[F].update;
  const int m = (g - 1) / 2;  // m + 1 s samples (even positions), m d samples (odd)
  Coef* __restrict s = h.s();
  Coef* __restrict d = h.d();
  for (int i = 0; i <= m; ++i) s[i] = row[2 * i];
  for (int i = 0; i < m; ++i) d[i] = row[2 * i + 1];
  for (int j = 1; j <= kPad; ++j) {
    d[-j] = d[mirror_d(-j, m)];
    d[m - 1 + j] = d[mirror_d(m - 1 + j, m)];
  }
  for (int i = 0; i <= m; ++i) {
    int32_t acc = up.round + up.coef[0] * d[i + up.off[0]] + up.coef[1] * d[i + up.off[1]];
    if constexpr (up.taps > 2) acc += up.coef[2] * d[i + up.off[2]] + up.coef[3] * d[i + up.off[3]];
    s[i] = clampi(s[i] - (acc >> up.shift), lo, hi);
  }
  for (int j = 1; j <= kPad; ++j) {
    s[-j] = s[mirror_s(-j, m)];
    s[m + j] = s[mirror_s(m + j, m)];
  }
}

template <int F>
void hrow_predict(Coef* row, int g, int32_t lo, int32_t hi, RowHalves& h) {
  constexpr LiftStep pr = kLiftFilters[F].predict;
  const int m = (g - 1) / 2;
  const Coef* __restrict s = h.s();
  Coef* __restrict d = h.d();
  for (int i = 0; i < m; ++i) {
    int32_t acc = pr.round + pr.coef[0] * s[i + pr.off[0]] + pr.coef[1] * s[i + pr.off[1]];
    if constexpr (pr.taps > 2) acc += pr.coef[2] * s[i + pr.off[2]] + pr.coef[3] * s[i + pr.off[3]];
    d[i] = clampi(d[i] + (acc >> pr.shift), lo, hi);
  }
  for (int i = 0; i < m; ++i) {
    row[2 * i] = s[i];
    row[2 * i + 1] = d[i];
  }
  row[2 * m] = s[m];
}

// Rows [y0, y1) of a level grid.
template <int F>
void hrows(Coef* grid, size_t stride, int g, int y0, int y1, int32_t lo, int32_t hi) {
  RowHalves h[2];
  for (int y = y0; y < y1; ++y) {
    hrow_update<F>(grid + static_cast<size_t>(y) * stride, g, lo, hi, h[y & 1]);
    if (y > y0) hrow_predict<F>(grid + static_cast<size_t>(y - 1) * stride, g, lo, hi, h[(y - 1) & 1]);
  }
  if (y1 > y0) hrow_predict<F>(grid + static_cast<size_t>(y1 - 1) * stride, g, lo, hi, h[(y1 - 1) & 1]);
}

template <int F>
void idwt_t(Coef* data, int n, int levels, int32_t lo, int32_t hi, Coef* tmp) {
  for (int l = levels; l >= 1; --l) {
    const int st = 1 << (l - 1);
    const int g = ((n - 1) >> (l - 1)) + 1;
    Coef* grid = st == 1 ? data : tmp;
    const size_t stride = st == 1 ? static_cast<size_t>(n) : static_cast<size_t>(g);
    if (st > 1)
      for (int y = 0; y < g; ++y) {
        const Coef* src = data + static_cast<size_t>(y) * st * n;
        Coef* dst = tmp + static_cast<size_t>(y) * g;
        for (int x = 0; x < g; ++x) dst[x] = src[static_cast<size_t>(x) * st];
      }
    const int m = (g - 1) / 2;
    vstep<F, false>(grid, stride, g, 0, m + 1, lo, hi);
    vstep<F, true>(grid, stride, g, 0, m, lo, hi);
    hrows<F>(grid, stride, g, 0, g, lo, hi);
    if (st > 1)
      for (int y = 0; y < g; ++y) {
        Coef* dst = data + static_cast<size_t>(y) * st * n;
        const Coef* src = tmp + static_cast<size_t>(y) * g;
        for (int x = 0; x < g; ++x) dst[static_cast<size_t>(x) * st] = src[x];
      }
  }
}

#if GV_FAST_AVX512
// ---- affine and blend with AVX-512 --------------------------------------------------------------
// Eight samples a vector, in double precision used as exact integer arithmetic: with
// |a| < 2^31, |x| <= 2^15 and |b| < 2^50 (checked per call, rows_exact) every product is below
// 2^46 and every partial sum of  a0 x0 + a1 x1 + a2 x2 + b  below 2^51 < 2^53, so each fused
// multiply-add is exact, the scaling by 2^-F is exact, and floor() of it is the model's >> F.
// The weighted sum  128 + sum_k W_k y_k  is below 2^8 * 2^15 * 4 + 128 < 2^26, also exact.
// Each lane looks its patch's row up in tables of 16 entries (two registers, vpermt2pd), so this
// path takes at most 16 patches; more fall back to the model.

constexpr int kTable = 16;
constexpr double kExactA = 2147483647.0;        // |a| < 2^31
constexpr double kExactB = 1125899906842624.0;  // |b| < 2^50

bool exact(int64_t v, double bound) {
  const double d = static_cast<double>(v);
  return d < bound && d > -bound;
}

struct Table {  // one coefficient of one channel for patches 0..15: lanes 0..7 and 8..15
  __m512d lo, hi;
  __m512d at(__m512i patch) const { return _mm512_permutex2var_pd(lo, patch, hi); }
};
Table table(const double* v) { return Table{_mm512_loadu_pd(v), _mm512_loadu_pd(v + 8)}; }

// The K = 4 entries of eight consecutive samples (128 bytes): for entry k, each sample's patch as
// a 64-bit lane index and its weight as a double.
struct Entries {
  __m512i w0, w1;
  explicit Entries(const WeightEntry* w)
      : w0(_mm512_loadu_si512(reinterpret_cast<const void*>(w))),
        w1(_mm512_loadu_si512(reinterpret_cast<const void*>(w + 16))) {}
  void slot(int k, __m512i* patch, __m512d* weight) const {
    const __m512i idx = _mm512_add_epi32(_mm512_setr_epi32(0, 4, 8, 12, 16, 20, 24, 28, 0, 4, 8, 12, 16, 20, 24, 28),
                                         _mm512_set1_epi32(k));
    // Entries of both halves: 32-bit words {weight:16, patch:8, reserved:8}, little-endian.
    const __m256i e = _mm512_castsi512_si256(_mm512_permutex2var_epi32(w0, idx, w1));
    *weight = _mm512_cvtepi32_pd(_mm256_and_si256(e, _mm256_set1_epi32(0xffff)));
    *patch = _mm512_cvtepu32_epi64(_mm256_and_si256(_mm256_srli_epi32(e, 16), _mm256_set1_epi32(0xff)));
  }
};

__m512d load8(const Sample* p) { return _mm512_cvtepi32_pd(_mm256_cvtepi16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)))); }

// (acc + 128) >> 8 of eight exact integer lanes, stored as samples.
void store8(Sample* o, __m512d acc) {
  const __m256i v = _mm256_srai_epi32(_mm256_add_epi32(_mm512_cvtpd_epi32(acc), _mm256_set1_epi32(kWeightOne / 2)), kWeightShift);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(o), _mm256_cvtepi32_epi16(v));
}

// floor(t * 2^-F) clamped to [lo, hi].
__m512d shift_clamp(__m512d t, __m512d scale, __m512d lo, __m512d hi) {
  const __m512d y = _mm512_roundscale_pd(_mm512_mul_pd(t, scale), _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
  return _mm512_min_pd(_mm512_max_pd(y, lo), hi);
}

bool affine512(const Sample* const ref[kChannels], Sample* const out[kChannels], size_t samples, int bit_depth,
               int frac, const AffineRow* rows, int patches, const WeightEntry* weights) {
  if (patches > kTable) return false;
  const int used = weights ? patches : 1;
  alignas(64) double t[kChannels][4][kTable] = {};
  for (int p = 0; p < used; ++p)
    for (int c = 0; c < kChannels; ++c) {
      const AffineRow& r = rows[p * kChannels + c];
      if (!exact(r.a0, kExactA) || !exact(r.a1, kExactA) || !exact(r.a2, kExactA) || !exact(r.b, kExactB)) return false;
      t[c][0][p] = static_cast<double>(r.a0);
      t[c][1][p] = static_cast<double>(r.a1);
      t[c][2][p] = static_cast<double>(r.a2);
      t[c][3][p] = static_cast<double>(r.b);
    }
  const __m512d scale = _mm512_set1_pd(1.0 / static_cast<double>(int64_t{1} << frac));
  const __m512d lo = _mm512_set1_pd(sample_min(bit_depth)), hi = _mm512_set1_pd(sample_max(bit_depth));
  const size_t body = samples & ~size_t{7};
  if (!weights) {
    __m512d a[kChannels][4];
    for (int c = 0; c < kChannels; ++c)
      for (int j = 0; j < 4; ++j) a[c][j] = _mm512_set1_pd(t[c][j][0]);
    for (size_t i = 0; i < body; i += 8) {
      const __m512d x0 = load8(ref[0] + i), x1 = load8(ref[1] + i), x2 = load8(ref[2] + i);
      for (int c = 0; c < kChannels; ++c) {
        const __m512d v = _mm512_fmadd_pd(a[c][0], x0, _mm512_fmadd_pd(a[c][1], x1, _mm512_fmadd_pd(a[c][2], x2, a[c][3])));
        const __m256i y = _mm512_cvtpd_epi32(shift_clamp(v, scale, lo, hi));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out[c] + i), _mm256_cvtepi32_epi16(y));
      }
    }
  } else {
    Table tab[kChannels][4];
    for (int c = 0; c < kChannels; ++c)
      for (int j = 0; j < 4; ++j) tab[c][j] = table(t[c][j]);
    for (size_t i = 0; i < body; i += 8) {
      const __m512d x0 = load8(ref[0] + i), x1 = load8(ref[1] + i), x2 = load8(ref[2] + i);
      const Entries e(weights + i * kWeightsPerSample);
      __m512d acc[kChannels] = {_mm512_setzero_pd(), _mm512_setzero_pd(), _mm512_setzero_pd()};
      for (int k = 0; k < kWeightsPerSample; ++k) {
        __m512i p;
        __m512d w;
        e.slot(k, &p, &w);
        for (int c = 0; c < kChannels; ++c) {
          const __m512d v = _mm512_fmadd_pd(
              tab[c][0].at(p), x0, _mm512_fmadd_pd(tab[c][1].at(p), x1, _mm512_fmadd_pd(tab[c][2].at(p), x2, tab[c][3].at(p))));
          acc[c] = _mm512_fmadd_pd(w, shift_clamp(v, scale, lo, hi), acc[c]);
        }
      }
      for (int c = 0; c < kChannels; ++c) store8(out[c] + i, acc[c]);
    }
  }
  if (body < samples) {  // the last samples, by the model
    const Sample* r[kChannels] = {ref[0] + body, ref[1] + body, ref[2] + body};
    Sample* o[kChannels] = {out[0] + body, out[1] + body, out[2] + body};
    gv::affine_rows(r, o, samples - body, bit_depth, frac, rows, weights ? weights + body * kWeightsPerSample : nullptr);
  }
  return true;
}

bool blend512(const Sample* const p0[kChannels], const Sample* const p1[kChannels], Sample* const out[kChannels],
              size_t samples, int bit_depth, int frac, const BlendRow* rows, int patches, const WeightEntry* weights) {
  if (patches > kTable) return false;
  const int used = weights ? patches : 1;
  alignas(64) double t[kChannels][3][kTable] = {};
  for (int p = 0; p < used; ++p)
    for (int c = 0; c < kChannels; ++c) {
      const BlendRow& r = rows[p * kChannels + c];
      if (!exact(r.alpha, kExactA) || !exact(r.beta, kExactA) || !exact(r.b, kExactB)) return false;
      t[c][0][p] = static_cast<double>(r.alpha);
      t[c][1][p] = static_cast<double>(r.beta);
      t[c][2][p] = static_cast<double>(r.b);
    }
  const __m512d scale = _mm512_set1_pd(1.0 / static_cast<double>(int64_t{1} << frac));
  const __m512d lo = _mm512_set1_pd(sample_min(bit_depth)), hi = _mm512_set1_pd(sample_max(bit_depth));
  const size_t body = samples & ~size_t{7};
  // out[c] may be p0[c]: each block of eight reads its inputs before it writes.
  if (!weights) {
    for (int c = 0; c < kChannels; ++c) {
      const __m512d al = _mm512_set1_pd(t[c][0][0]), be = _mm512_set1_pd(t[c][1][0]), b = _mm512_set1_pd(t[c][2][0]);
      for (size_t i = 0; i < body; i += 8) {
        const __m512d v = _mm512_fmadd_pd(al, load8(p0[c] + i), _mm512_fmadd_pd(be, load8(p1[c] + i), b));
        const __m256i y = _mm512_cvtpd_epi32(shift_clamp(v, scale, lo, hi));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out[c] + i), _mm256_cvtepi32_epi16(y));
      }
    }
  } else {
    Table tab[kChannels][3];
    for (int c = 0; c < kChannels; ++c)
      for (int j = 0; j < 3; ++j) tab[c][j] = table(t[c][j]);
    for (size_t i = 0; i < body; i += 8) {
      const Entries e(weights + i * kWeightsPerSample);
      __m512d v0[kChannels], v1[kChannels], acc[kChannels];
      for (int c = 0; c < kChannels; ++c) {
        v0[c] = load8(p0[c] + i);
        v1[c] = load8(p1[c] + i);
        acc[c] = _mm512_setzero_pd();
      }
      for (int k = 0; k < kWeightsPerSample; ++k) {
        __m512i p;
        __m512d w;
        e.slot(k, &p, &w);
        for (int c = 0; c < kChannels; ++c) {
          const __m512d v = _mm512_fmadd_pd(tab[c][0].at(p), v0[c], _mm512_fmadd_pd(tab[c][1].at(p), v1[c], tab[c][2].at(p)));
          acc[c] = _mm512_fmadd_pd(w, shift_clamp(v, scale, lo, hi), acc[c]);
        }
      }
      for (int c = 0; c < kChannels; ++c) store8(out[c] + i, acc[c]);
    }
  }
  if (body < samples) {
    const Sample* a[kChannels] = {p0[0] + body, p0[1] + body, p0[2] + body};
    const Sample* z[kChannels] = {p1[0] + body, p1[1] + body, p1[2] + body};
    Sample* o[kChannels] = {out[0] + body, out[1] + body, out[2] + body};
    gv::blend_rows(a, z, o, samples - body, bit_depth, frac, rows, weights ? weights + body * kWeightsPerSample : nullptr);
  }
  return true;
}
#endif

}  // namespace

const char* name() {
#if GV_FAST_AVX512
  return "avx512";
#else
  return "generic";
#endif
}

bool usable() {
#if GV_FAST_AVX512
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl");
#else
  return true;
#endif
}

void idwt(Coef* data, int n, int levels, Filter f, int bit_depth, Coef* tmp) {
  const int32_t lim = 1 << (bit_depth + kDatapathHeadroom);
  switch (f) {
    case Filter::kLeGall53: idwt_t<0>(data, n, levels, -lim, lim - 1, tmp); break;
    case Filter::kDD97: idwt_t<1>(data, n, levels, -lim, lim - 1, tmp); break;
    case Filter::kDD137: idwt_t<2>(data, n, levels, -lim, lim - 1, tmp); break;
  }
}

void affine(const Sample* const ref[kChannels], Sample* const out[kChannels], size_t samples, int bit_depth, int frac,
            const AffineRow* rows, int patches, const WeightEntry* weights) {
#if GV_FAST_AVX512
  if (affine512(ref, out, samples, bit_depth, frac, rows, patches, weights)) return;
#else
  (void)patches;
#endif
  gv::affine_rows(ref, out, samples, bit_depth, frac, rows, weights);
}

void blend(const Sample* const p0[kChannels], const Sample* const p1[kChannels], Sample* const out[kChannels],
           size_t samples, int bit_depth, int frac, const BlendRow* rows, int patches, const WeightEntry* weights) {
#if GV_FAST_AVX512
  if (blend512(p0, p1, out, samples, bit_depth, frac, rows, patches, weights)) return;
#else
  (void)patches;
#endif
  gv::blend_rows(p0, p1, out, samples, bit_depth, frac, rows, weights);
}

void reconstruct(const Sample* pred, const Coef* res, Sample* out, size_t samples, int bit_depth) {
  const int32_t lo = sample_min(bit_depth), hi = sample_max(bit_depth);
  if (pred) {
    for (size_t i = 0; i < samples; ++i) out[i] = static_cast<Sample>(clampi(pred[i] + res[i], lo, hi));
  } else {
    for (size_t i = 0; i < samples; ++i) out[i] = static_cast<Sample>(clampi(res[i], lo, hi));
  }
}

}  // namespace gv::fast::GV_FAST_ISA
