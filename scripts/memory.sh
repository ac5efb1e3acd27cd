#!/usr/bin/env bash
# Peak memory of streaming decode (issue #9): `gv decode -o frames.raw` of cowheavy at 257^2
# (204 frames) and of the same frames repeated into a 2040-frame one-sequence stream
# (bench/repeat_stream), each measured by /usr/bin/time -v. Prints both maximum resident sizes,
# their ratio, and the decoder's workspace per grid sample. Needs ../shared/data and a build.
#   scripts/memory.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-build}
data=../shared/data/cowheavy
[ -d "$data" ] || { echo "memory.sh: $data not found (the shared data is not beside this checkout)"; exit 1; }
[ -x /usr/bin/time ] || { echo "memory.sh: /usr/bin/time not found (apt-get install time)"; exit 1; }
w=$b/memory
mkdir -p "$w"
[ -f "$w/cow257.gv" ] || "$b/host/gv" encode "$data" -o "$w/cow257.gv" --size 257 --bpv 4
rm -f "$w/cow2040.gv"
"$b/bench/repeat_stream" "$w/cow257.gv" 10 "$w/cow2040.gv" | tee "$w/repeat.log"
peak() {  # prints the maximum resident set size in KiB of decoding $1
  rm -f "$w/out.raw"
  /usr/bin/time -v "$b/host/gv" decode "$1" -o "$w/out.raw" 2>"$w/time.log" >/dev/null
  sed -nE 's/.*Maximum resident set size \(kbytes\): ([0-9]+)/\1/p' "$w/time.log"
}
a=$(peak "$w/cow257.gv")
fa=$(stat -c %s "$w/out.raw")
c=$(peak "$w/cow2040.gv")
fc=$(stat -c %s "$w/out.raw")
rm -f "$w/out.raw"
echo "gv decode -o frames.raw, cowheavy 257x257:"
printf '  %5d frames (%9d-byte stream, %10d-byte output): peak RSS %6d KiB\n' 204 "$(stat -c %s "$w/cow257.gv")" "$fa" "$a"
printf '  %5d frames (%9d-byte stream, %10d-byte output): peak RSS %6d KiB\n' 2040 "$(stat -c %s "$w/cow2040.gv")" "$fc" "$c"
awk -v a="$a" -v c="$c" 'BEGIN { printf "  ratio %.3f (%+.1f%%)\n", c / a, 100 * (c - a) / a }'
sed -n 1p "$w/repeat.log"
