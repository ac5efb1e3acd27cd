#!/usr/bin/env bash
# The firmware's cost model of the platform model (platform/mcu_cost.cpp), measured: every frame
# of cowheavy's first 10 frames prepared at 65, 129 and 257 and encoded at 1, 4 and 16 bits per
# vertex (GOP 10, 1 B-frame), and of every conformance vector, through the device program on
# RV32 under QEMU (firmware/qemu/, instructions retired, exact under -icount), without and with
# the MD5; then the least-squares fit of the firmware's instructions per frame
#   a + b*bytes + c*m^2 + d*m^2*[P or B] + e*[I] + f*bytes*[I]
# (bytes: the frame's packet; m: the grid side), weighted by 1/instructions, and the MD5's
# instructions per sample. Prints the coefficients, the worst and mean error, and the CSV.
#
#   scripts/mcu_cost.sh [--csv FILE]
# Needs the Release build (build/, GV_QEMU=ON) and ../shared/data.
set -euo pipefail
cd "$(dirname "$0")/.."
csv=""
while (($#)); do
  case "$1" in
    --csv) csv="$2"; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "mcu_cost: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
gv=build/host/gv; elf=build/firmware/rv32/gv_fw_rv32.elf; data=../shared/data/cowheavy
[ -d "$data" ] || { echo "mcu_cost: $data not found (the shared data set)" >&2; exit 2; }
[ -x "$gv" ] && [ -f "$elf" ] || { echo "mcu_cost: build first (cmake --build build)" >&2; exit 2; }
w=$(mktemp -d); trap 'rm -rf "$w"' EXIT
q() { qemu-system-riscv32 -machine virt -cpu rv32 -m 64M -bios none -kernel $elf -display none -serial none -monitor none \
        -icount shift=0 -chardev stdio,id=semi -semihosting-config enable=on,target=native,chardev=semi,$1; }
out=$w/data.csv
echo "stream,n,index,type,bytes,fw,fw_md5" > $out
measure() {  # measure NAME STREAM N
  q "arg=$2,arg=0,arg=nomd5" | grep "^# frame" > $w/q.txt
  q "arg=$2" | grep "^# frame" > $w/m.txt
  $gv info "$2" | awk '$2 ~ /^[0-9]+$/ && ($3=="I"||$3=="P"||$3=="B") {print $6}' > $w/b.txt
  paste -d' ' $w/q.txt $w/m.txt $w/b.txt | awk -v s="$1" -v n="$3" '{print s","n","$3","$7","$NF","$9","$20}' >> $out
}
list=$(seq 1 10 | sed "s|.*|$data/&.obj|" | paste -sd, -)
for n in 65 129 257; do
  $gv prepare "$list" -o $w/p$n --size $n >/dev/null 2>&1
  for bpv in 1 4 16; do
    $gv encode $w/p$n -o $w/c.gv --bpv $bpv --gop 10 --bframes 1 >/dev/null 2>&1
    echo "mcu_cost: cowheavy ${n}x$n at $bpv bpv" >&2
    measure "cowheavy${n}_$bpv" $w/c.gv $n
  done
done
for v in tests/vectors/*.gv; do
  measure "$(basename $v .gv)" $v "$($gv info $v | head -1 | sed -E 's/.*grid ([0-9]+)x.*/\1/')"
done
[ -n "$csv" ] && cp $out "$csv"
python3 - "$out" <<'PY'
import csv, sys
r = [x for x in csv.DictReader(open(sys.argv[1])) if x['fw'].isdigit() and x['fw_md5'].isdigit() and x['bytes'].isdigit()]
def feats(x):
    n, b, t = int(x['n']), int(x['bytes']), x['type']
    return [1.0, b, n * n, n * n * (t != 'I'), 1.0 * (t == 'I'), b * (t == 'I')]
def solve(a, y):  # normal equations, Gauss-Jordan with partial pivoting
    k = len(a[0])
    m = [[sum(r[i] * r[j] for r in a) for j in range(k)] + [sum(r[i] * v for r, v in zip(a, y))] for i in range(k)]
    for i in range(k):
        p = max(range(i, k), key=lambda j: abs(m[j][i])); m[i], m[p] = m[p], m[i]
        for j in range(k):
            if j != i:
                f = m[j][i] / m[i][i]; m[j] = [u - f * v for u, v in zip(m[j], m[i])]
    return [m[i][k] / m[i][i] for i in range(k)]
c = solve([[f / float(x['fw']) for f in feats(x)] for x in r], [1.0] * len(r))
err = [abs(sum(u * v for u, v in zip(feats(x), c)) / float(x['fw']) - 1) for x in r]
md5 = sorted((float(x['fw_md5']) - float(x['fw'])) / int(x['n']) ** 2 for x in r)
print("frames %d; firmware instructions = %.0f + %.2f*bytes + %.3f*m^2 + %.3f*m^2*[P,B] + %.0f*[I] + %.3f*bytes*[I]" % (len(r), *c))
print("error: worst %.1f%%, mean %.1f%%; MD5 %.1f..%.1f instructions per sample (median %.1f)" %
      (100 * max(err), 100 * sum(err) / len(err), md5[0], md5[-1], md5[len(md5) // 2]))
PY
