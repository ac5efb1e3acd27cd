// gv host: closed-loop stream encoder (see encoder.hpp).
#include "host/encoder.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "host/io.hpp"
#include "model/idwt.hpp"

namespace gv {

std::vector<FramePlan> plan_gop(int frames, int gop, int bframes, TransformMode pmode,
                                BlendMode bmode) {
  // Closed GOPs: references at g, g + (b+1), g + 2(b+1), ... and at the GOP's last frame; the
  // frames between two references are B-frames of both.
  std::vector<FramePlan> out;
  if (gop < 1) gop = 1;
  if (bframes < 0) bframes = 0;
  for (int g = 0; g < frames; g += gop) {
    const int end = std::min(frames, g + gop);
    int prev = -1;
    for (int a = g; a < end; a = (a + bframes + 1 < end || a == end - 1) ? a + bframes + 1 : end - 1) {
      FramePlan ref;
      ref.display = static_cast<uint32_t>(a);
      if (prev < 0) {
        ref.type = FrameType::kI;
      } else {
        ref.type = FrameType::kP;
        ref.ref[0] = static_cast<uint32_t>(prev);
        ref.tmode[0] = pmode;
      }
      out.push_back(ref);
      for (int b = prev + 1; prev >= 0 && b < a; ++b) {
        FramePlan bp;
        bp.type = FrameType::kB;
        bp.display = static_cast<uint32_t>(b);
        bp.ref[0] = static_cast<uint32_t>(prev);
        bp.ref[1] = static_cast<uint32_t>(a);
        bp.tmode[0] = bp.tmode[1] = pmode;
        bp.bmode = bmode;
        out.push_back(bp);
      }
      prev = a;
      if (a == end - 1) break;
    }
  }
  return out;
}

void fit_affine(const Frame& src, const Frame& dst, const std::vector<double>& w, double out[12]) {
  Eigen::Matrix4d ata = Eigen::Matrix4d::Zero();
  Eigen::Matrix<double, 4, 3> atb = Eigen::Matrix<double, 4, 3>::Zero();
  const size_t area = static_cast<size_t>(src.n) * src.n;
  for (size_t i = 0; i < area; ++i) {
    const double wi = w.empty() ? 1.0 : w[i];
    if (wi <= 0) continue;
    const Eigen::Vector4d x(src.c[0][i], src.c[1][i], src.c[2][i], 1.0);
    const Eigen::Vector3d y(dst.c[0][i], dst.c[1][i], dst.c[2][i]);
    ata += wi * x * x.transpose();
    atb += wi * x * y.transpose();
  }
  // A small ridge towards the identity keeps degenerate (flat) patches well posed.
  const double ridge = 1e-6 * (ata.trace() + 1.0);
  Eigen::Matrix<double, 4, 3> prior = Eigen::Matrix<double, 4, 3>::Zero();
  prior(0, 0) = prior(1, 1) = prior(2, 2) = 1.0;
  Eigen::Matrix4d reg = ata;
  for (int k = 0; k < 3; ++k) reg(k, k) += ridge;
  const Eigen::Matrix<double, 4, 3> sol = reg.ldlt().solve(atb + ridge * prior);
  for (int c = 0; c < 3; ++c)
    for (int j = 0; j < 4; ++j) out[4 * c + j] = sol(j, c);
}

namespace {

int64_t quantize_coef(double v, int frac, int limit_bits) {
  const double lim = std::ldexp(1.0, limit_bits) - 1;
  return static_cast<int64_t>(std::clamp(std::round(std::ldexp(v, frac)), -lim, lim));
}

// Patch p's fitting mask: its block grown by `overlap` samples (thesis Tc_overlap).
std::vector<double> patch_mask(int n, int P, int p, int overlap) {
  std::vector<double> w(static_cast<size_t>(n) * n, 0.0);
  const int pr = p / P, pc = p % P;
  const int r0 = std::max(0, block_begin(n, P, pr) - overlap), r1 = std::min(n, block_begin(n, P, pr + 1) + overlap);
  const int c0 = std::max(0, block_begin(n, P, pc) - overlap), c1 = std::min(n, block_begin(n, P, pc + 1) + overlap);
  for (int r = r0; r < r1; ++r)
    for (int c = c0; c < c1; ++c) w[static_cast<size_t>(r) * n + c] = 1.0;
  return w;
}

Frame frame_of(const Sample* const* planes, int n) {
  Frame f;
  f.n = n;
  const size_t area = static_cast<size_t>(n) * n;
  for (int c = 0; c < kChannels; ++c) f.c[c].assign(planes[c], planes[c] + area);
  return f;
}

}  // namespace

int default_levels(int n) {
  int l = 0;
  while (l < kMaxLevels && grid_ok(n, l + 1) && ((n - 1) >> (l + 1)) >= 2) ++l;
  return l;
}

EncodeResult encode_video(const GeometryVideo& v, const EncodeConfig& c) {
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
  StreamEncoder enc(sp);
  const std::vector<FramePlan> plan = plan_gop(frames, c.gop, c.bframes, c.pmode, c.bmode);
  const double verts = c.vertices > 0 ? c.vertices : static_cast<double>(v.n) * v.n;
  const int gop = std::min(c.gop, frames);
  Progress bar("encode " + v.name, plan.size());
  size_t done = 0;
  for (FramePlan p : plan) {
    if (!c.lossless) {
      const double share = p.type == FrameType::kI ? 1.0 : 0.3;
      const double shares = 1.0 + 0.3 * (gop - 1);
      p.budget_bytes = static_cast<uint64_t>(c.bpv * verts * gop * share / shares / 8.0);
    }
    enc.add(p, quantize(v.frames[p.display], r.q));
    r.recon[p.display] = enc.last_reconstruction();
    bar.tick(++done);
  }
  bar.finish();
  r.stream = enc.finish();
  r.info = enc.frames();
  return r;
}

StreamEncoder::StreamEncoder(const SequenceParams& seq) : seq_(seq), dec_(new Decoder) {
  seq_payload_ = write_sequence_payload(seq_);
  const Status st = parse_sequence_header(seq_payload_.data(), seq_payload_.size(), &header_);
  if (st != Status::kOk)
    throw std::runtime_error(std::string("sequence parameters rejected: ") + status_text(st));
  ws_.resize(Decoder::workspace_bytes(header_, 0));
  const Status ds = dec_->start(header_, 0, ws_.data(), ws_.size());
  if (ds != Status::kOk) throw std::runtime_error(std::string("decoder start: ") + status_text(ds));
  append_packet(stream_, PacketType::kSequence, seq_payload_);
}

StreamEncoder::~StreamEncoder() = default;

void StreamEncoder::add(const FramePlan& plan, const Frame& target) {
  const int n = header_.n;
  if (target.n != n) throw std::runtime_error("frame size differs from the sequence grid");
  FrameParams fp;
  fp.type = plan.type;
  fp.display = plan.display;
  fp.ref[0] = plan.ref[0];
  fp.ref[1] = plan.ref[1];
  fp.tmode[0] = plan.tmode[0];
  fp.tmode[1] = plan.tmode[1];
  fp.bmode = plan.bmode;
  const int nrefs = plan.type == FrameType::kB ? 2 : (plan.type == FrameType::kP ? 1 : 0);
  const int P = header_.patch_grid;

  auto ref_frame = [&](uint32_t display) -> const Frame& {
    for (size_t i = 0; i < ref_display_.size(); ++i)
      if (ref_display_[i] == display) return refs_[i];
    throw std::runtime_error("frame " + std::to_string(plan.display) + " references frame " +
                             std::to_string(display) + ", which is not a decoded reference");
  };

  // Transforms: least-squares fits of each reference onto the target (thesis eq. 5.1).
  for (int r = 0; r < nrefs; ++r) {
    const Frame& src = ref_frame(plan.ref[r]);
    const int count = transform_count(header_, plan.tmode[r]);
    fp.affine[r].assign(static_cast<size_t>(count) * kAffineCoefs, 0);
    for (int p = 0; p < count; ++p) {
      double a[12];
      const std::vector<double> mask =
          count == 1 ? std::vector<double>{} : patch_mask(n, P, p, header_.overlap);
      fit_affine(src, target, mask, a);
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
    if (st == Status::kOk) st = dec_->predict(fh, &pred);
    if (st != Status::kOk)
      throw std::runtime_error("frame " + std::to_string(plan.display) + ": " + status_text(st));
  };
  if (plan.type == FrameType::kB) {
    // Predictions from each reference alone: blend with (1, 0, 0) and (0, 1, 0).
    const int count = blend_count(header_, plan.bmode);
    Frame p0, p1;
    for (int which = 0; which < 2; ++which) {
      fp.blend.assign(static_cast<size_t>(count) * kBlendCoefs, 0);
      for (int p = 0; p < count; ++p)
        for (int c = 0; c < kChannels; ++c)
          fp.blend[p * kBlendCoefs + 3 * c + which] = 1 << fp.blend_frac;
      predict();
      (which == 0 ? p0 : p1) = frame_of(pred, n);
    }
    for (int p = 0; p < count; ++p) {
      const std::vector<double> mask =
          count == 1 ? std::vector<double>{} : patch_mask(n, P, p, header_.overlap);
      for (int c = 0; c < kChannels; ++c) {
        Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
        Eigen::Vector3d atb = Eigen::Vector3d::Zero();
        for (size_t i = 0; i < static_cast<size_t>(n) * n; ++i) {
          if (!mask.empty() && mask[i] <= 0) continue;
          const Eigen::Vector3d x(p0.c[c][i], p1.c[c][i], 1.0);
          ata += x * x.transpose();
          atb += x * static_cast<double>(target.c[c][i]);
        }
        const double ridge = 1e-6 * (ata.trace() + 1.0);
        Eigen::Matrix3d reg = ata;
        reg(0, 0) += ridge;
        reg(1, 1) += ridge;
        const Eigen::Vector3d prior(0.5, 0.5, 0.0);
        const Eigen::Vector3d s = reg.ldlt().solve(atb + ridge * Eigen::Vector3d(prior(0), prior(1), 0));
        fp.blend[p * kBlendCoefs + 3 * c] = static_cast<int32_t>(quantize_coef(s(0), fp.blend_frac, fp.blend_frac + 2));
        fp.blend[p * kBlendCoefs + 3 * c + 1] = static_cast<int32_t>(quantize_coef(s(1), fp.blend_frac, fp.blend_frac + 2));
        fp.blend[p * kBlendCoefs + 3 * c + 2] = static_cast<int32_t>(
            quantize_coef(s(2), fp.gamma_frac, header_.bit_depth + 1 + fp.gamma_frac));
      }
    }
  }
  predict();

  // Residual, forward wavelet, embedded coding.
  const size_t area = static_cast<size_t>(n) * n;
  std::vector<Coef> res(area), line(area);
  for (int c = 0; c < kChannels; ++c) {
    for (size_t i = 0; i < area; ++i) res[i] = target.c[c][i] - (pred ? pred[c][i] : 0);
    if (fdwt(res.data(), n, header_.levels, header_.filter, header_.bit_depth, line.data()) != Status::kOk)
      throw std::runtime_error("frame " + std::to_string(plan.display) + ": residual outside the idwt datapath");
    const ChannelParams cp{n, header_.levels, header_.bit_depth, header_.shifts, 0};
    const Status st = encode_channel(res.data(), cp, &fp.channel[c]);
    if (st != Status::kOk)
      throw std::runtime_error("frame " + std::to_string(plan.display) + ": " + status_text(st));
  }
  // Rate: cut the embedded payloads to the budget, in proportion to their lossless sizes.
  uint64_t total = 0;
  for (int c = 0; c < kChannels; ++c) total += fp.channel[c].bytes.size();
  const std::vector<uint8_t> side = write_side(fp);
  if (plan.budget_bytes != UINT64_MAX && total > 0) {
    const uint64_t avail = plan.budget_bytes > side.size() ? plan.budget_bytes - side.size() : 0;
    for (int c = 0; c < kChannels; ++c)
      fp.cut[c] = static_cast<uint32_t>(std::min<uint64_t>(
          fp.channel[c].bytes.size(), avail * fp.channel[c].bytes.size() / total));
  }
  const std::vector<uint8_t> payload = write_frame_payload(fp);

  // Closed loop: the model decodes what was written; that is the reconstruction.
  const uint64_t offset = stream_.size();
  append_packet(stream_, PacketType::kFrame, payload);
  DecodedFrame df;
  const Status st = dec_->decode_frame(payload.data(), payload.size(), &df);
  if (st != Status::kOk)
    throw std::runtime_error("frame " + std::to_string(plan.display) + ": model rejected it: " + status_text(st));
  last_ = frame_of(df.plane, n);
  if (plan.type != FrameType::kB) {
    // Mirror the model's two-slot reference buffer.
    if (refs_.size() == 2) {
      refs_.erase(refs_.begin());
      ref_display_.erase(ref_display_.begin());
    }
    refs_.push_back(last_);
    ref_display_.push_back(plan.display);
  }
  uint64_t pay = 0;
  for (int c = 0; c < kChannels; ++c) pay += std::min<uint64_t>(fp.channel[c].bytes.size(), fp.cut[c]);
  info_.push_back({plan.display, plan.type, offset, stream_.size() - offset, side.size(), pay});
  index_.push_back({plan.display, plan.type, offset});
}

std::vector<uint8_t> StreamEncoder::finish() {
  std::vector<uint8_t> out = stream_;
  append_index(out, index_);
  return out;
}

}  // namespace gv
