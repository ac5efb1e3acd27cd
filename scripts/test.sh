#!/usr/bin/env bash
# gv test suite. Two builds, every CTest suite in each:
#  1. build/      Release with g++: model, vectors, host, cli, cosim (RTL under Verilator), lint
#                 (Verilator -Wall, the generated register files), formal (yosys-smtbmc),
#                 mutation (faults planted in the RTL must be caught), firmware, qemu (the
#                 firmware cross-built for RV32 under QEMU), robustness (an ASan copy
#                 of the model; the fuzz seeds and regressions replayed), web (the web player's
#                 decoder natively, and the page in headless Chromium), hls (the HLS kernels
#                 beside the RTL in SystemC, the synthesizable-subset check), platform (the
#                 SystemC TLM device model on every vector; gv estimate), bench smoke runs.
#  2. build-asan/ clang with AddressSanitizer and UndefinedBehaviorSanitizer over everything
#                 (GV_FUZZ=ON): the same suites, plus each libFuzzer target for a fixed number of
#                 executions over its seed corpus (label fuzz; scripts/fuzz.sh runs them longer).
# Select suites with e.g. `scripts/test.sh -L model`; GV_ASAN=0 skips the second build.
# The random co-simulation tests add GV_SEED to their seeds: each run picks a new one (so the
# stimulus keeps growing) and prints it; repeat a failing run with the GV_SEED it printed.
set -euo pipefail
cd "$(dirname "$0")/.."
export GV_SEED="${GV_SEED:-$(( $(date +%s) % 100000 ))}"
echo "test: GV_SEED=$GV_SEED"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build
ctest --test-dir build --output-on-failure -j "$(nproc)" "$@"
if [ "${GV_ASAN:-1}" != 0 ]; then
  CC=clang CXX=clang++ cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGV_FUZZ=ON \
    -DGV_MUTATION=OFF -DGV_FORMAL=OFF -DGV_QEMU=OFF  # RTL faults, proofs, the RV32 build: once, in the first build
  cmake --build build-asan
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir build-asan --output-on-failure -j "$(nproc)" "$@"
fi
echo "test: passed with GV_SEED=$GV_SEED"
