// Wavelet filter study (docs/wavelets.md): rate-distortion of the three lifting filters on
// geometry images, as I-frames and as P-frame residuals, from the same embedded coder.
//   filter_study [--size N]     prints a Markdown table
// Error: RMS over grid samples of the coordinate error, as a fraction of the bounding-box
// diagonal, x 1e-4. Rate: payload bits per grid sample-vertex (N^2), all three channels.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "host/encoder.hpp"
#include "host/synth.hpp"

namespace {

using namespace gv;

double error_e4(const Frame& a, const GeometryImage& src, const Quantizer& q) {
  double se = 0, lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (int c = 0; c < 3; ++c)
    for (size_t i = 0; i < src.c[c].size(); ++i) {
      const double x = src.c[c][i], e = q.to_coord(c, a.c[c][i]) - x;
      se += e * e;
      lo[c] = std::min(lo[c], x);
      hi[c] = std::max(hi[c], x);
    }
  const double diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                (hi[2] - lo[2]) * (hi[2] - lo[2]));
  return 1e4 * std::sqrt(se / src.c[0].size()) / diag;
}

}  // namespace

int main(int argc, char** argv) {
  int n = 257;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--size") && i + 1 < argc) n = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--help")) {
      std::puts("usage: filter_study [--size N]\nRate-distortion of the idwt filters on synthetic geometry images.");
      return 0;
    } else {
      std::fprintf(stderr, "filter_study: unknown argument %s\n", argv[i]);
      return 2;
    }
  }
  const Filter filters[] = {Filter::kLeGall53, Filter::kDD97, Filter::kDD137};
  const char* names[] = {"LeGall 5/3", "DD 9/7", "DD 13/7"};
  // Per grid sample: at 257^2, cowheavy (2904 vertices) at 1..8 bits per original vertex is
  // 0.044..0.35 bits per grid sample, so the low rates matter most.
  const double rates[] = {0.05, 0.1, 0.25, 0.5, 1.0};
  std::printf("| content | filter |");
  for (double r : rates) std::printf(" %.2f bpv |", r);
  std::printf("\n|---|---|");
  for (size_t k = 0; k < std::size(rates); ++k) std::printf("---|");
  std::printf("\n");
  double sum_log[3] = {0, 0, 0};
  for (const char* seq : {"ball", "torus", "tube"})
    for (int kind = 0; kind < 2; ++kind)  // 0: I-frame, 1: local P-frame residual
      for (int f = 0; f < 3; ++f) {
        const GeometryVideo v = synth::by_name(seq, n, 2);
        const Quantizer q = Quantizer::fit(v, 16);
        std::printf("| %s %s | %s |", seq, kind ? "P residual" : "I-frame", names[f]);
        for (double bpv : rates) {
          SequenceParams sp;
          sp.n = n;
          sp.levels = default_levels(n);
          sp.filter = filters[f];
          sp.patch_grid = 4;
          sp.overlap = (n - 1) / 4;
          sp.stitch = v.stitch;
          StreamEncoder enc(sp);
          const uint64_t budget = static_cast<uint64_t>(bpv * n * n / 8);
          FramePlan i;
          if (kind == 0) i.budget_bytes = budget;
          enc.add(i, quantize(v.frames[0], q));
          double e = error_e4(enc.last_reconstruction(), v.frames[0], q);
          if (kind == 1) {
            FramePlan p;
            p.type = FrameType::kP;
            p.display = 1;
            p.tmode[0] = TransformMode::kLocal;
            p.budget_bytes = budget;
            enc.add(p, quantize(v.frames[1], q));
            e = error_e4(enc.last_reconstruction(), v.frames[1], q);
          }
          std::printf(" %.3f |", e);
          sum_log[f] += std::log(e);
        }
        std::printf("\n");
      }
  std::printf("\nGeometric-mean error over all cells:");
  for (int f = 0; f < 3; ++f) std::printf(" %s %.4f;", names[f], std::exp(sum_log[f] / (3 * 2 * std::size(rates))));
  std::printf("\n");
  return 0;
}
