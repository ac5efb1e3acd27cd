// gv encoder half: range encoder and bit-plane encoder (docs/bitstream.md §7), mirroring
// entropy.cpp's traversal bin for bin.
#include "entropy_enc.hpp"

namespace gv {

void RangeEncoder::shift_low() {
  if (static_cast<uint32_t>(low_) < 0xFF000000u || (low_ >> 32) != 0) {
    const uint8_t carry = static_cast<uint8_t>(low_ >> 32);
    uint8_t temp = cache_;
    do {
      const uint8_t byte = static_cast<uint8_t>(temp + carry);
      if (first_) first_ = false;  // the leading byte is always 0 and is not sent
      else out_.push_back(byte);
      temp = 0xFF;
    } while (--cache_size_ != 0);
    cache_ = static_cast<uint8_t>(low_ >> 24);
  }
  ++cache_size_;
  low_ = (low_ & 0x00FFFFFFu) << 8;
}

std::vector<uint8_t> RangeEncoder::finish() {
  for (int i = 0; i < 5; ++i) shift_low();
  return std::move(out_);
}

namespace {

inline int ceil_shift(int v, int k) { return (v + (1 << k) - 1) >> k; }

constexpr int kSetCtx = kSetContexts;
using Contexts = BitplaneContexts;

struct Encoder {
  RangeEncoder rc;
  Contexts ctx;
  int n = 0, plane = 0, si = 0;
  size_t limit = SIZE_MAX;             // stop once more bytes than this are settled
  bool stopped = false;
  const uint32_t* mag = nullptr;       // shifted magnitudes, by grid position
  const uint8_t* neg = nullptr;
  std::vector<uint8_t> sig;            // per grid position: 0, 1 = significant, 2 = refined
  // The current subband: its first grid position and steps, and per quadtree level k its nodes'
  // significance and maxima, ceil(rows / 2^k) x ceil(cols / 2^k) of them.
  size_t base = 0, row_step = 0, col_step = 0;
  struct Level {
    uint8_t* sig;
    const uint32_t* max;
    int rows, cols;
  } lv[32] = {};

  void leaf(int i, int j) {
    const size_t pos = base + static_cast<size_t>(i) * row_step + static_cast<size_t>(j) * col_step;
    if (!sig[pos]) {
      int nb = 0;
      if (j > 0 && sig[pos - col_step]) ++nb;
      if (i > 0 && sig[pos - row_step]) ++nb;
      const int s = (mag[pos] >> plane) & 1u;
      rc.bin(&ctx.leaf[si][nb], s);
      if (!s) return;
      rc.bin(&ctx.sign[si], neg[pos]);
      sig[pos] = 1;
      return;
    }
    rc.bin(&ctx.ref[si][sig[pos] == 2 ? 1 : 0], (mag[pos] >> plane) & 1u);
    sig[pos] = 2;
  }

