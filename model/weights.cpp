// gv reference model: patch weight derivation (docs/bitstream.md §8).
#include "weights.hpp"

namespace gv {

size_t weights_scratch_bytes(int n) {
  const size_t area = static_cast<size_t>(n) * n;
  return area * (sizeof(uint16_t) * 2 + sizeof(uint32_t) + sizeof(int32_t));
}

namespace {

void insert(WeightEntry* e, int patch, int w) {
  int k = 0;
  while (k < kWeightsPerSample && e[k].weight >= w) ++k;
  if (k == kWeightsPerSample) return;
  for (int j = kWeightsPerSample - 1; j > k; --j) e[j] = e[j - 1];
  e[k] = WeightEntry{static_cast<uint16_t>(w), static_cast<uint8_t>(patch), 0};
}

}  // namespace

Status derive_weights(const SequenceHeader& h, const StitchPlan& plan, WeightEntry* out,
                      uint8_t* scratch, size_t scratch_len) {
  const int n = h.n, P = h.patch_grid, O = h.overlap;
  const size_t area = static_cast<size_t>(n) * n;
  if (scratch_len < weights_scratch_bytes(n)) return Status::kWorkspaceTooSmall;
  uint16_t* stamp = reinterpret_cast<uint16_t*>(scratch);
  uint16_t* dist = stamp + area;
  uint32_t* queue = reinterpret_cast<uint32_t*>(dist + area);
  int32_t* group = reinterpret_cast<int32_t*>(queue + area);
  for (size_t i = 0; i < area; ++i) { stamp[i] = 0; group[i] = -1; }
  for (size_t i = 0; i < area * kWeightsPerSample; ++i) out[i] = WeightEntry{0, 0, 0};
  for (uint32_t g = 0; g < plan.groups; ++g)
    for (uint32_t k = plan.start[g]; k < plan.start[g + 1]; ++k)
      group[plan.member[k]] = static_cast<int32_t>(g);

  for (int p = 0; p < P * P; ++p) {
    const uint16_t mark = static_cast<uint16_t>(p + 1);
    size_t head = 0, tail = 0;
    auto reach = [&](uint32_t s, int d) {
      auto one = [&](uint32_t v) {
        if (stamp[v] == mark) return;
        stamp[v] = mark;
        dist[v] = static_cast<uint16_t>(d);
        queue[tail++] = v;
        insert(out + static_cast<size_t>(v) * kWeightsPerSample, p,
               d == 0 ? kWeightOne : h.weight_table[d - 1]);
      };
      one(s);
      const int32_t g = group[s];
      if (g >= 0)
        for (uint32_t k = plan.start[g]; k < plan.start[g + 1]; ++k) one(plan.member[k]);
    };
    const int pr = p / P, pc = p % P;
    for (int r = block_begin(n, P, pr); r < block_begin(n, P, pr + 1); ++r)
      for (int c = block_begin(n, P, pc); c < block_begin(n, P, pc + 1); ++c)
        reach(static_cast<uint32_t>(r * n + c), 0);
    while (head < tail) {
      const uint32_t u = queue[head++];
      const int d = dist[u];
      if (d >= O) continue;
      const int r = static_cast<int>(u) / n, c = static_cast<int>(u) % n;
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if ((dr == 0 && dc == 0) || rr < 0 || cc < 0 || rr >= n || cc >= n) continue;
          reach(static_cast<uint32_t>(rr * n + cc), d + 1);
        }
    }
  }
  // Normalise to a partition of unity in Q0.8: entries 1..3 floor, entry 0 takes the rest.
  for (size_t i = 0; i < area; ++i) {
    WeightEntry* e = out + i * kWeightsPerSample;
    uint32_t sum = 0;
    for (int k = 0; k < kWeightsPerSample; ++k) sum += e[k].weight;
    uint32_t rest = kWeightOne;
    for (int k = 1; k < kWeightsPerSample; ++k) {
      e[k].weight = static_cast<uint16_t>((e[k].weight * static_cast<uint32_t>(kWeightOne)) / sum);
      rest -= e[k].weight;
    }
    e[0].weight = static_cast<uint16_t>(rest);
  }
  return Status::kOk;
}

void weights_lod(WeightEntry* w, int n, int lod) {
  if (lod <= 0) return;
  const int m = lod_size(n, lod);
  for (int y = 0; y < m; ++y)
    for (int x = 0; x < m; ++x) {
      const size_t src = ((static_cast<size_t>(y) * n + x) << lod) * kWeightsPerSample;
      const size_t dst = (static_cast<size_t>(y) * m + x) * kWeightsPerSample;
      for (int k = 0; k < kWeightsPerSample; ++k) w[dst + k] = w[src + k];
    }
}

}  // namespace gv
