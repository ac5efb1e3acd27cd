#!/usr/bin/env bash
# gv fuzzing for longer than the test suite does (tests/fuzz/README.md): builds the libFuzzer
# targets with clang, ASan and UBSan in build-asan/ (or GV_FUZZ_BUILD), runs each for RUNS executions (default
# 300000) with its dictionary, seed corpus and regression inputs, and prints per target the
# executions, exec/s, coverage (cov: edges, ft: features) and corpus size that libFuzzer reports.
#   scripts/fuzz.sh [RUNS] [TARGET ...]      (GV_FUZZ_BUILD=DIR: another build folder;
#                                             GV_FUZZ_MAX_LEN=BYTES: longest input, 16384)
# A crash leaves its input as build-asan/findings/crash-*; copy it into
# tests/fuzz/regressions/<target>/ once fixed, so the suite replays it for good.
set -euo pipefail
cd "$(dirname "$0")/.."
b=${GV_FUZZ_BUILD:-build-asan}
runs=${1:-300000}
max_len=${GV_FUZZ_MAX_LEN:-16384}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(packet sequence_header stream firmware obj ply gltf)
CC=clang CXX=clang++ cmake -S . -B "$b" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGV_FUZZ=ON >/dev/null
cmake --build "$b" --target $(printf 'fuzz_%s ' "${targets[@]}")
mkdir -p $b/findings
printf '%-16s %10s %8s %7s %7s %7s %8s\n' target runs exec/s cov ft corpus seconds
for t in "${targets[@]}"; do
  dict=tests/fuzz/gv.dict
  case $t in obj|ply|gltf) dict=tests/fuzz/$t.dict ;; esac
  work=$b/tests/fuzz/corpus/$t
  mkdir -p "$work"
  inputs=(tests/fuzz/corpus/$t)
  [ -d tests/fuzz/regressions/$t ] && inputs+=(tests/fuzz/regressions/$t)
  log=$b/findings/$t.log
  start=$(date +%s)
  $b/tests/fuzz/fuzz_$t -runs="$runs" -max_len="$max_len" -timeout=30 -rss_limit_mb=2048 -dict="$dict" \
    -print_final_stats=1 -artifact_prefix=$b/findings/"$t"- "$work" "${inputs[@]}" >"$log" 2>&1 || {
    echo "fuzz_$t: FAILED, see $log"; tail -30 "$log"; exit 1; }
  secs=$(( $(date +%s) - start ))
  done_line=$(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -1)
  execs=$(grep -E 'stat::number_of_executed_units' "$log" | awk '{print $2}')
  eps=$(grep -E 'stat::average_exec_per_sec' "$log" | awk '{print $2}')
  cov=$(sed -nE 's/.* cov: ([0-9]+).*/\1/p' <<<"$done_line")
  ft=$(sed -nE 's/.* ft: ([0-9]+).*/\1/p' <<<"$done_line")
  corp=$(sed -nE 's/.* corp: ([0-9]+)\/.*/\1/p' <<<"$done_line")
  printf '%-16s %10s %8s %7s %7s %7s %8s\n' "$t" "$execs" "$eps" "$cov" "$ft" "$corp" "$secs"
done
