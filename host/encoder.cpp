// gv host: closed-loop stream encoder (see encoder.hpp).
#include "host/encoder.hpp"

#include "fast/kernels.hpp"
#include "host/parallel.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "host/io.hpp"
#include "model/affine.hpp"
#include "model/idwt.hpp"

namespace gv {
namespace {

// The blend weights' fraction bits Fb (bitstream.md §6.2, 6..16). Rounding a weight to Q(Fb) moves
// a prediction by at most |sample| * 2^-(Fb+1) = 2^15 * 2^-13 = 4 steps at the 16-bit range's end,
// far less than the residual at any rate; measured on cowheavy at 257x257, 2 bpvf, Fb 8 and 10
// predict as well (L2 14.07 and 14.09 against 14.10).
constexpr int kBlendFrac = 12;

// Constant slope (EncodeConfig::slope). A B-frame is cut at kBSlope times a P-frame's slope: no
// frame predicts from it, while a P-frame's bytes also improve every frame predicted from it.
// Measured on cowheavy at 257x257 (L2 at equal rate, interpolated between constant-share cells):
// k = 0.5 +6.6%, 1 -1.6 to -2.2%, 2 -6.9%, 3 -6.7 to -8.5%, 4 -6.9%, 8 -6.7%.
constexpr double kBSlope = 3;
// The rate model: a P- or B-frame's payload goes about as lambda^(-1/kSlopeGain) (cowheavy at
// 257x257, one lambda for every frame: 1e5, 3e5, 1e6 gave 3.03, 2.14, 1.43 bpvf, ratios 0.71 and
// 0.67 for factors 3 and 3.3). slope_pass places lambda by it, and the slope pass steers by it: a
// rate short by a factor r is made up by lambda r^3, the steering clamped to 1/16..16 (a rate
// factor of 2.5 either way).
constexpr double kSlopeGain = 3, kSlopeClamp = 16;

}  // namespace

std::vector<FramePlan> plan_gop(int frames, int gop, int bframes, TransformMode pmode,
                                BlendMode bmode, const std::vector<int>& repeat_of) {
  // Closed GOPs: references at g, g + (b+1), g + 2(b+1), ... and at the GOP's last frame; the
  // frames between two references are B-frames of both. Positions count the GOP's frames that
  // repeat none (`at`); each repeat follows the reference it copies.
  std::vector<FramePlan> out;
  if (gop < 1) gop = 1;
  if (bframes < 0) bframes = 0;
  std::vector<std::vector<uint32_t>> copies(static_cast<size_t>(std::max(frames, 0)));  // by the frame repeated
  for (size_t d = 0; d < repeat_of.size() && d < copies.size(); ++d)
    if (repeat_of[d] >= 0) copies[static_cast<size_t>(repeat_of[d])].push_back(static_cast<uint32_t>(d));
  for (int g = 0; g < frames; g += gop) {
    const int end = std::min(frames, g + gop);
    std::vector<uint32_t> at;
    for (int d = g; d < end; ++d)
      if (repeat_of.empty() || repeat_of[static_cast<size_t>(d)] < 0) at.push_back(static_cast<uint32_t>(d));
    const int m = static_cast<int>(at.size());
    auto push = [&](const FramePlan& f) {  // a reference, then the copies of it
      out.push_back(f);
      for (uint32_t d : copies[f.display]) {
        FramePlan r;
        r.type = FrameType::kB;
        r.display = d;
        r.ref[0] = r.ref[1] = f.display;
        r.repeat = true;
        out.push_back(r);
      }
    };
    // A frame that a later one repeats is made a reference, so that the repeat can copy it
    // (horse-gallop at 257x257, 1 bpvf: L2 5.93, against 6.22 with a B-frame coded twice).
    auto repeated = [&](int q) { return !copies[at[static_cast<size_t>(q)]].empty(); };
    int prev = -1;
    for (int a = 0;;) {
      FramePlan ref;
      ref.display = at[a];
      if (prev < 0) {
        ref.type = FrameType::kI;
      } else {
        ref.type = FrameType::kP;
        ref.ref[0] = at[prev];
        ref.tmode[0] = pmode;
      }
      push(ref);
      for (int b = prev + 1; prev >= 0 && b < a; ++b) {
        FramePlan bp;
        bp.type = FrameType::kB;
        bp.display = at[b];
        bp.ref[0] = at[prev];
        bp.ref[1] = at[a];
        bp.tmode[0] = bp.tmode[1] = pmode;
        bp.bmode = bmode;
        out.push_back(bp);
      }
      prev = a;
      if (a == m - 1) break;
      int next = std::min(a + bframes + 1, m - 1);
      for (int q = a + 1; q < next; ++q)
        if (repeated(q)) {
          next = q;
          break;
        }
      a = next;
    }
  }
  return out;
}

std::vector<int> find_repeats(const GeometryVideo& v, const Quantizer& q, int gop) {
  const int frames = static_cast<int>(v.frames.size());
  std::vector<int> out(static_cast<size_t>(frames), -1);
  if (gop < 1) gop = 1;
  const size_t n = static_cast<size_t>(v.n);
  double inv[kChannels];  // samples per coordinate unit: the step is step * 2^-exponent (§4.3)
  for (int c = 0; c < kChannels; ++c) inv[c] = std::ldexp(1.0 / q.step[c], q.exponent);
  const double limit = 0.25 * kChannels * static_cast<double>(n * n);  // RMS 1/2 step
  auto near = [&](const GeometryImage& a, const GeometryImage& b) {
    double sum = 0;
    for (size_t r = 0; r < n && sum <= limit; ++r)  // row by row: most pairs differ in the first
      for (int c = 0; c < kChannels; ++c)
        for (size_t i = r * n; i < (r + 1) * n; ++i) {
          const double e = (static_cast<double>(a.c[c][i]) - b.c[c][i]) * inv[c];
          sum += e * e;
        }
    return sum <= limit;
  };
  for (int j = 1; j < frames; ++j)
    for (int k = j / gop * gop; k < j && out[static_cast<size_t>(j)] < 0; ++k)
      if (out[static_cast<size_t>(k)] < 0 && near(v.frames[static_cast<size_t>(j)], v.frames[static_cast<size_t>(k)]))
        out[static_cast<size_t>(j)] = k;
  return out;
}

namespace {

int64_t quantize_coef(double v, int frac, int limit_bits) {
  const double lim = std::ldexp(1.0, limit_bits) - 1;
  return static_cast<int64_t>(std::clamp(std::round(std::ldexp(v, frac)), -lim, lim));
}

// Samples in rows [r0, r1) and columns [c0, c1).
struct SampleRect {
  int r0, r1, c0, c1;
};

// Each patch's fitting rectangle, in raster order: its block grown by `overlap` samples (thesis
// Tc_overlap).
std::vector<SampleRect> patch_rects(int n, int P, int overlap) {
  std::vector<SampleRect> out;
  for (int pr = 0; pr < P; ++pr)
    for (int pc = 0; pc < P; ++pc)
      out.push_back({std::max(0, block_begin(n, P, pr) - overlap), std::min(n, block_begin(n, P, pr + 1) + overlap),
                     std::max(0, block_begin(n, P, pc) - overlap), std::min(n, block_begin(n, P, pc + 1) + overlap)});
  return out;
}

// The sums of least-squares normal equations over rectangles, from one pass over the samples:
// the grid is cut into cells at every rectangle's edges, each cell's K sums are taken once, and a
// rectangle's sums are its cells'. The terms are products of two samples (|sample| <= 2^15, so
// each at most 2^30) summed in 64-bit integers: exact whatever the order, for any grid (N <= 4097:
// fewer than 2^25 terms, every sum below 2^55). Where the sums stay below 2^53 (N <= 2^11), as
// sums of doubles they were exact too: the fits are those of a sample-by-sample double sum.
template <int K>
class CellSums {
 public:
  using Sums = std::array<int64_t, K>;
  // products(i, out) writes sample i's K terms.
  template <class F>
  CellSums(int n, const std::vector<SampleRect>& rects, F&& products) : rows_{0, n}, cols_{0, n} {
    for (const SampleRect& r : rects) {
      rows_.insert(rows_.end(), {r.r0, r.r1});
      cols_.insert(cols_.end(), {r.c0, r.c1});
    }
    for (std::vector<int>* e : {&rows_, &cols_}) {
      std::sort(e->begin(), e->end());
      e->erase(std::unique(e->begin(), e->end()), e->end());
    }
    const size_t nc = cols_.size() - 1;
    cells_.assign((rows_.size() - 1) * nc, Sums{});
    int64_t t[K];
    for (size_t a = 0; a + 1 < rows_.size(); ++a)
      for (int row = rows_[a]; row < rows_[a + 1]; ++row)
        for (size_t b = 0; b < nc; ++b) {
          Sums& cell = cells_[a * nc + b];
          for (size_t i = static_cast<size_t>(row) * n + cols_[b]; i < static_cast<size_t>(row) * n + cols_[b + 1]; ++i) {
            products(i, t);
            for (int k = 0; k < K; ++k) cell[k] += t[k];
          }
        }
  }
  Sums over(const SampleRect& r) const {
    Sums s{};
    const size_t nc = cols_.size() - 1;
    for (size_t a = 0; a + 1 < rows_.size(); ++a)
      for (size_t b = 0; b < nc; ++b)
        if (rows_[a] >= r.r0 && rows_[a + 1] <= r.r1 && cols_[b] >= r.c0 && cols_[b + 1] <= r.c1)
          for (int k = 0; k < K; ++k) s[k] += cells_[a * nc + b][k];
    return s;
  }

