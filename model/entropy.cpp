// gv reference model: range decoder and embedded bit-plane decoder (docs/bitstream.md §7).
#include "entropy.hpp"

namespace gv {

RangeDecoder::RangeDecoder(const uint8_t* data, size_t len) : d_(data), n_(len) {
  if (n_ < 4) { live_ = false; return; }
  for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | d_[pos_++];
}

int RangeDecoder::bin(uint16_t* p) {
  const uint32_t bound = (range_ >> kProbBits) * *p;
  int bit;
  if (code_ < bound) {
    range_ = bound;
    *p = static_cast<uint16_t>(*p + (((1u << kProbBits) - *p) >> kProbAdapt));
    bit = 0;
  } else {
    code_ -= bound;
    range_ -= bound;
    *p = static_cast<uint16_t>(*p - (*p >> kProbAdapt));
    bit = 1;
  }
  while (range_ < (1u << 24)) {
    if (pos_ >= n_) { live_ = false; break; }
    range_ <<= 8;
    code_ = (code_ << 8) | d_[pos_++];
  }
  return bit;
}

Subband subband_at(int n, int levels, int index) {
  Subband s{};
  if (index == 0) {
    s.level = levels;
    s.orient = 0;
    s.step = 1 << levels;
    s.row0 = s.col0 = 0;
    s.rows = s.cols = ((n - 1) >> levels) + 1;
    return s;
  }
  const int k = index - 1;
  s.level = levels - k / 3;
  s.orient = 1 + k % 3;
  s.step = 1 << s.level;
  const int low = ((n - 1) >> s.level) + 1, high = (n - 1) >> s.level;
  const int half = 1 << (s.level - 1);
  const bool x_high = s.orient == 1 || s.orient == 3;
  const bool y_high = s.orient == 2 || s.orient == 3;
  s.col0 = x_high ? half : 0;
  s.cols = x_high ? high : low;
  s.row0 = y_high ? half : 0;
  s.rows = y_high ? high : low;
  return s;
}

namespace {

inline int ceil_shift(int v, int k) { return (v + (1 << k) - 1) >> k; }

// Quadtree depth K of a rows x cols rectangle: smallest K with 2^K >= max(rows, cols).
int tree_depth(int rows, int cols) {
  int m = rows > cols ? rows : cols, k = 0;
  while ((1 << k) < m) ++k;
  return k;
}

// Node counts of quadtree levels 1..K of one subband, laid out level after level.
size_t pyramid_nodes(int rows, int cols, size_t* level_off, int* depth) {
  const int K = tree_depth(rows, cols);
  size_t total = 0;
  for (int k = 1; k <= K; ++k) {
    if (level_off) level_off[k] = total;
    total += static_cast<size_t>(ceil_shift(rows, k)) * static_cast<size_t>(ceil_shift(cols, k));
  }
  if (depth) *depth = K;
  return total;
}

constexpr uint8_t kSig = 0x80, kNeg = 0x40, kRefined = 0x20, kPlaneMask = 0x1F;
constexpr int kSetCtx = kSetContexts;
using Contexts = BitplaneContexts;

struct Decoder {
  RangeDecoder rc;
  Contexts ctx;
  uint8_t* cstate;    // per grid position: kSig | kNeg | kRefined | low plane
  uint8_t* nodes;     // pyramid levels of the current subband
  size_t level_off[kMaxLevels + 2];
  Subband sb;
  int si;             // subband index
  int n;
  int plane;
  Coef* mag;
  uint32_t bins = 0;

  bool leaf(int i, int j) {
    const int pos = (sb.row0 + i * sb.step) * n + sb.col0 + j * sb.step;
    const uint8_t st = cstate[pos];
    if (!rc.live()) return false;
    if (!(st & kSig)) {
      int nb = 0;
      if (j > 0 && (cstate[pos - sb.step] & kSig)) ++nb;
      if (i > 0 && (cstate[pos - sb.step * n] & kSig)) ++nb;
      ++bins;
      if (!rc.bin(&ctx.leaf[si][nb])) return true;
      if (!rc.live()) return false;  // sign not available: leave the coefficient insignificant
      ++bins;
      const int neg = rc.bin(&ctx.sign[si]);
      cstate[pos] = static_cast<uint8_t>(kSig | (neg ? kNeg : 0) | plane);
      mag[pos] = static_cast<Coef>(1u << plane);
      return true;
    }
    ++bins;
    const int bit = rc.bin(&ctx.ref[si][(st & kRefined) ? 1 : 0]);
    mag[pos] |= static_cast<Coef>(static_cast<uint32_t>(bit) << plane);
    cstate[pos] = static_cast<uint8_t>((st & (kSig | kNeg)) | kRefined | plane);
    return true;
  }

