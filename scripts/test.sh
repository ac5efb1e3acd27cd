#!/usr/bin/env bash
# gv test suite: builds (Release) and runs every CTest suite: model, vectors, robustness
# (sanitizer build), cli and a benchmark smoke run. Select with e.g. `scripts/test.sh -L model`.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build
ctest --test-dir build --output-on-failure -j "$(nproc)" "$@"