  void visit(int k, int i, int j) {
    if (k == 0) { leaf(i, j); return; }
    if (stopped || rc.settled() > limit) {
      stopped = true;
      return;
    }
    const Level& l = lv[k];
    const size_t idx = static_cast<size_t>(i) * l.cols + j;
    if (!l.sig[idx]) {
      const int bit = (l.max[idx] >> plane) != 0;
      rc.bin(&ctx.set[si][k < kSetCtx ? k : kSetCtx - 1], bit);
      if (!bit) return;
      l.sig[idx] = 1;
    }
    const int rows = lv[k - 1].rows, cols = lv[k - 1].cols;
    for (int di = 0; di < 2 && 2 * i + di < rows; ++di)
      for (int dj = 0; dj < 2 && 2 * j + dj < cols; ++dj) visit(k - 1, 2 * i + di, 2 * j + dj);
  }
};

struct SubbandTree {
  int depth = 0;
  std::vector<std::vector<uint8_t>> sig;
  std::vector<std::vector<uint32_t>> max;
};

}  // namespace

Status encode_channel(const Coef* coefs, const ChannelParams& prm, EncodedChannel* out, size_t limit) {
  const int n = prm.n, levels = prm.levels;
  const size_t area = static_cast<size_t>(n) * n;
  std::vector<uint32_t> mag(area, 0);
  std::vector<uint8_t> neg(area, 0);
  const int nsub = subband_count(levels);
  uint32_t all_max = 0;
  std::vector<SubbandTree> trees(nsub);
  for (int s = 0; s < nsub; ++s) {
    const Subband sb = subband_at(n, levels, s);
    const int shift = prm.shifts[s == 0 ? levels : sb.level - 1];
    int K = 0;
    while ((1 << K) < (sb.rows > sb.cols ? sb.rows : sb.cols)) ++K;
    SubbandTree& t = trees[s];
    t.depth = K;
    t.sig.resize(K + 1);
    t.max.resize(K + 1);
    t.max[0].assign(static_cast<size_t>(sb.rows) * sb.cols, 0);
    for (int i = 0; i < sb.rows; ++i)
      for (int j = 0; j < sb.cols; ++j) {
        const size_t pos = static_cast<size_t>(sb.row0 + i * sb.step) * n + sb.col0 + j * sb.step;
        const int64_t c = coefs[pos];
        const uint64_t m = static_cast<uint64_t>(c < 0 ? -c : c) << shift;
        if (m >= (1ull << kMaxTopPlane)) return Status::kRangeOverflow;
        mag[pos] = static_cast<uint32_t>(m);
        neg[pos] = c < 0;
        t.max[0][static_cast<size_t>(i) * sb.cols + j] = mag[pos];
        if (mag[pos] > all_max) all_max = mag[pos];
      }
    for (int k = 1; k <= K; ++k) {
      const int r = ceil_shift(sb.rows, k), c = ceil_shift(sb.cols, k);
      const int pr = ceil_shift(sb.rows, k - 1), pc = ceil_shift(sb.cols, k - 1);
      t.max[k].assign(static_cast<size_t>(r) * c, 0);
      t.sig[k].assign(static_cast<size_t>(r) * c, 0);
      for (int i = 0; i < pr; ++i)
        for (int j = 0; j < pc; ++j) {
          uint32_t& dst = t.max[k][static_cast<size_t>(i / 2) * c + j / 2];
          const uint32_t v = t.max[k - 1][static_cast<size_t>(i) * pc + j];
          if (v > dst) dst = v;
        }
    }
  }
  int top = 0;
  while (top < kMaxTopPlane && (all_max >> top) != 0) ++top;

  Encoder e;
  e.ctx.reset();
  e.n = n;
  e.mag = mag.data();
  e.neg = neg.data();
  e.sig.assign(area, 0);
  e.limit = limit;
  out->pass_bytes.clear();
  for (int b = top - 1; b >= 0 && !e.stopped; --b) {
    e.plane = b;
    for (int s = 0; s < nsub; ++s) {
      const Subband sb = subband_at(n, levels, s);
      e.si = s;
      e.base = static_cast<size_t>(sb.row0) * n + sb.col0;
      e.row_step = static_cast<size_t>(sb.step) * n;
      e.col_step = static_cast<size_t>(sb.step);
      SubbandTree& t = trees[s];
      for (int k = 0; k <= t.depth; ++k)
        e.lv[k] = {k > 0 ? t.sig[k].data() : nullptr, t.max[k].data(), ceil_shift(sb.rows, k), ceil_shift(sb.cols, k)};
      e.visit(t.depth, 0, 0);
      if (e.stopped) break;
      out->pass_bytes.push_back(static_cast<uint32_t>(e.rc.written()));
    }
  }
  out->complete = !e.stopped;
  out->bytes = top == 0 ? std::vector<uint8_t>{} : e.stopped ? e.rc.settled_bytes() : e.rc.finish();
  out->top_plane = top;
  return Status::kOk;
}

void coded_magnitudes(const Coef* coefs, const ChannelParams& prm, uint64_t* out) {
  const int n = prm.n, levels = prm.levels;
  for (int s = 0; s < subband_count(levels); ++s) {
    const Subband sb = subband_at(n, levels, s);
    const int shift = prm.shifts[s == 0 ? levels : sb.level - 1];
    for (int i = 0; i < sb.rows; ++i)
      for (int j = 0; j < sb.cols; ++j) {
        const int64_t c = coefs[static_cast<size_t>(sb.row0 + i * sb.step) * n + sb.col0 + j * sb.step];
        *out++ = static_cast<uint64_t>(c < 0 ? -c : c) << shift;
      }
  }
}

}  // namespace gv
