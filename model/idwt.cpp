// gv reference model, kernel `idwt` (docs/bitstream.md §5): integer lifting with whole-sample
// symmetric extension on odd-length signals.
#include "idwt.hpp"

namespace gv {

namespace {

// Datapath limits. Synthesis clamps; analysis records whether it would have had to.
struct Range {
  int32_t lo, hi;
  bool overflow = false;
};

template <bool kAnalysis>
inline int32_t fit(int32_t v, Range& r, int32_t& ov) {
  if constexpr (kAnalysis) {
    ov |= (v < r.lo) | (v > r.hi);
    return v;
  } else {
    return v < r.lo ? r.lo : (v > r.hi ? r.hi : v);
  }
}

template <int F>
inline int32_t taps(const LiftStep& s, const Coef* const* a, size_t j) {
  int32_t acc = s.round;
  for (int k = 0; k < s.taps; ++k) acc += s.coef[k] * a[k][j];
  return acc >> s.shift;
}

// One lifting step over a line held as two arrays: tgt[i] +/-= taps(src around i).
// src has ns entries, mirrored by `ms` (whole-sample for s, half-sample for d).
// Analysis subtracts the prediction and adds the update; synthesis undoes both.
template <bool kAnalysis, bool kPredict>
inline int32_t apply(int32_t t, int32_t v) {
  if constexpr (kAnalysis == kPredict) return t - v;
  else return t + v;
}

// Vertical pass: the same lifting applied to whole grid rows (column x at x*st).
template <int F, bool kAnalysis, bool kPredict>
void cols_step(Coef* data, int n, int st, int g, Range& r, int32_t& ov) {
  constexpr LiftStep sp = kPredict ? kLiftFilters[F].predict : kLiftFilters[F].update;
  const int m = (g - 1) / 2;
  const size_t rs = static_cast<size_t>(st) * n;
  const int count = kPredict ? m : m + 1;
  for (int i = 0; i < count; ++i) {
    Coef* t = data + (kPredict ? static_cast<size_t>(2 * i + 1) : static_cast<size_t>(2 * i)) * rs;
    const Coef* a[4] = {};
    for (int k = 0; k < sp.taps; ++k) {
      const int src_row = kPredict ? 2 * mirror_s(i + sp.off[k], m) : 2 * mirror_d(i + sp.off[k], m) + 1;
      a[k] = data + static_cast<size_t>(src_row) * rs;
    }
    int32_t lov = 0;
    if (st == 1) {
      // Distinct grid rows: the target never aliases a tap row.
      Coef* __restrict tr = t;
      const Coef* __restrict a0 = a[0];
      const Coef* __restrict a1 = a[1];
      const Coef* __restrict a2 = sp.taps > 2 ? a[2] : a[0];
      const Coef* __restrict a3 = sp.taps > 3 ? a[3] : a[0];
      const int32_t lo = r.lo, hi = r.hi;
      for (int x = 0; x < g; ++x) {
        int32_t acc = sp.round + sp.coef[0] * a0[x] + sp.coef[1] * a1[x];
        if constexpr (sp.taps > 2) acc += sp.coef[2] * a2[x] + sp.coef[3] * a3[x];
        const int32_t v = apply<kAnalysis, kPredict>(tr[x], acc >> sp.shift);
        if constexpr (kAnalysis) {
          lov |= (v < lo) | (v > hi);
          tr[x] = v;
        } else {
          tr[x] = v < lo ? lo : (v > hi ? hi : v);
        }
      }
    } else {
      for (int x = 0; x < g; ++x) {
        const size_t j = static_cast<size_t>(x) * st;
        t[j] = fit<kAnalysis>(apply<kAnalysis, kPredict>(t[j], taps<F>(sp, a, j)), r, lov);
      }
    }
    ov |= lov;
  }
}

// Copies the g x g level grid (stride st) of `data` into `t` transposed, or back.
void transpose_in(const Coef* data, int n, int st, int g, Coef* __restrict t) {
  constexpr int kTile = 16;
  for (int y0 = 0; y0 < g; y0 += kTile)
    for (int x0 = 0; x0 < g; x0 += kTile) {
      const int y1 = y0 + kTile < g ? y0 + kTile : g, x1 = x0 + kTile < g ? x0 + kTile : g;
      for (int y = y0; y < y1; ++y) {
        const Coef* row = data + static_cast<size_t>(y) * st * n;
        for (int x = x0; x < x1; ++x) t[static_cast<size_t>(x) * g + y] = row[static_cast<size_t>(x) * st];
      }
    }
}
void transpose_out(Coef* data, int n, int st, int g, const Coef* __restrict t) {
  constexpr int kTile = 16;
  for (int y0 = 0; y0 < g; y0 += kTile)
    for (int x0 = 0; x0 < g; x0 += kTile) {
      const int y1 = y0 + kTile < g ? y0 + kTile : g, x1 = x0 + kTile < g ? x0 + kTile : g;
      for (int y = y0; y < y1; ++y) {
        Coef* row = data + static_cast<size_t>(y) * st * n;
        for (int x = x0; x < x1; ++x) row[static_cast<size_t>(x) * st] = t[static_cast<size_t>(x) * g + y];
      }
    }
}

// Horizontal pass over every row of the level grid: the vertical lifting on the transposed grid
// (an implementation choice; the arithmetic is the one of §5.3 either way).
template <int F, bool kAnalysis>
void rows_pass(Coef* data, int n, int st, int g, Range& r, Coef* tmp, int32_t& ov) {
  transpose_in(data, n, st, g, tmp);
  if constexpr (kAnalysis) {
    cols_step<F, true, true>(tmp, g, 1, g, r, ov);
    cols_step<F, true, false>(tmp, g, 1, g, r, ov);
  } else {
    cols_step<F, false, false>(tmp, g, 1, g, r, ov);
    cols_step<F, false, true>(tmp, g, 1, g, r, ov);
  }
  transpose_out(data, n, st, g, tmp);
}

template <int F>
void idwt_t(Coef* data, int n, int levels, Range& r, Coef* tmp) {
  int32_t ov = 0;
  for (int l = levels; l >= 1; --l) {
    const int st = 1 << (l - 1);
    const int g = ((n - 1) >> (l - 1)) + 1;
    cols_step<F, false, false>(data, n, st, g, r, ov);
    cols_step<F, false, true>(data, n, st, g, r, ov);
    rows_pass<F, false>(data, n, st, g, r, tmp, ov);
  }
}

template <int F>
bool fdwt_t(Coef* data, int n, int levels, Range& r, Coef* tmp) {
  int32_t ov = 0;
  for (int l = 1; l <= levels; ++l) {
    const int st = 1 << (l - 1);
    const int g = ((n - 1) >> (l - 1)) + 1;
    rows_pass<F, true>(data, n, st, g, r, tmp, ov);
    cols_step<F, true, true>(data, n, st, g, r, ov);
    cols_step<F, true, false>(data, n, st, g, r, ov);
  }
  return ov != 0;
}

Range datapath(int bit_depth) {
  const int32_t lim = 1 << (bit_depth + kDatapathHeadroom);
  return Range{-lim, lim - 1};
}

}  // namespace

bool grid_ok(int n, int levels) {
  if (n < kMinGrid || n > kMaxGrid || levels < 0 || levels > kMaxLevels) return false;
  const int c = (n - 1) >> levels;
  return c >= 1 && (c << levels) == n - 1;
}

void idwt(Coef* data, int n, int levels, Filter f, int bit_depth, Coef* tmp) {
  Range r = datapath(bit_depth);
  switch (f) {
    case Filter::kLeGall53: idwt_t<0>(data, n, levels, r, tmp); break;
    case Filter::kDD97: idwt_t<1>(data, n, levels, r, tmp); break;
    case Filter::kDD137: idwt_t<2>(data, n, levels, r, tmp); break;
  }
}

Status fdwt(Coef* data, int n, int levels, Filter f, int bit_depth, Coef* tmp) {
  Range r = datapath(bit_depth);
  bool ov = false;
  switch (f) {
    case Filter::kLeGall53: ov = fdwt_t<0>(data, n, levels, r, tmp); break;
    case Filter::kDD97: ov = fdwt_t<1>(data, n, levels, r, tmp); break;
    case Filter::kDD137: ov = fdwt_t<2>(data, n, levels, r, tmp); break;
  }
  return ov ? Status::kRangeOverflow : Status::kOk;
}

void lod_select(Coef* data, int n, int lod) {
  if (lod <= 0) return;
  const int m = lod_size(n, lod);
  for (int y = 0; y < m; ++y)
    for (int x = 0; x < m; ++x)
      data[static_cast<size_t>(y) * m + x] = data[(static_cast<size_t>(y) * n + x) << lod];
}

}  // namespace gv