 private:
  std::vector<int> rows_, cols_;  // cell edges
  std::vector<Sums> cells_;
};

// An affine fit's sums: x = (src, 1), y = dst; x_a x_b for a <= b (10, the last the sample count),
// then x_a y_c (12).
constexpr int kAffineSums = 22;  // StreamEncoder::Fits::affine holds them
CellSums<kAffineSums> affine_sums(const Frame& src, const Frame& dst, const std::vector<SampleRect>& rects) {
  return CellSums<kAffineSums>(src.n, rects, [&](size_t i, int64_t* t) {
    const int64_t x[4] = {src.c[0][i], src.c[1][i], src.c[2][i], 1};
    const int64_t y[3] = {dst.c[0][i], dst.c[1][i], dst.c[2][i]};
    int k = 0;
    for (int a = 0; a < 4; ++a)
      for (int b = a; b < 4; ++b) t[k++] = x[a] * x[b];
    for (int a = 0; a < 4; ++a)
      for (int c = 0; c < 3; ++c) t[k++] = x[a] * y[c];
  });
}

// Least-squares affine fit (3x4, sample units) from its sums. A ridge of relative strength
// `ridge` pulls the solution towards `prior` (12 coefficients; nullptr: the identity).
void fit_affine(const std::array<int64_t, kAffineSums>& s, double out[12], const double* prior, double ridge) {
  Eigen::Matrix4d ata;
  Eigen::Matrix<double, 4, 3> atb;
  int k = 0;
  for (int a = 0; a < 4; ++a)
    for (int b = a; b < 4; ++b) ata(a, b) = ata(b, a) = static_cast<double>(s[k++]);
  for (int a = 0; a < 4; ++a)
    for (int c = 0; c < 3; ++c) atb(a, c) = static_cast<double>(s[k++]);
  const double wsum = ata(3, 3);
  // Ridge towards the prior (the identity, or for a local patch the global transform): keeps
  // ill-posed fits (flat patches, where the normal direction is free) near it, which makes the
  // coefficients cheap to code and the patches agree. Scaled to the data so `ridge` is relative.
  Eigen::Matrix<double, 4, 3> pr = Eigen::Matrix<double, 4, 3>::Zero();
  if (prior) {
    for (int c = 0; c < 3; ++c)
      for (int j = 0; j < 4; ++j) pr(j, c) = prior[4 * c + j];
  } else {
    pr(0, 0) = pr(1, 1) = pr(2, 2) = 1.0;
  }
  const double scale = ata.block<3, 3>(0, 0).trace() / 3 + 1.0;
  Eigen::Matrix4d reg = ata;
  Eigen::Matrix<double, 4, 3> rhs = atb;
  for (int k = 0; k < 3; ++k) {
    reg(k, k) += ridge * scale;
    rhs.row(k) += ridge * scale * pr.row(k);
  }
  reg(3, 3) += ridge * (wsum + 1.0);
  rhs.row(3) += ridge * (wsum + 1.0) * pr.row(3);
  const Eigen::Matrix<double, 4, 3> sol = reg.ldlt().solve(rhs);
  for (int c = 0; c < 3; ++c)
    for (int j = 0; j < 4; ++j) out[4 * c + j] = sol(j, c);
}

Frame frame_of(const Sample* const* planes, int n) {
  Frame f;
  f.n = n;
  const size_t area = static_cast<size_t>(n) * n;
  for (int c = 0; c < kChannels; ++c) f.c[c].assign(planes[c], planes[c] + area);
  return f;
}

// Trial::estimate. At a budget: the distortion left by an embedded bit-plane coder that keeps
// the K largest coded magnitudes, K = the budget's payload bits / kBitsPerKept, which is the sum
// of the squares of the others (in the coder's shifted units). Without a budget (lossless,
// constant quality): the sum of the magnitudes, which tracks the lossless size.
double estimate_cost(std::vector<uint64_t>& mag, uint64_t budget_bytes, uint64_t side_bytes) {
  constexpr double kBitsPerKept = 8;  // significance, sign and refinement bits of a kept magnitude
  if (budget_bytes == UINT64_MAX) {
    double sum = 0;
    for (const uint64_t m : mag) sum += static_cast<double>(m);
    return sum;
  }
  const double payload_bits = budget_bytes > side_bytes ? 8.0 * static_cast<double>(budget_bytes - side_bytes) : 0;
  const size_t keep = std::min(mag.size(), static_cast<size_t>(payload_bits / kBitsPerKept));
  if (keep > 0) std::nth_element(mag.begin(), mag.begin() + (keep - 1), mag.end(), std::greater<uint64_t>());
  double left = 0;
  for (size_t i = keep; i < mag.size(); ++i) left += static_cast<double>(mag[i]) * static_cast<double>(mag[i]);
  return left;
}

// The channels' cut at `budget` payload bytes. The three channels share one quantizer step, so a
// bit-plane pass is worth as much in each: every channel is cut at the same pass, the last pass
// the budget reaches, and that pass's bytes are shared in proportion to its bytes in each channel
// (an incomplete channel, stopped past the budget, counts what it has). Everything fits: no cut.
void split_budget(const EncodedChannel* ch, int subbands, uint64_t budget, uint32_t* cut) {
  int top = 0;
  for (int c = 0; c < kChannels; ++c) top = std::max(top, ch[c].top_plane);
  uint64_t prev[kChannels] = {}, prev_sum = 0;
  for (int b = top - 1; b >= 0; --b)
    for (int s = 0; s < subbands; ++s) {
      uint64_t at[kChannels], sum = 0;
      for (int c = 0; c < kChannels; ++c) {
        const EncodedChannel& e = ch[c];
        at[c] = prev[c];
        if (b < e.top_plane) {
          const size_t p = static_cast<size_t>(e.top_plane - 1 - b) * subbands + s;
          at[c] = std::max<uint64_t>(prev[c], p < e.pass_bytes.size() ? e.pass_bytes[p] : e.bytes.size());
        }
        sum += at[c];
      }
      if (sum > budget) {
        const uint64_t left = budget - prev_sum, grow = sum - prev_sum;
        for (int c = 0; c < kChannels; ++c)
          cut[c] = static_cast<uint32_t>(std::min<uint64_t>(ch[c].bytes.size(), prev[c] + left * (at[c] - prev[c]) / grow));
        return;
      }
      std::copy(at, at + kChannels, prev);
      prev_sum = sum;
    }
  for (int c = 0; c < kChannels; ++c) cut[c] = UINT32_MAX;
}

}  // namespace

const char* filter_name(Filter f) {
  switch (f) {
    case Filter::kLeGall53: return "legall53";
    case Filter::kDD97: return "dd97";
    case Filter::kDD137: return "dd137";
  }
  return "?";
}

bool parse_filter(const std::string& name, Filter* f) {
  for (int i = 0; i < kFilterCount; ++i)
    if (name == filter_name(static_cast<Filter>(i))) {
      *f = static_cast<Filter>(i);
      return true;
    }
  return false;
}

const char* predictor_name(TransformMode m) {
  return m == TransformMode::kIdentity ? "identity" : m == TransformMode::kGlobal ? "global" : "local";
}

bool parse_predictor(const std::string& name, TransformMode* m) {
  for (TransformMode t : {TransformMode::kIdentity, TransformMode::kGlobal, TransformMode::kLocal})
    if (name == predictor_name(t)) {
      *m = t;
      return true;
    }
  return false;
}

int default_levels(int n) {
  int l = 0;
  while (l < kMaxLevels && grid_ok(n, l + 1) && ((n - 1) >> (l + 1)) >= 2) ++l;
  return l;
}

EncodeResult encode_video(const GeometryVideo& v, const EncodeConfig& c, const SlopePass* pass) {
  EncodeResult r;
  r.q = Quantizer::fit(v, c.bit_depth);
  SequenceParams sp;
  sp.n = v.n;
  sp.levels = default_levels(v.n);
  sp.filter = c.filter;
  sp.bit_depth = c.bit_depth;
  for (int k = 0; k < kChannels; ++k) { sp.origin[k] = r.q.origin[k]; sp.step[k] = r.q.step[k]; }
  sp.exponent = r.q.exponent;
  const int frames = static_cast<int>(v.frames.size());
  sp.frame_count = static_cast<uint32_t>(frames);
  sp.patch_grid = c.patches;
  sp.overlap = std::min(kMaxOverlap, (v.n - 1) / c.patches);
  sp.stitch = v.stitch;
  sp.fps_num = c.fps_num;
  sp.fps_den = c.fps_den;
  StreamEncoder enc(sp);
  const std::vector<int> repeat_of = c.repeats ? find_repeats(v, r.q, c.gop) : std::vector<int>{};
  const std::vector<FramePlan> plan = plan_gop(frames, c.gop, c.bframes, c.pmode, c.bmode, repeat_of);
  const double verts = c.vertices > 0 ? c.vertices : static_cast<double>(v.n) * v.n;
  // Constant rate: the file's bytes are bpv bits per vertex per frame, every byte counted. What
  // is left after the sequence packet and the index goes to the frames in shares (an I-frame 1,
  // P- and B-frames p_share and b_share of it, thesis Table 6.2): per_share bytes a share, so a
  // partial GOP at the end gets its own shares, not a whole GOP's. A running total moves each
  // frame's budget by what the frames before it left unspent or spent over (a P-frame coded as
  // an I-frame, side information over the budget), by at most 5% under and 10% over per_share:
  // where the side information alone exceeds the rate (local transforms and blends at 1 bpvf)
  // taking all of it back starves every later frame (measured on cowheavy, B-local at 1 bpvf:
  // L2 680 uncapped, 117 with the cap), and the file is over its rate instead.
  auto share_of = [&](const FramePlan& p) {
    return p.repeat ? 0.0 : p.type == FrameType::kI ? 1.0 : (p.type == FrameType::kP ? c.p_share : c.b_share);
  };
  const double target_bytes = c.bpv * verts * frames / 8.0;
  double bytes_left = target_bytes - static_cast<double>(enc.bytes() + StreamEncoder::index_bytes(plan.size()));
  // Repeats take no share: their packets (header and blend, no payload) come off the top.
  const double repeat_bytes = static_cast<double>(StreamEncoder::repeat_bytes());
  double shares_left = 0;
  for (const FramePlan& p : plan) {
    shares_left += share_of(p);
    if (p.repeat) bytes_left -= repeat_bytes;
  }
  const double per_share = std::max(0.0, bytes_left) / shares_left;
  const double area = static_cast<double>(v.n) * v.n;
  const double cut_sse = c.quality > 0 ? c.quality * c.quality * 3 * area : 0;
  uint32_t copies_to = 0;  // the greatest display index of a repeat coded so far
  double planned_so_far = 0, spent_pb = 0;  // a slope pass: its P- and B-frames' payloads so far
  Progress bar("encode " + v.name, plan.size());
  size_t done = 0;
  for (FramePlan p : plan) {
    const Frame target = quantize(v.frames[p.display], r.q);
    auto budget_of = [&](const FramePlan& q) -> uint64_t {
      if (c.lossless || cut_sse > 0) return UINT64_MAX;
      if (share_of(q) == 0) return 0;  // a repeat: after the last shared frame shares_left is 0
      return static_cast<uint64_t>(std::clamp(bytes_left / shares_left, 0.95 * per_share, 1.1 * per_share) * share_of(q));
    };
    p.budget_bytes = budget_of(p);
    // Transform precision: the transforms act about each patch's centre, so local patches (short
    // lever arms) need fewer fraction bits than the global transform (measured on cowheavy: Q10
    // local and Q14 global predict as well as Q16 at a third of the side information).
    auto precision = [&](FramePlan& q) {
      const bool local = q.tmode[0] == TransformMode::kLocal || q.tmode[1] == TransformMode::kLocal;
      q.affine_frac = c.lossless ? 20 : (local ? 10 : 14);
      q.translation_frac = c.lossless ? 4 : 0;
    };
    precision(p);
    std::vector<FramePlan> cands{p};
    if (p.repeat) {
      ++r.repeats;
      copies_to = std::max(copies_to, p.display);
    } else if (c.choose && p.type == FrameType::kP) {
      // Measured and dropped (2026-12-25): a P-frame also tried as a reference predicted from the
      // two before it, their least-squares blend (identity transforms, a frame type of its own).
      // On cowheavy at 3 bpvf (original connectivity, 513x513, share 0.35, --pbits 0.6) the
      // residual's energy was 0.05-0.4 of the identity prediction's, yet 6 of 102 P-frames chose
      // it and the L2 went 6.76 -> 6.79; on horse-gallop's probe (65x65) its estimates were 10%
      // below to 35% above the identity's, its errors within 7% where both were coded: the blend
      // extrapolates the references' coding noise, which the bit planes pay for, and removes
      // smooth motion, which the wavelet codes cheaply.
      cands.clear();
      for (TransformMode m : {TransformMode::kIdentity, TransformMode::kGlobal, TransformMode::kLocal}) {
        FramePlan q = p;
        q.tmode[0] = m;
        precision(q);
        cands.push_back(q);
      }
    } else if (c.choose && p.type == FrameType::kB) {
      // Identity transforms: a B-frame midway between its references is predicted about as well
      // by their blend alone as with a transform of each (the motion is near linear over two
      // frames), for 9 blend coefficients of side information, or 9 bits with the even blend,
      // instead of 33 (cowheavy at 257x257, 2 bpvf: 70 bytes a B-frame with global transforms,
      // 20 with identity; 90 of 98 B-frames chose identity and the L2 fell from 14.74 to 14.26).
      cands.clear();
      struct Choice {
        TransformMode m;
        BlendMode b;
        bool even;
      };
      for (const Choice& ch : {Choice{TransformMode::kIdentity, BlendMode::kGlobal, false}, Choice{TransformMode::kIdentity, BlendMode::kGlobal, true},
                               Choice{TransformMode::kGlobal, BlendMode::kGlobal, false}, Choice{TransformMode::kLocal, BlendMode::kGlobal, false},
                               Choice{TransformMode::kLocal, BlendMode::kLocal, false}}) {
        FramePlan q = p;
        q.tmode[0] = q.tmode[1] = ch.m;
        q.bmode = ch.b;
        q.even_blend = ch.even;
        precision(q);
        cands.push_back(q);
      }
    }
    // Least error at the budget, or (constant quality) fewest bytes. The candidates, and the
    // intra trial of a P-frame (a scene change: prediction that does worse than intra coding at
    // the same budget), are tried at once; the choice is made in their order, as one by one.
    auto score = [&](const Trial& t) { return cut_sse > 0 ? static_cast<double>(t.payload.size()) : t.sse; };
    // Not past a copy already coded: a seek to the copy starts at the last I-frame at or before
    // it in display order (web/decoder.cpp gvw_seek), which must come before it in the stream.
    const bool intra_check = c.choose && p.type == FrameType::kP && !(copies_to > p.display);
    FramePlan i = p;
    i.type = FrameType::kI;
    i.tmode[0] = TransformMode::kIdentity;
    // The shares pass of a constant-slope encode measures each P- and B-frame's slope at its cut
    // as its candidates are coded (one more decode each), not in a trial of the chosen one again.
    if (c.slope && !pass && !p.repeat && !c.lossless && cut_sse == 0)
      for (FramePlan& q : cands) q.measure_slope = q.type != FrameType::kI;
    std::vector<FramePlan> batch = cands;
    if (intra_check) batch.push_back(i);
    std::vector<Trial> tried = enc.trials(batch, target, cut_sse, c.close_call);
    auto better = [&](const Trial& a, const Trial& b) { return a.coded && (!b.coded || score(a) < score(b)); };
    Trial best = std::move(tried[0]);
    for (size_t k = 1; k < cands.size(); ++k)
      if (better(tried[k], best)) best = std::move(tried[k]);
    if (intra_check && better(tried.back(), best)) {
      if (cut_sse == 0) {
        i.budget_bytes = budget_of(i);
        best = enc.trial(i, target, 0);
      } else {
        best = std::move(tried.back());
      }
    }
    // A predictor whose side information leaves the packet over the frame's budget (local transforms and
    // blends at low rates: 16 patches of 12 coefficients per reference) cannot keep the rate; the
    // global ones, 1/16 of it, take its place.
    const bool local = best.plan.tmode[0] == TransformMode::kLocal || best.plan.tmode[1] == TransformMode::kLocal ||
                       (best.plan.type == FrameType::kB && best.plan.bmode == BlendMode::kLocal);
    if (c.keep_rate && local && cut_sse == 0 && !c.lossless && best.payload.size() > best.plan.budget_bytes) {
      FramePlan g = best.plan;
      for (int k = 0; k < 2; ++k)
        if (g.tmode[k] == TransformMode::kLocal) g.tmode[k] = TransformMode::kGlobal;
      g.bmode = BlendMode::kGlobal;
      precision(g);
      best = enc.trial(g, target, 0);
      ++r.local_fallbacks;
    }
    // Constant slope. The shares pass measures each P- and B-frame's slope at its cut. The slope
    // pass cuts each frame its plan has (a P- or B-frame of the shares pass) again at lambda
    // (kBSlope lambda for a B-frame), steered by how far its bytes so far are from the plan:
    // lambda (planned left / left)^3, left being the plan less what was spent (kSlopeGain's rate
    // model). At most 4 budgets, what is left of the file, and what is left of the plan less a
    // quarter of each later frame's. Frames the plan lacks keep their share's cut; a planned
    // frame coded as an I-frame (a scene change) counts as spent to plan.
    double slope_of = 0;
    const auto planned = pass ? pass->planned.find(p.display) : std::map<uint32_t, double>::const_iterator{};
    const bool in_plan = pass && planned != pass->planned.end();
    if (c.slope && best.plan.type != FrameType::kI && !p.repeat && !c.lossless && cut_sse == 0 && (!pass || in_plan)) {
      FramePlan q = best.plan;
      if (!pass) {
        slope_of = best.slope;  // measured as it was coded (above)
      } else {
        const double planned_left = pass->planned_pb - planned_so_far;
        const double left = pass->planned_pb - spent_pb;
        const double steer = planned_left > 0 && left > 0
                                 ? std::clamp(std::pow(planned_left / left, kSlopeGain), 1 / kSlopeClamp, kSlopeClamp)
                                 : kSlopeClamp;
        q.lambda = pass->lambda * steer * (q.type == FrameType::kB ? kBSlope : 1);
        q.budget_bytes = std::min<uint64_t>(4 * q.budget_bytes, static_cast<uint64_t>(std::max(bytes_left, 0.0)));
        q.payload_cap = static_cast<uint64_t>(std::max(0.0, left - 0.25 * (planned_left - planned->second)));
        best = enc.trial(q, target, 0);
      }
    }
    if (in_plan) {
      planned_so_far += planned->second;
      spent_pb += best.plan.type == FrameType::kI ? planned->second : static_cast<double>(best.payload_bytes);
    }
    const uint64_t before = enc.bytes();
    r.sse += best.sse;
    enc.commit(best);
    bytes_left -= static_cast<double>(enc.bytes() - before) - (p.repeat ? repeat_bytes : 0);
    shares_left -= share_of(p);  // the frames after this one (each budget divides by it first)
    if (c.keep_recon) r.recon[p.display] = enc.last_reconstruction();
    if (slope_of > 0 && std::isfinite(slope_of)) r.slopes[p.display] = slope_of;
    bar.tick(++done);
  }
  bar.finish();
  r.stream = enc.finish();
  r.info = enc.frames();
  return r;
}

SlopePass slope_pass(const EncodeResult& r) {
  struct Measured {
    uint32_t display;
    double bytes, slope;  // the payload and its slope over k (kBSlope for a B-frame)
  };
  std::vector<Measured> m;
  double bytes = 0, weighted = 0;
  for (const EncodedFrameInfo& f : r.info) {
    const auto it = r.slopes.find(f.display);
    if (f.type == FrameType::kI || it == r.slopes.end() || f.payload_bytes == 0) continue;
    m.push_back({f.display, static_cast<double>(f.payload_bytes), it->second / (f.type == FrameType::kB ? kBSlope : 1)});
    bytes += m.back().bytes;
    weighted += m.back().bytes * std::pow(m.back().slope, 1 / kSlopeGain);
  }
  SlopePass sp;
  if (bytes == 0) return sp;
  sp.lambda = std::pow(weighted / bytes, kSlopeGain);
  for (const Measured& f : m) {
    const double planned = f.bytes * std::pow(sp.lambda / f.slope, -1 / kSlopeGain);
    sp.planned[f.display] = planned;
    sp.planned_pb += planned;
  }
  return sp;
}

EncodeResult encode_video_best_share(const GeometryVideo& v, EncodeConfig c, const std::vector<double>& p_shares, double* chosen) {
  if (p_shares.empty()) throw std::invalid_argument("encode_video_best_share: no share to try");
  EncodeResult best;
  bool have = false;
  for (const double share : p_shares) {
    c.p_share = share;
    EncodeResult r = encode_video(v, c);
    if (!have || r.sse < best.sse) {
      best = std::move(r);
      have = true;
      if (chosen) *chosen = share;
    }
  }
  return best;
}

EncodeResult encode_prepared(const GeometryVideo& v, EncodeConfig c, double vertices, bool auto_p_share, double* p_chosen) {
  c.n = v.n;
  c.frames = static_cast<int>(v.frames.size());
  c.vertices = vertices;
  c.patches = std::min(c.patches, v.n);
  if (p_chosen) *p_chosen = 0;
  const bool at_rate = !c.lossless && c.quality == 0;
  EncodeResult r = auto_p_share && at_rate ? encode_video_best_share(v, c, kAutoPShares, p_chosen) : encode_video(v, c);
  if (!c.slope || !at_rate) return r;
  // Constant slope: the shares pass's slopes place lambda and its plan; the slope pass is kept
  // when it lands within 1% of the shares pass's bytes with less sample error.
  const SlopePass sp = slope_pass(r);
  if (sp.lambda <= 0) {
    r.allocation = "shares (no slope measured)";
    return r;
  }
  if (p_chosen && *p_chosen > 0) c.p_share = *p_chosen;
  EncodeResult s = encode_video(v, c, &sp);
  const double ratio = static_cast<double>(s.stream.size()) / static_cast<double>(r.stream.size());
  char note[160];
  if (std::abs(ratio - 1) > 0.01 || s.sse >= r.sse) {
    std::snprintf(note, sizeof note, "shares (the slope pass came to %.4f of the bytes with %.4f of the sample error)", ratio, s.sse / r.sse);
    r.allocation = note;
    return r;
  }
  std::snprintf(note, sizeof note, "constant slope %.4g (%.4f of the shares pass's sample error)", sp.lambda, s.sse / r.sse);
  s.allocation = note;
  s.lambda = sp.lambda;
  return s;
}

StreamEncoder::StreamEncoder(const SequenceParams& seq) : seq_(seq) {
  seq_payload_ = write_sequence_payload(seq_);
  const Status st = parse_sequence_header(seq_payload_.data(), seq_payload_.size(), &header_);
  if (st != Status::kOk)
    throw std::runtime_error(std::string("sequence parameters rejected: ") + status_text(st));
  lanes_.resize(kLanes);
  for (Lane& l : lanes_) {
    l.dec = std::make_unique<Decoder>(&fast::best());
    l.ws.resize(l.dec->workspace_needed(header_, 0));
    const Status ds = l.dec->start(header_, 0, l.ws.data(), l.ws.size());
    if (ds != Status::kOk) throw std::runtime_error(std::string("decoder start: ") + status_text(ds));
  }
  append_packet(stream_, PacketType::kSequence, seq_payload_);
}

std::vector<Trial> StreamEncoder::trials(const std::vector<FramePlan>& plans, const Frame& target, double cut_for_sse,
                                         double close) {
  std::vector<Setup> su(plans.size());
  std::vector<Trial> out(plans.size());
  for (size_t b = 0; b < plans.size(); b += kLanes)
    for_chunks(std::min<size_t>(kLanes, plans.size() - b), 1, [&](size_t k, size_t, size_t) {
      su[b + k] = setup_on(static_cast<int>(k), plans[b + k], target);
    });
  double least = su.empty() ? 0 : su[0].estimate;
  for (const Setup& x : su) least = std::min(least, x.estimate);
  std::vector<size_t> coded;
  for (size_t k = 0; k < su.size(); ++k) {
    out[k].plan = plans[k];
    out[k].estimate = su[k].estimate;
    if (close <= 0 || su[k].estimate <= least * (1 + close)) coded.push_back(k);
    else out[k].coded = false;
  }
  for (size_t b = 0; b < coded.size(); b += kLanes)
    for_chunks(std::min<size_t>(kLanes, coded.size() - b), 1, [&](size_t k, size_t, size_t) {
      const size_t at = coded[b + k];
      out[at] = code(static_cast<int>(k), su[at], target, cut_for_sse);
      out[at].estimate = su[at].estimate;
    });
  return out;
}

StreamEncoder::~StreamEncoder() = default;

StreamEncoder::Setup StreamEncoder::setup_on(int lane, const FramePlan& plan, const Frame& target) {
  Decoder* dec = lanes_[lane].dec.get();
  Setup su;
  su.plan = plan;
  FrameParams& fp = su.fp;
  const int n = header_.n;
  if (target.n != n) throw std::runtime_error("frame size differs from the sequence grid");
  fp.type = plan.type;
  fp.display = plan.display;
  fp.ref[0] = plan.ref[0];
  fp.ref[1] = plan.ref[1];
  fp.tmode[0] = plan.tmode[0];
  fp.tmode[1] = plan.tmode[1];
  fp.bmode = plan.bmode;
  const int nrefs = plan.type == FrameType::kB ? 2 : (plan.type == FrameType::kP ? 1 : 0);
  const int P = header_.patch_grid;
  fp.affine_frac = plan.affine_frac;
  fp.translation_frac = plan.translation_frac;
  fp.blend_frac = kBlendFrac;
  fp.gamma_frac = 0;

  auto ref_frame = [&](uint32_t display) -> const Frame& {
    for (size_t i = 0; i < ref_display_.size(); ++i)
      if (ref_display_[i] == display) return refs_[i];
    throw std::runtime_error("frame " + std::to_string(plan.display) + " references frame " +
                             std::to_string(display) + ", which is not a decoded reference");
  };

  // The fits this frame's trials made so far (Fits): a plan fitted before is only predicted.
  const std::vector<int64_t> key{static_cast<int64_t>(plan.type), plan.display, plan.ref[0], plan.ref[1],
                                 static_cast<int64_t>(plan.tmode[0]), static_cast<int64_t>(plan.tmode[1]),
                                 static_cast<int64_t>(plan.bmode), plan.affine_frac, plan.translation_frac,
                                 plan.even_blend, plan.repeat};
  bool fitted = false;
  {
    const std::lock_guard<std::mutex> hold(fits_mu_);
    if (fits_.target.n != target.n || fits_.target.c != target.c) {
      fits_ = Fits{};
      fits_.target = target;
    }
    const auto it = fits_.side.find(key);
    if (it != fits_.side.end()) {
      fp = it->second;
      fitted = true;
    }
  }
  const SampleRect all{0, n, 0, n};

  // Transforms: least-squares fits of each reference onto the target (thesis eq. 5.1).
  for (int r = 0; r < nrefs && !fitted; ++r) {
    const Frame& src = ref_frame(plan.ref[r]);
    const int count = transform_count(header_, plan.tmode[r]);
    fp.affine[r].assign(static_cast<size_t>(count) * kAffineCoefs, 0);
    if (count == 0) continue;  // identity: nothing to fit
    std::vector<std::array<int64_t, kAffineSums>> sums;  // the whole grid, then each patch
    {
      const std::lock_guard<std::mutex> hold(fits_mu_);
      const auto it = fits_.affine.find(plan.ref[r]);
      if (it != fits_.affine.end()) sums = it->second;
    }
    if (sums.empty()) {
      const std::vector<SampleRect> rects = patch_rects(n, P, header_.overlap);
      const CellSums<kAffineSums> cells = affine_sums(src, target, rects);
      sums.push_back(cells.over(all));
      for (const SampleRect& rect : rects) sums.push_back(cells.over(rect));
      const std::lock_guard<std::mutex> hold(fits_mu_);  // fits_ is this target's (above)
      fits_.affine[plan.ref[r]] = sums;
    }
    double global[12];
    fit_affine(sums[0], global, nullptr, 1e-9);
    const double ridge = 10;  // measured on cowheavy at 4 bpv: 1e-3 -> 11.4, 10 -> 9.7, 100 -> 9.5 (x 1e-4 L2)
    for (int p = 0; p < count; ++p) {
      double a[12];
      if (count == 1) {
        std::copy(global, global + 12, a);
      } else {
        fit_affine(sums[static_cast<size_t>(p) + 1], a, global, ridge);
      }
      // The stream carries the transform about the patch's centre sample k (§10):
      // y = A (x - k) + k + d, so d = A k + t - k, the displacement of the centre.
      int32_t ctr[kMaxPatchGrid * kMaxPatchGrid * kChannels];
      const Sample* planes[3] = {src.plane(0), src.plane(1), src.plane(2)};
      affine_centers(planes, n, 0, P, count, ctr);
      for (int ch = 0; ch < 3; ++ch) {
        double d = a[4 * ch + 3] - ctr[p * 3 + ch];
        for (int j = 0; j < 3; ++j) d += a[4 * ch + j] * ctr[p * 3 + j];
        a[4 * ch + 3] = d;
      }
      for (int k = 0; k < kAffineCoefs; ++k) {
        const bool tr = (k % 4) == 3;
        fp.affine[r][p * kAffineCoefs + k] = static_cast<int32_t>(
            tr ? quantize_coef(a[k], fp.translation_frac, header_.bit_depth + 1 + fp.translation_frac)
               : quantize_coef(a[k], fp.affine_frac, fp.affine_frac + 4));
      }
    }
  }
  // Blend (thesis eq. 6.5): fit alpha, beta, gamma per channel on the two transformed references.
  const Sample* const* pred = nullptr;
  auto predict = [&]() {
    const std::vector<uint8_t> payload = write_frame_payload(fp);
    FrameHeader fh;
    Status st = parse_frame_header(payload.data(), payload.size(), &fh);
    if (st == Status::kOk) st = dec->predict(fh, &pred);
    if (st != Status::kOk)
      throw std::runtime_error("frame " + std::to_string(plan.display) + ": " + status_text(st));
  };
  if (plan.type == FrameType::kB && !fitted) {
    const int count = blend_count(header_, plan.bmode);
    auto every_blend = [&](int32_t alpha, int32_t beta) {  // (alpha, beta, 0) on every patch and channel
      fp.blend.assign(static_cast<size_t>(count) * kBlendCoefs, 0);
      for (int p = 0; p < count; ++p)
        for (int c = 0; c < kChannels; ++c) {
          fp.blend[p * kBlendCoefs + 3 * c] = alpha;
          fp.blend[p * kBlendCoefs + 3 * c + 1] = beta;
        }
    };
    if (plan.repeat) {
      every_blend(1 << fp.blend_frac, 0);
    } else if (plan.even_blend) {
      every_blend(1 << (fp.blend_frac - 1), 1 << (fp.blend_frac - 1));
    } else {
      // The predictions from each reference alone, blends (1, 0, 0) and (0, 1, 0); then the fit.
      every_blend(1 << fp.blend_frac, 0);
      predict();
      const Frame p0 = frame_of(pred, n);
      every_blend(0, 1 << fp.blend_frac);
      predict();
      const Frame p1 = frame_of(pred, n);
      // Sums per channel: x = (P0, P1, 1), y = the target; x_a x_b for a <= b (6, the last the
      // sample count), then x_a y (3).
      const std::vector<SampleRect> rects = count > 1 ? patch_rects(n, P, header_.overlap) : std::vector<SampleRect>{};
      const CellSums<9 * kChannels> sums(n, rects, [&](size_t i, int64_t* t) {
        for (int c = 0; c < kChannels; ++c) {
          const int64_t x[3] = {p0.c[c][i], p1.c[c][i], 1}, y = target.c[c][i];
          int k = 9 * c;
          for (int a = 0; a < 3; ++a)
            for (int b = a; b < 3; ++b) t[k++] = x[a] * x[b];
          for (int a = 0; a < 3; ++a) t[k++] = x[a] * y;
        }
      });
      for (int p = 0; p < count; ++p) {
        const std::array<int64_t, 9 * kChannels> s = sums.over(count == 1 ? all : rects[static_cast<size_t>(p)]);
        for (int c = 0; c < kChannels; ++c) {
          Eigen::Matrix3d ata;
          Eigen::Vector3d atb;
          int k = 9 * c;
          for (int a = 0; a < 3; ++a)
            for (int b = a; b < 3; ++b) ata(a, b) = ata(b, a) = static_cast<double>(s[static_cast<size_t>(k++)]);
          for (int a = 0; a < 3; ++a) atb(a) = static_cast<double>(s[static_cast<size_t>(k++)]);
          const double ridge = 1e-6 * (ata.trace() + 1.0);
          Eigen::Matrix3d reg = ata;
          reg(0, 0) += ridge;
          reg(1, 1) += ridge;
          const Eigen::Vector3d prior(0.5, 0.5, 0.0);
          const Eigen::Vector3d s = reg.ldlt().solve(atb + ridge * prior);
          fp.blend[p * kBlendCoefs + 3 * c] = static_cast<int32_t>(quantize_coef(s(0), fp.blend_frac, fp.blend_frac + 2));
          fp.blend[p * kBlendCoefs + 3 * c + 1] = static_cast<int32_t>(quantize_coef(s(1), fp.blend_frac, fp.blend_frac + 2));
          fp.blend[p * kBlendCoefs + 3 * c + 2] = static_cast<int32_t>(
              quantize_coef(s(2), fp.gamma_frac, header_.bit_depth + 1 + fp.gamma_frac));
        }
      }
    }
  }
  if (!fitted) {
    const std::lock_guard<std::mutex> hold(fits_mu_);
    fits_.side[key] = fp;
  }
  predict();

  // Residual and forward wavelet, the channels at once on the pool; the estimate.
  const size_t area = static_cast<size_t>(n) * n;
  std::vector<uint64_t> mag(kChannels * area);
  for_chunks(kChannels, 1, [&](size_t c, size_t, size_t) {
    std::vector<Coef>& res = su.res[c];
    std::vector<Coef> line(area);
    res.resize(area);
    for (size_t i = 0; i < area; ++i) res[i] = target.c[c][i] - (pred ? pred[c][i] : 0);
    if (fdwt(res.data(), n, header_.levels, header_.filter, header_.bit_depth, line.data()) != Status::kOk)
      throw std::runtime_error("frame " + std::to_string(plan.display) + ": residual outside the idwt datapath");
    coded_magnitudes(res.data(), ChannelParams{n, header_.levels, header_.bit_depth, header_.shifts, 0},
                     mag.data() + c * area);
  });
  su.side_bytes = write_side(fp).size();
  su.estimate = estimate_cost(mag, plan.budget_bytes, su.side_bytes);
  return su;
}

uint64_t StreamEncoder::repeat_bytes() {
  FrameParams fp;  // as setup_on sets a repeat up, with empty channels
  fp.type = FrameType::kB;
  fp.blend_frac = kBlendFrac;
  fp.gamma_frac = 0;
  fp.blend.assign(kBlendCoefs, 0);
  for (int c = 0; c < kChannels; ++c) {
    fp.blend[3 * c] = 1 << fp.blend_frac;
    fp.cut[c] = 0;
  }
  return kPacketOverhead + write_frame_payload(fp).size();
}

Trial StreamEncoder::trial_on(int lane, const FramePlan& plan, const Frame& target, double cut_for_sse) {
  Setup su = setup_on(lane, plan, target);
  return code(lane, su, target, cut_for_sse);
}

Trial StreamEncoder::code(int lane, Setup& su, const Frame& target, double cut_for_sse) {
  Decoder* dec = lanes_[lane].dec.get();
  const FramePlan& plan = su.plan;
  FrameParams& fp = su.fp;
  const int n = header_.n;
  const size_t area = static_cast<size_t>(n) * n;
  const std::vector<uint8_t> side = write_side(fp);
  // The budget covers the whole packet: framing, the fixed frame header, side information.
  const uint64_t fixed = kPacketOverhead + 39 + side.size();
  const uint64_t budget = cut_for_sse > 0 || plan.budget_bytes == UINT64_MAX ? UINT64_MAX
                          : (plan.budget_bytes > fixed ? plan.budget_bytes - fixed : 0);
  // An I-frame's budget is split in proportion to the channels' lossless sizes, a P- or B-frame's
  // at one bit-plane pass (split_budget). Measured by gv eval's surface L2 (docs/results.md's
  // rows): the pass split lowers every P-global and auto cell but raises I-only in five of eight
  // (horse-gallop at 1 bpvf: 24.15 against 22.98), though it leaves less sample error (choosing
  // per I-frame by sample error gave 23.02). Not yet understood; a guess: the channel of the
  // shape's thin axis, which the size split gives more, carries most of the normal error.
  const bool by_size = plan.type == FrameType::kI && budget != UINT64_MAX;
  // Embedded coding, the channels at once on the pool, each only as far as the budget can reach
  // (an I-frame's in full: its split needs the lossless sizes).
  for_chunks(kChannels, 1, [&](size_t c, size_t, size_t) {
    const ChannelParams cp{n, header_.levels, header_.bit_depth, header_.shifts, 0};
    const Status st = encode_channel(su.res[c].data(), cp, &fp.channel[c], budget == UINT64_MAX || by_size ? SIZE_MAX : budget);
    if (st != Status::kOk)
      throw std::runtime_error("frame " + std::to_string(plan.display) + ": " + status_text(st));
  });
  uint64_t total = 0;
  for (int c = 0; c < kChannels; ++c) total += fp.channel[c].bytes.size();
  auto set_cut = [&](uint64_t b) {
    if (!by_size) return split_budget(fp.channel, subband_count(header_.levels), b, fp.cut);
    for (int c = 0; c < kChannels; ++c)
      fp.cut[c] = total == 0 ? UINT32_MAX : static_cast<uint32_t>(std::min<uint64_t>(fp.channel[c].bytes.size(), b * fp.channel[c].bytes.size() / total));
  };
  Trial t;
  t.plan = plan;
  auto run = [&]() {
    t.payload = write_frame_payload(fp);
    const RefBuffer saved = dec->refs();
    DecodedFrame df;
    const Status st = dec->decode_frame(t.payload.data(), t.payload.size(), &df);
    dec->set_refs(saved);
    if (st != Status::kOk)
      throw std::runtime_error("frame " + std::to_string(plan.display) + ": model rejected it: " + status_text(st));
    t.recon = frame_of(df.plane, n);
    t.sse = 0;
    for (int c = 0; c < kChannels; ++c)
      for (size_t i = 0; i < area; ++i) {
        const double e = static_cast<double>(t.recon.c[c][i]) - target.c[c][i];
        t.sse += e * e;
      }
  };
  if (cut_for_sse > 0) {
    uint64_t lo = 0, hi = total;  // find the least total that reaches the target
    set_cut(hi);
    run();
    if (t.sse <= cut_for_sse) {
      while (hi - lo > std::max<uint64_t>(8, total / 256)) {
        const uint64_t mid = (lo + hi) / 2;
        set_cut(mid);
        run();
        if (t.sse <= cut_for_sse) hi = mid;
        else lo = mid;
      }
      set_cut(hi);
      run();
    }
  } else if (plan.lambda > 0 || plan.measure_slope) {
    // The slope at a cut b: the error the last d bytes before it took off, a byte (d about 3% of
    // b: the bit-plane passes step the curve, a single byte's difference is noise).
    auto slope_at = [&](uint64_t b) {
      const uint64_t d = std::max<uint64_t>(16, b / 32);
      double before = HUGE_VAL;
      if (b >= d) {
        set_cut(b - d);
        run();
        before = t.sse;
      }
      set_cut(b);
      run();  // t at the cut b
      return b >= d ? (before - t.sse) / static_cast<double>(d) : HUGE_VAL;
    };
    const uint64_t cap = std::min({total, budget, plan.payload_cap});
    if (plan.measure_slope) {
      t.slope = slope_at(cap);
    } else {
      // Bisect for the cut where the slope falls to lambda (embedded coding: the slope falls
      // as the cut grows, up to the passes' steps): every byte before it takes off more than
      // lambda, the next ones less.
      uint64_t lo = 0, hi = cap;
      if (slope_at(hi) <= plan.lambda) {  // else every byte to the cap is worth it (t is there)
        while (hi - lo > std::max<uint64_t>(8, hi / 128)) {
          const uint64_t mid = (lo + hi) / 2;
          if (slope_at(mid) > plan.lambda) lo = mid;
          else hi = mid;
        }
        set_cut(lo);
        run();
      }
    }
  } else {
    set_cut(budget);
    run();
  }
  t.side_bytes = side.size();
  t.payload_bytes = 0;
  for (int c = 0; c < kChannels; ++c) t.payload_bytes += std::min<uint64_t>(fp.channel[c].bytes.size(), fp.cut[c]);
  return t;
}

void StreamEncoder::commit(const Trial& t) {
  {
    const std::lock_guard<std::mutex> hold(fits_mu_);  // the next frame's fits are its own
    fits_ = Fits{};
  }
  const uint64_t offset = stream_.size();
  append_packet(stream_, PacketType::kFrame, t.payload);
  for (Lane& l : lanes_) {
    DecodedFrame df;
    const Status st = l.dec->decode_frame(t.payload.data(), t.payload.size(), &df);
    if (st != Status::kOk)
      throw std::runtime_error("frame " + std::to_string(t.plan.display) + ": model rejected it: " + status_text(st));
    last_ = frame_of(df.plane, header_.n);
    if (last_.c != t.recon.c)
      throw std::runtime_error("internal: the model decoded frame " + std::to_string(t.plan.display) + " differently twice");
  }
  if (t.plan.type != FrameType::kB) {
    // Mirror the model's two-slot reference buffer.
    if (refs_.size() == 2) {
      refs_.erase(refs_.begin());
      ref_display_.erase(ref_display_.begin());
    }
    refs_.push_back(last_);
    ref_display_.push_back(t.plan.display);
  }
  info_.push_back({t.plan.display, t.plan.type, offset, stream_.size() - offset, t.side_bytes, t.payload_bytes});
  index_.push_back({t.plan.display, t.plan.type, offset});
}

uint64_t StreamEncoder::index_bytes(size_t frames) {
  std::vector<uint8_t> out;
  append_index(out, std::vector<IndexEntry>(frames));
  return out.size();
}

std::vector<uint8_t> StreamEncoder::finish() {
  std::vector<uint8_t> out = stream_;
  append_index(out, index_);
  return out;
}

}  // namespace gv
