// gv encoder half: header, side-information and packet writers (docs/bitstream.md §3-§6).
#include "syntax_enc.hpp"

#include <algorithm>
#include <cmath>

#include "bits_enc.hpp"
#include "idwt.hpp"

namespace gv {

std::vector<uint8_t> default_shifts(Filter f, int levels) {
  // Synthesis-basis norm of each level, measured by running idwt on an impulse placed in that
  // level's HH band (and in the LL band) of a (2^min(L,8)+1)^2 grid; deeper levels extrapolate
  // the last per-level gain. shift = round(log2(norm / norm(HH_1))), clamped to 0..6.
  const int lv = std::min(levels, 8);
  const int n = (1 << lv) + 1;
  std::vector<Coef> data(static_cast<size_t>(n) * n), tmp(static_cast<size_t>(n) * n);
  auto norm_at = [&](int row, int col) {
    std::fill(data.begin(), data.end(), 0);
    constexpr int kImpulse = 1 << 12;
    data[static_cast<size_t>(row) * n + col] = kImpulse;
    idwt(data.data(), n, lv, f, 16, tmp.data());
    double e = 0;
    for (Coef v : data) e += static_cast<double>(v) * v;
    return std::sqrt(e) / kImpulse;
  };
  std::vector<double> norm(static_cast<size_t>(levels) + 1);
  for (int l = 1; l <= lv; ++l) {
    const int half = 1 << (l - 1), step = 1 << l;
    const int mid = ((n - 1) / 2 / step) * step + half;  // an HH position near the centre
    norm[l - 1] = norm_at(mid, mid);
  }
  norm[lv] = norm_at((n - 1) / 2 / (1 << lv) * (1 << lv), 0);
  if (levels > lv) {
    const double gain = lv >= 2 ? norm[lv - 1] / norm[lv - 2] : 2.0;
    const double ll_ratio = norm[lv] / norm[lv - 1];
    for (int l = lv + 1; l <= levels; ++l) norm[l - 1] = norm[l - 2] * gain;
    norm[levels] = norm[levels - 1] * ll_ratio;
  }
  std::vector<uint8_t> s(static_cast<size_t>(levels) + 1);
  for (int i = 0; i <= levels; ++i) {
    const long v = std::lround(std::log2(norm[i] / norm[0]));
    s[i] = static_cast<uint8_t>(std::clamp<long>(v, 0, kMaxShift));
  }
  return s;
}

std::vector<uint16_t> default_weight_table(int overlap) {
  // w(d) = 0.5 * erfc(k * (d/O - c)); c, k chosen so w(0.7 O) = 0.1 and w(0) ~ 1 (Table 6.2).
  std::vector<uint16_t> t(static_cast<size_t>(overlap));
  const double c = 0.35, k = 1.2816 / (0.7 - c) / std::sqrt(2.0);  // erfc(z)/2 = 0.1 at z = 0.906
  for (int d = 1; d <= overlap; ++d) {
    const double x = static_cast<double>(d) / overlap;
    double w = 0.5 * std::erfc(k * (x - c)) * 256.0;
    int v = static_cast<int>(std::lround(w));
    if (v < 1) v = 1;
    if (v > 256) v = 256;
    if (d > 1 && v > t[d - 2]) v = t[d - 2];
    t[d - 1] = static_cast<uint16_t>(v);
  }
  return t;
}

std::vector<uint8_t> write_sequence_payload(const SequenceParams& p) {
  ByteWriter w;
  w.u8(kVersion);
  w.u8(0);
  w.u16(static_cast<uint32_t>(p.n));
  w.u8(static_cast<uint32_t>(p.levels));
  w.u8(static_cast<uint32_t>(p.filter));
  w.u8(static_cast<uint32_t>(p.bit_depth));
  w.u8(static_cast<uint32_t>(p.patch_grid));
  const std::vector<uint8_t> shifts = p.shifts.empty() ? default_shifts(p.filter, p.levels) : p.shifts;
  for (int i = 0; i <= p.levels; ++i) w.u8(shifts.at(i));
  for (int c = 0; c < kChannels; ++c) w.s32(p.origin[c]);
  for (int c = 0; c < kChannels; ++c) w.u32(p.step[c]);
  w.u8(static_cast<uint32_t>(p.exponent));
  w.u16(static_cast<uint32_t>(p.fps_num));
  w.u16(static_cast<uint32_t>(p.fps_den));
  w.u32(p.frame_count);
  const std::vector<uint16_t> table =
      p.weight_table.empty() ? default_weight_table(p.overlap) : p.weight_table;
  w.u16(static_cast<uint32_t>(p.overlap));
  for (int d = 0; d < p.overlap; ++d) w.u16(table.at(d));
  w.u16(static_cast<uint32_t>(p.stitch.groups.size()));
  for (const auto& g : p.stitch.groups) {
    w.u8(static_cast<uint32_t>(g.size()));
    for (uint16_t q : g) w.u16(q);
  }
  w.u16(static_cast<uint32_t>(p.stitch.runs.size()));
  for (const StitchRun& r : p.stitch.runs) {
    w.u16(r.a);
    w.u16(r.b);
    w.u16(r.length);
    w.u8(r.dir);
  }
  return std::move(w.data());
}

namespace {
// Side of the patch grid from a transform count (P*P patches).
int grid_of(size_t count) {
  int g = 1;
  while (static_cast<size_t>(g) * g < count) ++g;
  return g;
}
}  // namespace

std::vector<uint8_t> write_side(const FrameParams& f) {
  BitWriter bw;
  const int refs = f.type == FrameType::kB ? 2 : (f.type == FrameType::kP ? 1 : 0);
  for (int r = 0; r < refs; ++r) {
    const std::vector<int32_t>& a = f.affine[r];
    const size_t count = f.tmode[r] == TransformMode::kIdentity ? 0 : a.size() / kAffineCoefs;
    for (size_t p = 0; p < count; ++p)
      for (int k = 0; k < kAffineCoefs; ++k) {
        int64_t pred;
        const int q = neighbour_patch(static_cast<int>(p), grid_of(count));
        if (q >= 0) pred = a[q * kAffineCoefs + k];
        else pred = ((k % 4) != 3 && k / 4 == k % 4) ? (int64_t{1} << f.affine_frac) : 0;
        bw.se(static_cast<int32_t>(a[p * kAffineCoefs + k] - pred));
      }
  }
  if (f.type == FrameType::kB) {
    const size_t count = f.blend.size() / kBlendCoefs;
    for (size_t p = 0; p < count; ++p)
      for (int k = 0; k < kBlendCoefs; ++k) {
        int64_t pred;
        const int q = neighbour_patch(static_cast<int>(p), grid_of(count));
        if (q >= 0) pred = f.blend[q * kBlendCoefs + k];
        else pred = (k % 3) == 2 ? 0 : (int64_t{1} << (f.blend_frac - 1));
        bw.se(static_cast<int32_t>(f.blend[p * kBlendCoefs + k] - pred));
      }
  }
  return bw.data();
}

std::vector<uint8_t> write_frame_payload(const FrameParams& f) {
  ByteWriter w;
  w.u8(static_cast<uint32_t>(f.type));
  w.u8(static_cast<uint32_t>(f.tmode[0]));
  w.u8(static_cast<uint32_t>(f.tmode[1]));
  w.u8(static_cast<uint32_t>(f.bmode));
  w.u32(f.display);
  w.u32(f.ref[0]);
  w.u32(f.ref[1]);
  w.u8(static_cast<uint32_t>(f.affine_frac));
  w.u8(static_cast<uint32_t>(f.translation_frac));
  w.u8(static_cast<uint32_t>(f.blend_frac));
  w.u8(static_cast<uint32_t>(f.gamma_frac));
  const std::vector<uint8_t> side = write_side(f);
  w.u32(static_cast<uint32_t>(side.size()));
  w.bytes(side);
  for (int c = 0; c < kChannels; ++c) {
    const EncodedChannel& ch = f.channel[c];
    const size_t keep = std::min<size_t>(ch.bytes.size(), f.cut[c]);
    w.u8(static_cast<uint32_t>(ch.top_plane));
    w.u32(static_cast<uint32_t>(keep));
    w.bytes(ch.bytes.data(), keep);
  }
  return std::move(w.data());
}

void append_packet(std::vector<uint8_t>& out, PacketType type, const std::vector<uint8_t>& payload) {
  const size_t at = out.size();
  ByteWriter w;
  for (uint8_t b : kSync) w.u8(b);
  w.u8(static_cast<uint32_t>(type));
  w.u8(0);
  w.u32(static_cast<uint32_t>(payload.size()));
  out.insert(out.end(), w.data().begin(), w.data().end());
  out.insert(out.end(), payload.begin(), payload.end());
  const uint32_t crc = crc32(out.data() + at + 4, kPacketHeaderBytes - 4 + payload.size());
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(crc >> (8 * i)));
}

void append_index(std::vector<uint8_t>& out, const std::vector<IndexEntry>& entries) {
  ByteWriter w;
  w.u32(static_cast<uint32_t>(entries.size()));
  for (const IndexEntry& e : entries) {
    w.u32(e.display);
    w.u8(static_cast<uint32_t>(e.type));
    w.u64(e.offset);
  }
  const uint64_t at = out.size();
  append_packet(out, PacketType::kIndex, w.data());
  ByteWriter f;
  f.u64(at);
  for (uint8_t b : kFooterMagic) f.u8(b);
  out.insert(out.end(), f.data().begin(), f.data().end());
}

}  // namespace gv
