// gv reference model, kernel `idwt` (docs/bitstream.md §5): integer lifting with whole-sample
// symmetric extension on odd-length signals.
#include "idwt.hpp"

namespace gv {

namespace {

// One lifting step: target[i] +/-= (sum_k coef[k] * source[i + off[k]] + round) >> shift.
struct Step {
  int taps;
  int off[4];
  int coef[4];
  int round;
  int shift;
};
struct FilterDef {
  Step predict;  // on s, updates d (subtracted in analysis)
  Step update;   // on d, updates s (added in analysis)
};

// Filter taps. LeGall 5/3 (JPEG 2000 reversible); Deslauriers-Dubuc 9/7 and 13/7 as in Dirac
// (BBC Dirac specification 2.2, section 15.4.4). All have unit DC gain and integer taps.
constexpr FilterDef kFilters[kFilterCount] = {
    // 5/3: d -= (s[i] + s[i+1]) >> 1;  s += (d[i-1] + d[i] + 2) >> 2
    {{2, {0, 1, 0, 0}, {1, 1, 0, 0}, 0, 1}, {2, {-1, 0, 0, 0}, {1, 1, 0, 0}, 2, 2}},
    // DD 9/7: d -= (-s[i-1] + 9 s[i] + 9 s[i+1] - s[i+2] + 8) >> 4;  s += (d[i-1] + d[i] + 2) >> 2
    {{4, {-1, 0, 1, 2}, {-1, 9, 9, -1}, 8, 4}, {2, {-1, 0, 0, 0}, {1, 1, 0, 0}, 2, 2}},
    // DD 13/7: predict as 9/7;  s += (-d[i-2] + 9 d[i-1] + 9 d[i] - d[i+1] + 16) >> 5
    {{4, {-1, 0, 1, 2}, {-1, 9, 9, -1}, 8, 4}, {4, {-2, -1, 0, 1}, {-1, 9, 9, -1}, 16, 5}},
};

// Whole-sample symmetric index into s[0..m] (m >= 1): period 2m, reflect about 0 and m.
inline int mirror_s(int i, int m) {
  const int p = 2 * m;
  i %= p;
  if (i < 0) i += p;
  return i > m ? p - i : i;
}
// Half-sample symmetric index into d[0..m-1]: d[-1] = d[0], d[m] = d[m-1]; period 2m.
inline int mirror_d(int i, int m) {
  const int p = 2 * m;
  i %= p;
  if (i < 0) i += p;
  return i >= m ? p - 1 - i : i;
}

struct Range {
  int32_t lo, hi;
  bool overflow = false;
  int32_t fit(int32_t v) {
    if (v < lo) { overflow = true; return lo; }
    if (v > hi) { overflow = true; return hi; }
    return v;
  }
};

// Lifting on a deinterleaved line: s = line[0..m], d = line[m+1..2m].
// dir = +1 analysis, -1 synthesis.
void lift_line(Coef* line, int m, const FilterDef& f, int dir, Range& r) {
  Coef* s = line;
  Coef* d = line + m + 1;
  auto predict = [&](int i) {
    int32_t acc = f.predict.round;
    for (int k = 0; k < f.predict.taps; ++k)
      acc += f.predict.coef[k] * s[mirror_s(i + f.predict.off[k], m)];
    return acc >> f.predict.shift;
  };
  auto update = [&](int i) {
    int32_t acc = f.update.round;
    for (int k = 0; k < f.update.taps; ++k)
      acc += f.update.coef[k] * d[mirror_d(i + f.update.off[k], m)];
    return acc >> f.update.shift;
  };
  if (dir > 0) {
    for (int i = 0; i < m; ++i) d[i] = r.fit(d[i] - predict(i));
    for (int i = 0; i <= m; ++i) s[i] = r.fit(s[i] + update(i));
  } else {
    for (int i = 0; i <= m; ++i) s[i] = r.fit(s[i] - update(i));
    for (int i = 0; i < m; ++i) d[i] = r.fit(d[i] + predict(i));
  }
}

// Horizontal pass over every row of the level grid (row stride st*n, column stride st).
void rows_pass(Coef* data, int n, int st, int g, const FilterDef& f, int dir, Range& r, Coef* tmp) {
  const int m = (g - 1) / 2;
  for (int y = 0; y < g; ++y) {
    Coef* row = data + static_cast<size_t>(y) * st * n;
    for (int i = 0; i <= m; ++i) tmp[i] = row[2 * i * st];
    for (int i = 0; i < m; ++i) tmp[m + 1 + i] = row[(2 * i + 1) * st];
    lift_line(tmp, m, f, dir, r);
    for (int i = 0; i <= m; ++i) row[2 * i * st] = tmp[i];
    for (int i = 0; i < m; ++i) row[(2 * i + 1) * st] = tmp[m + 1 + i];
  }
}

// Vertical pass: the same lifting, applied to whole grid rows at once (column j at j*st).
void cols_pass(Coef* data, int n, int st, int g, const FilterDef& f, int dir, Range& r) {
  const int m = (g - 1) / 2;
  const size_t rs = static_cast<size_t>(st) * n;  // one grid row
  auto srow = [&](int i) { return data + static_cast<size_t>(2 * mirror_s(i, m)) * rs; };
  auto drow = [&](int i) { return data + static_cast<size_t>(2 * mirror_d(i, m) + 1) * rs; };
  auto do_predict = [&](int sign) {
    const Step& p = f.predict;
    for (int i = 0; i < m; ++i) {
      Coef* t = drow(i);
      const Coef* a[4];
      for (int k = 0; k < p.taps; ++k) a[k] = srow(i + p.off[k]);
      for (int x = 0; x < g; ++x) {
        const size_t j = static_cast<size_t>(x) * st;
        int32_t acc = p.round;
        for (int k = 0; k < p.taps; ++k) acc += p.coef[k] * a[k][j];
        t[j] = r.fit(t[j] + sign * (acc >> p.shift));
      }
    }
  };
  auto do_update = [&](int sign) {
    const Step& u = f.update;
    for (int i = 0; i <= m; ++i) {
      Coef* t = srow(i);
      const Coef* a[4];
      for (int k = 0; k < u.taps; ++k) a[k] = drow(i + u.off[k]);
      for (int x = 0; x < g; ++x) {
        const size_t j = static_cast<size_t>(x) * st;
        int32_t acc = u.round;
        for (int k = 0; k < u.taps; ++k) acc += u.coef[k] * a[k][j];
        t[j] = r.fit(t[j] + sign * (acc >> u.shift));
      }
    }
  };
  if (dir > 0) { do_predict(-1); do_update(+1); }
  else { do_update(-1); do_predict(+1); }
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
  const FilterDef& fd = kFilters[static_cast<int>(f)];
  Range r = datapath(bit_depth);
  for (int l = levels; l >= 1; --l) {
    const int st = 1 << (l - 1);
    const int g = ((n - 1) >> (l - 1)) + 1;
    cols_pass(data, n, st, g, fd, -1, r);
    rows_pass(data, n, st, g, fd, -1, r, tmp);
  }
}

Status fdwt(Coef* data, int n, int levels, Filter f, int bit_depth, Coef* tmp) {
  const FilterDef& fd = kFilters[static_cast<int>(f)];
  Range r = datapath(bit_depth);
  for (int l = 1; l <= levels; ++l) {
    const int st = 1 << (l - 1);
    const int g = ((n - 1) >> (l - 1)) + 1;
    rows_pass(data, n, st, g, fd, +1, r, tmp);
    cols_pass(data, n, st, g, fd, +1, r);
  }
  return r.overflow ? Status::kRangeOverflow : Status::kOk;
}

void lod_select(Coef* data, int n, int lod) {
  if (lod <= 0) return;
  const int m = lod_size(n, lod);
  for (int y = 0; y < m; ++y)
    for (int x = 0; x < m; ++x)
      data[static_cast<size_t>(y) * m + x] = data[(static_cast<size_t>(y) * n + x) << lod];
}

}  // namespace gv
