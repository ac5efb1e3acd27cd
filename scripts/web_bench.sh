#!/usr/bin/env bash
# The web player's decoder: frames/s in WebAssembly in headless Chromium beside the same code
# built natively (bench/web_bench), on cowheavy (../shared/data) encoded at 65², 129² and 257²
# at 4 bits per vertex, and the size of the WebAssembly module. Decoding only, in both (the
# worker's bench message, docs/web.md "Measuring"). About 3 minutes; needs the Release build.
#   scripts/web_bench.sh [DATA]     (default ../shared/data)
set -euo pipefail
cd "$(dirname "$0")/.."
DATA="${1:-../shared/data}"
[ -d "$DATA/cowheavy" ] || { echo "web_bench: $DATA/cowheavy not found (the shared sequences)"; exit 1; }
GV=build/host/gv
[ -x "$GV" ] && [ -f build/web/site/gv_web.wasm ] || { echo "web_bench: build first (cmake --build build)"; exit 1; }
OUT=build/web_bench
mkdir -p "$OUT"
files=()
for n in 65 129 257; do
  f="$OUT/cowheavy_$n.gv"
  [ -f "$f" ] || "$GV" encode "$DATA/cowheavy" -o "$f" --size "$n" --bpv 4 -q
  files+=("$f")
done
echo "WebAssembly module: $(stat -c %s build/web/site/gv_web.wasm) bytes (gv_web.wasm), $(stat -c %s build/web/site/gv_web.js) bytes of JavaScript glue (gv_web.js)"
for f in "${files[@]}"; do build/bench/web_bench "$f" --repeat 5; done
node tests/web/web_test.mjs --gv "$GV" --web web --work "$OUT" --repeat 5 --bench "${files[@]}"
