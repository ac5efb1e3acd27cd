// gv reference model, kernel `stitch` (docs/bitstream.md §9).
#include "stitch.hpp"

namespace gv {

StitchPlan build_stitch_plan(const SequenceHeader& h, int lod, uint32_t* start, uint32_t* member) {
  const int n = h.n, m = lod_size(n, lod), per = perimeter(n);
  const uint32_t mask = (1u << lod) - 1;
  uint32_t groups = 0, members = 0;
  start[0] = 0;
  auto add = [&](uint32_t q) {
    if (q & mask) return;
    int r, c;
    perimeter_rc(n, static_cast<int>(q), &r, &c);
    member[members++] = static_cast<uint32_t>((r >> lod) * m + (c >> lod));
  };
  auto close = [&]() {
    if (members - start[groups] >= 2) start[++groups] = members;
    else members = start[groups];  // fewer than two members at this level of detail
  };
  for (int g = 0; g < h.group_count; ++g) {
    const uint8_t* pos;
    const uint16_t count = stitch_group_size(h, g, &pos);
    for (int k = 0; k < count; ++k) add(static_cast<uint32_t>(pos[2 * k] | (pos[2 * k + 1] << 8)));
    close();
  }
  for (int i = 0; i < h.run_count; ++i) {
    const StitchRun run = stitch_run(h, i);
    for (int k = 0; k < run.length; ++k) {
      add(static_cast<uint32_t>((run.a + k) % per));
      add(static_cast<uint32_t>(run.dir ? (run.b + k) % per : (run.b + per - k) % per));
      close();
    }
  }
  return StitchPlan{groups, start, member};
}

namespace {
// floor(a / b) for b > 0.
inline int32_t floor_div(int32_t a, int32_t b) {
  const int32_t q = a / b;
  return (a % b != 0 && a < 0) ? q - 1 : q;
}
}  // namespace

void stitch(Sample* const planes[kChannels], const StitchPlan& plan) {
  for (uint32_t g = 0; g < plan.groups; ++g) {
    const uint32_t b = plan.start[g], e = plan.start[g + 1];
    const int32_t count = static_cast<int32_t>(e - b);
    for (int c = 0; c < kChannels; ++c) {
      Sample* p = planes[c];
      int32_t sum = 0;
      for (uint32_t k = b; k < e; ++k) sum += p[plan.member[k]];
      const Sample avg = static_cast<Sample>(floor_div(sum + count / 2, count));
      for (uint32_t k = b; k < e; ++k) p[plan.member[k]] = avg;
    }
  }
}

}  // namespace gv
