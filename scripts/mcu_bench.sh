#!/usr/bin/env bash
# The firmware's share of decoding, measured on RV32 under QEMU (firmware/qemu/): instructions
# retired per frame (minstret under -icount, exact) by the firmware (packet framing, CRC,
# parsing, side information, entropy decoding, table set-up, driving the core) and by the
# frame's MD5, at 65², 129² and 257² and 1, 4 and 16 bits per vertex; the sequence set-up; code
# size, static RAM and stack depth; and what that means in frames/s for an MCU at 48 and 133 MHz.
#
#   scripts/mcu_bench.sh [--frames K] [--out FILE.md]
#
# Input: the first K (default 21) frames of ../shared/data/cowheavy, prepared at each size and
# encoded with GOP 10 and 1 B-frame (I, P and B frames). Needs the Release build (build/, with
# GV_QEMU=ON). Frames/s assume one instruction per clock, an upper bound: divide by the MCU's
# cycles per instruction.
set -euo pipefail
cd "$(dirname "$0")/.."
frames=21
out=""
while (($#)); do
  case "$1" in
    --frames) frames="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "mcu_bench: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
data=../shared/data/cowheavy
elf=build/firmware/rv32/gv_fw_rv32.elf
gv=build/host/gv
[ -d "$data" ] || { echo "mcu_bench: $data not found (the shared data set)" >&2; exit 2; }
[ -x "$gv" ] && [ -f "$elf" ] || { echo "mcu_bench: build first (scripts/test.sh or cmake --build build)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
list=$(seq 1 "$frames" | sed "s|.*|$data/&.obj|" | paste -sd, -)

qemu() {  # qemu STREAM [LOD nomd5]: the firmware's output lines
  local args="arg=$1"
  [ $# -eq 3 ] && args="$args,arg=$2,arg=$3"
  qemu-system-riscv32 -machine virt -cpu rv32 -m 64M -bios none -kernel "$elf" -display none -serial none \
    -monitor none -icount shift=0 -chardev stdio,id=semi -semihosting-config enable=on,target=native,chardev=semi,$args
}

report() {
  echo "# The firmware on RV32IMAC under QEMU"
  echo
  echo "$(date -u +%Y-%m-%d), \`scripts/mcu_bench.sh --frames $frames\`: the first $frames frames of cowheavy,"
  echo "GOP 10 with 1 B-frame, through the device program (firmware/device.hpp: the stream in 64-byte"
  echo "USB packets, the replies read back). Instructions retired by the firmware per frame (median"
  echo "over the frames of each type; the software core's instructions, the FPGA's work, left out),"
  echo "by the MD5 it reports per frame, and by a sequence header (the set-up: weights, member list)."
  echo "fps: frames/s of the slowest frame type, without / with the MD5, at one instruction per clock."
  echo
  echo "| grid | bpv | stream bytes | I | P | B | MD5 | sequence set-up | fps at 48 MHz | fps at 133 MHz | stack |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|"
  for n in 65 129 257; do
    "$gv" prepare "$list" -o "$work/p$n" --size "$n" >/dev/null 2>&1
    for bpv in 1 4 16; do
      s="$work/c${n}_$bpv.gv"
      "$gv" encode "$work/p$n" -o "$s" --bpv "$bpv" --gop 10 --bframes 1 >/dev/null 2>&1
      qemu "$s" 0 nomd5 > "$work/q.txt"  # the firmware alone
      qemu "$s" > "$work/m.txt"          # and with the MD5 the device reports per frame
      # Every frame's MD5 must be the model's (gv decode --md5).
      if ! diff <(grep -v '^#' "$work/m.txt") <("$gv" decode "$s" --md5 2>/dev/null) >/dev/null; then
        echo "mcu_bench: $n² $bpv bpv: the firmware's frames differ from the model's" >&2
        exit 1
      fi
      awk -v n="$n" -v bpv="$bpv" -v bytes="$(stat -c %s "$s")" '
        function median(a, k,   i, j, t) {  # sorts a[1..k]
          for (i = 2; i <= k; i++) { t = a[i]; for (j = i - 1; j >= 1 && a[j] > t; j--) a[j + 1] = a[j]; a[j + 1] = t }
          return k ? a[int((k + 1) / 2)] : 0
        }
        FNR == 1 { file++ }
        $1 == "#" && $2 == "sequence" && file == 1 { setup = $4 }
        $1 == "#" && $2 == "frame" && file == 1 { t = $7; c[t]++; v[t, c[t]] = $9; fw[$3] = $9 }
        $1 == "#" && $2 == "frame" && file == 2 { d[++nd] = $9 - fw[$3] }
        $1 == "#" && $2 == "stack" && file == 2 { stack = $3 }
        END {
          worst = 0
          for (t in c) { k = c[t]; for (i = 1; i <= k; i++) x[i] = v[t, i]; m[t] = median(x, k); if (m[t] > worst) worst = m[t] }
          md5 = median(d, nd)
          printf "| %d² | %d | %d | %d | %d | %d | %d | %d | %.1f / %.1f | %.1f / %.1f | %d B |\n", n, bpv, bytes, m["I"], m["P"], m["B"], md5, setup, 48e6 / worst, 48e6 / (worst + md5), 133e6 / worst, 133e6 / (worst + md5), stack
        }' "$work/q.txt" "$work/m.txt"
    done
  done
  echo
  echo "One instruction per clock is an upper bound: divide by the MCU's cycles per instruction."
  echo
  echo "Code and static RAM. The program (\`riscv64-unknown-elf-size\`) holds, beside the firmware,"
  echo "the software core, picolibc's stdio and the board's memory (core_mem, 12 MiB here; the SPRAM"
  echo "on a board); the firmware's own objects (the model's decoder, the device, the core driver, the MD5), before"
  echo "the link drops unused sections, and the largest static objects (\`nm\`):"
  echo
  echo '```'
  riscv64-unknown-elf-size "$elf"
  objs=$(find build/firmware/rv32/CMakeFiles -name '*.obj' ! -name 'main.cpp.obj' ! -name 'soft_core.cpp.obj')
  # shellcheck disable=SC2086
  riscv64-unknown-elf-size -t $objs | tail -1 | awk '{printf "firmware objects: text %d, data %d, bss %d bytes\n", $1, $2, $3}'
  riscv64-unknown-elf-nm --size-sort -S -C "$elf" | awk '$3 ~ /[bBdD]/' | tail -6
  echo '```'
}

if [ -n "$out" ]; then report | tee "$out"; else report; fi
