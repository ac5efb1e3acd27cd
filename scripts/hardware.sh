#!/usr/bin/env bash
# Regenerates docs/hardware.md: co-simulation throughput of every RTL kernel (Verilator) and
# Yosys synthesis figures for the low-power configuration (65x65 grid, 16 patches) on iCE40 and
# ECP5. Needs a build (scripts/test.sh) and Debian's yosys. Takes a few minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v yosys >/dev/null || { echo "hardware: yosys missing (apt-get install yosys)"; exit 1; }
W=build/hardware
mkdir -p "$W"
OUT=$W/hardware.md.part
{
  echo "# Hardware"
  echo
  echo "Regenerate with \`scripts/hardware.sh\` ($(date -u +%Y-%m-%d), Verilator $(verilator --version | cut -d' ' -f2), $(yosys -V | cut -d' ' -f1-2))."
  echo "The four kernels are in \`rtl/\` (see \`rtl/README.md\`); each is co-simulated word for word"
  echo "against the model (\`ctest -L cosim\`). The decoder core that sequences them over frame buffers,"
  echo "its register map and memory port, and place-and-route are not written yet."
  echo
  echo "## Throughput in co-simulation"
  echo
  echo "Samples per clock with the output always ready (the target is at least 0.9), and Verilator's"
  echo "simulation speed, from the co-simulation tests:"
  echo
  echo '```'
  for k in idwt affine blend stitch; do
    build/tests/${k}_cosim_test 2>/dev/null | grep -E "^$k .*ready[= ]1\.0" | head -8
  done
  echo '```'
  echo
  echo "## Synthesis"
  echo
  echo "Each kernel alone, for the 65x65 configuration (idwt lines up to 65 samples, 16 patches),"
  echo "\`synth_ice40 -dsp\` and \`synth_ecp5\`. For scale, the iCE40 UP5K has 5280 LUT4, 5280 flip-flops,"
  echo "8 SB_MAC16 DSPs and 30 EBR block RAMs plus 128 KiB SPRAM."
  echo
  echo "| kernel | iCE40 LUT4 | iCE40 FF | iCE40 SB_MAC16 | iCE40 EBR | ECP5 LUT4 | ECP5 FF | ECP5 MULT18 |"
  echo "|---|---|---|---|---|---|---|---|"
} > "$OUT"
for k in idwt affine blend stitch; do
  F="rtl/$k.sv"
  case $k in
    blend|affine) P="chparam -set PatchBits 4 $k;"; F="$F rtl/patch_mix.sv" ;;
    idwt) P="chparam -set MaxHalf 32 -set LenBits 8 $k;" ;;
    *) P="" ;;
  esac
  echo "hardware: synthesizing $k" >&2
  yosys -q -p "read_verilog -sv $F; $P synth_ice40 -dsp -top $k; tee -o $W/ice40_$k.txt stat" >/dev/null 2>&1
  yosys -q -p "read_verilog -sv $F; $P synth_ecp5 -top $k; tee -o $W/ecp5_$k.txt stat" >/dev/null 2>&1
  cnt() { awk -v pat="$2" '$1 ~ pat {s += $2} END {print s + 0}' "$1"; }
  il=$(cnt $W/ice40_$k.txt '^SB_LUT4$'); iff=$(cnt $W/ice40_$k.txt '^SB_DFF'); im=$(cnt $W/ice40_$k.txt '^SB_MAC16$'); ir=$(cnt $W/ice40_$k.txt '^SB_RAM40')
  el=$(cnt $W/ecp5_$k.txt '^LUT4$'); ef=$(cnt $W/ecp5_$k.txt '^TRELLIS_FF$'); em=$(cnt $W/ecp5_$k.txt '^MULT18X18D$')
  echo "| \`$k\` | $il | $iff | $im | $ir | $el | $ef | $em |" >> "$OUT"
done
mv "$OUT" docs/hardware.md
echo "hardware: wrote docs/hardware.md" >&2