  bool visit(int k, int i, int j) {
    if (k == 0) return leaf(i, j);
    uint8_t& node = nodes[level_off[k] + static_cast<size_t>(i) * ceil_shift(sb.cols, k) + j];
    if (!node) {
      if (!rc.live()) return false;
      ++bins;
      if (!rc.bin(&ctx.set[si][k < kSetCtx ? k : kSetCtx - 1])) return true;
      node = 1;
    }
    const int rows = ceil_shift(sb.rows, k - 1), cols = ceil_shift(sb.cols, k - 1);
    for (int di = 0; di < 2; ++di) {
      const int ci = 2 * i + di;
      if (ci >= rows) break;
      for (int dj = 0; dj < 2; ++dj) {
        const int cj = 2 * j + dj;
        if (cj >= cols) break;
        if (!visit(k - 1, ci, cj)) return false;
      }
    }
    return true;
  }
};

}  // namespace

size_t entropy_workspace_bytes(int n, int levels) {
  size_t total = static_cast<size_t>(n) * static_cast<size_t>(n);
  for (int s = 0; s < subband_count(levels); ++s) {
    const Subband sb = subband_at(n, levels, s);
    total += pyramid_nodes(sb.rows, sb.cols, nullptr, nullptr);
  }
  return total;
}

Status decode_channel(const uint8_t* payload, size_t len, const ChannelParams& prm, Coef* out,
                      uint8_t* work, size_t work_len, ChannelStats* stats) {
  const int n = prm.n, levels = prm.levels;
  if (prm.top_plane < 0 || prm.top_plane > kMaxTopPlane) return Status::kBadTopPlane;
  if (work_len < entropy_workspace_bytes(n, levels)) return Status::kWorkspaceTooSmall;
  const size_t area = static_cast<size_t>(n) * static_cast<size_t>(n);
  for (size_t i = 0; i < area; ++i) { out[i] = 0; work[i] = 0; }
  const int nsub = subband_count(levels);
  size_t sub_base[kMaxSubbands];
  size_t base = area;
  for (int s = 0; s < nsub; ++s) {
    const Subband sb = subband_at(n, levels, s);
    sub_base[s] = base;
    base += pyramid_nodes(sb.rows, sb.cols, nullptr, nullptr);
  }
  for (size_t i = area; i < base; ++i) work[i] = 0;

  Decoder d{RangeDecoder(payload, len), {}, work, nullptr, {}, {}, 0, n, 0, out};
  d.ctx.reset();
  ChannelStats st{};
  bool live = true;
  for (int b = prm.top_plane - 1; b >= 0 && live; --b) {
    d.plane = b;
    for (int s = 0; s < nsub && live; ++s) {
      d.sb = subband_at(n, levels, s);
      d.si = s;
      int depth = 0;
      pyramid_nodes(d.sb.rows, d.sb.cols, d.level_off, &depth);
      d.nodes = work + sub_base[s];
      live = d.visit(depth, 0, 0);
    }
    if (live) ++st.planes_complete;
  }
  st.exhausted = !live;
  st.bins = d.bins;

  // Reconstruction: mid-point of the remaining interval, then undo the subband shift (§7.4).
  const int32_t lim = 1 << (prm.bit_depth + kDatapathHeadroom);
  for (int s = 0; s < nsub; ++s) {
    const Subband sb = subband_at(n, levels, s);
    const int shift = prm.shifts[s == 0 ? levels : sb.level - 1];
    for (int i = 0; i < sb.rows; ++i) {
      const size_t row = static_cast<size_t>(sb.row0 + i * sb.step) * n;
      for (int j = 0; j < sb.cols; ++j) {
        const size_t pos = row + sb.col0 + j * sb.step;
        const uint8_t c = work[pos];
        if (!(c & kSig)) continue;
        const int q = c & kPlaneMask;
        uint32_t m = static_cast<uint32_t>(out[pos]) + (q > 0 ? (1u << (q - 1)) : 0u);
        m >>= shift;
        int32_t v = static_cast<int32_t>(m > static_cast<uint32_t>(lim) ? lim : m);
        if (c & kNeg) v = -v;
        out[pos] = clamp32(v, -lim, lim - 1);
      }
    }
  }
  if (stats) *stats = st;
  return Status::kOk;
}

}  // namespace gv
