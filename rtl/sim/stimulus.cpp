// Stress streams for the co-simulations (stimulus.hpp).
#include "rtl/sim/stimulus.hpp"

#include <random>
#include <stdexcept>

#include "model/entropy_enc.hpp"
#include "model/syntax_enc.hpp"

namespace gv::sim {

std::vector<uint8_t> stress_stream(int n, Filter filter, uint32_t seed) {
  std::mt19937 rng(seed);
  SequenceParams sp;
  sp.n = n;
  sp.levels = 3;
  sp.filter = filter;
  sp.bit_depth = 16;
  sp.shifts.assign(sp.levels + 1, 0);  // no weighting: every coefficient may use the whole range
  sp.patch_grid = 2;
  sp.overlap = (n - 1) / 4;
  const int e = n - 1;  // a torus: the corners are one vertex, opposite edges are one seam
  sp.stitch.groups.push_back({0, static_cast<uint16_t>(e), static_cast<uint16_t>(2 * e), static_cast<uint16_t>(3 * e)});
  sp.stitch.runs.push_back({1, static_cast<uint16_t>(3 * e - 1), static_cast<uint16_t>(e - 1), 0});
  sp.stitch.runs.push_back({static_cast<uint16_t>(e + 1), static_cast<uint16_t>(4 * e - 1), static_cast<uint16_t>(e - 1), 0});

  // Coefficients uniform within +-2^bits, clipped to the datapath range [-2^(B+7), 2^(B+7) - 1].
  const int32_t lo = -(int32_t{1} << (sp.bit_depth + 7)), hi = (int32_t{1} << (sp.bit_depth + 7)) - 1;
  auto channel = [&](int bits, EncodedChannel* out) {
    std::uniform_int_distribution<int32_t> u(-(int32_t{1} << bits), int32_t{1} << bits);
    std::vector<Coef> c(static_cast<size_t>(n) * n);
    for (Coef& v : c) v = std::min(hi, std::max(lo, u(rng)));
    const ChannelParams prm{n, sp.levels, sp.bit_depth, sp.shifts.data(), 0};
    if (encode_channel(c.data(), prm, out) != Status::kOk) throw std::logic_error("stress_stream: encode_channel");
  };
  // A value within |v| < 2^lim_bits around `centre`, spread over 2^spread_bits.
  auto coef = [&](int64_t centre, int spread_bits, int lim_bits) {
    std::uniform_int_distribution<int64_t> u(-(int64_t{1} << spread_bits), int64_t{1} << spread_bits);
    const int64_t lim = (int64_t{1} << lim_bits) - 1;
    return static_cast<int32_t>(std::min(lim, std::max(-lim, centre + u(rng))));
  };

  std::vector<uint8_t> out;
  append_packet(out, PacketType::kSequence, write_sequence_payload(sp));
  struct Plan {
    FrameType type;
    uint32_t display, ref0, ref1;
    TransformMode t0, t1;
    BlendMode bmode;
    int residual_bits;  // coefficient spread
  };
  const TransformMode kG = TransformMode::kGlobal, kL = TransformMode::kLocal, kId = TransformMode::kIdentity;
  const Plan plans[] = {
      {FrameType::kI, 0, 0, 0, kId, kId, BlendMode::kGlobal, sp.bit_depth + 8},  // all clamps
      {FrameType::kP, 3, 0, 0, kL, kId, BlendMode::kGlobal, 10},
      {FrameType::kB, 1, 0, 3, kL, kG, BlendMode::kLocal, 12},
      {FrameType::kB, 2, 0, 3, kId, kL, BlendMode::kGlobal, sp.bit_depth + 2},
      {FrameType::kP, 6, 3, 0, kG, kId, BlendMode::kGlobal, sp.bit_depth},
      {FrameType::kB, 4, 3, 6, kG, kId, BlendMode::kLocal, 6},
      {FrameType::kI, 7, 0, 0, kId, kId, BlendMode::kGlobal, sp.bit_depth - 2},
  };
  for (const Plan& p : plans) {
    FrameParams f;
    f.type = p.type;
    f.display = p.display;
    f.ref[0] = p.ref0;
    f.ref[1] = p.ref1;
    const int refs = p.type == FrameType::kB ? 2 : (p.type == FrameType::kP ? 1 : 0);
    const TransformMode tm[2] = {p.t0, p.t1};
    for (int r = 0; r < refs; ++r) {
      f.tmode[r] = tm[r];
      const int count = tm[r] == kId ? 0 : (tm[r] == kG ? 1 : sp.patch_grid * sp.patch_grid);
      for (int q = 0; q < count; ++q)
        for (int k = 0; k < kAffineCoefs; ++k) {
          const bool translation = k % 4 == 3;
          if (translation) {
            f.affine[r].push_back(coef(0, sp.bit_depth + f.translation_frac - 2, sp.bit_depth + 1 + f.translation_frac));
          } else {
            const int64_t diag = k / 4 == k % 4 ? int64_t{1} << f.affine_frac : 0;
            f.affine[r].push_back(coef(diag, f.affine_frac - 1 - (r + q) % 3, f.affine_frac + 4));
          }
        }
    }
    if (refs == 2) {
      f.bmode = p.bmode;
      const int count = p.bmode == BlendMode::kGlobal ? 1 : sp.patch_grid * sp.patch_grid;
      for (int q = 0; q < count; ++q)
        for (int k = 0; k < kBlendCoefs; ++k) {
          if (k % 3 == 2) f.blend.push_back(coef(0, sp.bit_depth + f.gamma_frac - 3, sp.bit_depth + 1 + f.gamma_frac));
          else f.blend.push_back(coef(int64_t{1} << (f.blend_frac - 1), f.blend_frac - 1, f.blend_frac + 2));
        }
    }
    for (int c = 0; c < kChannels; ++c) channel(p.residual_bits - c, &f.channel[c]);
    append_packet(out, PacketType::kFrame, write_frame_payload(f));
  }
  return out;
}

}  // namespace gv::sim
