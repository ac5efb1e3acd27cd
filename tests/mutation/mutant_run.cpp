// The mutation check's runner: decodes the co-simulation streams through the core it is linked
// with (a mutant of rtl/, planted by scripts/mutate.py; the real core as the control; the core in
// another configuration) in lockstep with the model, until the first mismatch.
//
//   mutant_run --expect KERNEL [--streams vectors|stress|all]
//
// KERNEL: the kernel the mismatch must name (affine, blend, idwt, stitch), `any` (a mismatch or
// a core error in any stage), or `none` (the control: every stream must match). Exits 0 when
// the expectation holds, 1 when it does not (a mutant survived, or was blamed on the wrong
// kernel), 2 on bad arguments. GV_SEED offsets the stress streams' and stalls' seeds.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "host/io.hpp"
#include "rtl/sim/core_sim.hpp"
#include "rtl/sim/stimulus.hpp"

namespace fs = std::filesystem;
using namespace gv;

int main(int argc, char** argv) {
  std::string expect, streams = "all";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--expect") && i + 1 < argc) expect = argv[++i];
    else if (!std::strcmp(argv[i], "--streams") && i + 1 < argc) streams = argv[++i];
    else if (!std::strcmp(argv[i], "--help")) {
      std::printf("usage: mutant_run --expect affine|blend|idwt|stitch|any|none [--streams vectors|stress|all]\n");
      return 0;
    } else {
      std::fprintf(stderr, "mutant_run: unknown argument '%s' (see --help)\n", argv[i]);
      return 2;
    }
  }
  if (expect.empty() || (streams != "vectors" && streams != "stress" && streams != "all")) {
    std::fprintf(stderr, "mutant_run: --expect KERNEL is required; --streams is vectors, stress or all\n");
    return 2;
  }
  // GV_SEED as the cosim tests read it (tests/cosim/seed.hpp): a 32-bit decimal, or unset.
  const char* env = std::getenv("GV_SEED");
  uint32_t offset = 0;
  if (env && *env) {
    char* end = nullptr;
    const unsigned long v = std::strtoul(env, &end, 10);
    if (*end || v > UINT32_MAX) {
      std::fprintf(stderr, "mutant_run: GV_SEED='%s' is not a 32-bit decimal\n", env);
      return 2;
    }
    offset = static_cast<uint32_t>(v);
  }

  struct Stream {
    std::string name;
    std::vector<uint8_t> bytes;
    sim::MemoryOptions opt;
  };
  std::vector<Stream> all;
  if (streams != "stress") {
    std::vector<fs::path> vectors;
    for (const auto& e : fs::directory_iterator(fs::path(GV_SOURCE_DIR) / "tests" / "vectors"))
      if (e.path().extension() == ".gv") vectors.push_back(e.path());
    std::sort(vectors.begin(), vectors.end());
    for (const fs::path& p : vectors) {
      all.push_back({p.filename().string(), read_file(p.string()), {}});
      all.push_back({p.filename().string() + " with stalls", read_file(p.string()), {3, 0.7, 0.6, 21 + offset}});
    }
  }
  if (streams != "vectors") {
    uint32_t k = 0;
    for (const int n : {33, 65})
      for (const Filter f : {Filter::kLeGall53, Filter::kDD97, Filter::kDD137}) {
        const uint32_t seed = 100 + offset + k++;
        all.push_back({"stress " + std::to_string(n) + "x" + std::to_string(n) + " filter " +
                           std::to_string(static_cast<int>(f)) + " seed " + std::to_string(seed),
                       sim::stress_stream(n, f, seed), {2, 0.7, 0.8, seed}});
      }
  }

  for (const Stream& s : all) {
    const sim::Lockstep r = sim::run_lockstep(s.bytes, 0, s.opt);
    if (r.mismatch.empty() && r.error.empty()) continue;
    const std::string what = r.mismatch.empty() ? "core error: " + r.error : r.mismatch;
    std::printf("caught by %s: %s\n", s.name.c_str(), what.c_str());
    if (expect == "none") return 1;
    if (expect == "any") return 0;
    const std::string want = "kernel " + expect + ":";
    if (r.mismatch.compare(0, want.size(), want) == 0) return 0;
    std::printf("but the report should name kernel %s\n", expect.c_str());
    return 1;
  }
  if (expect == "none") {
    std::printf("every one of %zu streams matched the model\n", all.size());
    return 0;
  }
  std::printf("SURVIVED: every one of %zu streams matched the model\n", all.size());
  return 1;
}
