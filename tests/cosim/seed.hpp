// Seeds of the random co-simulation tests. Each test has its own base seed; GV_SEED (decimal,
// from the environment) is added to every one, so a run with a new GV_SEED explores new
// stimulus and a failing one is repeated with the same GV_SEED. scripts/test.sh picks a fresh
// GV_SEED per run and prints it; every failure prints the seed it ran with.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <string>

namespace gv::test {

inline uint32_t seed_offset() {
  const char* s = std::getenv("GV_SEED");
  if (!s || !*s) return 0;
  char* end = nullptr;
  const unsigned long v = std::strtoul(s, &end, 10);
  if (*end || v > UINT32_MAX) {
    ADD_FAILURE() << "GV_SEED='" << s << "' is not a 32-bit decimal; using 0";
    return 0;
  }
  return static_cast<uint32_t>(v);
}

}  // namespace gv::test

// Declares `var` = base + GV_SEED and names it in every failure of the enclosing scope.
#define GV_SEEDED(var, base)                                                         \
  const uint32_t var = static_cast<uint32_t>(base) + ::gv::test::seed_offset();     \
  SCOPED_TRACE("seed " + std::to_string(var) + " (rerun with GV_SEED=" +             \
               std::to_string(::gv::test::seed_offset()) + ")")
