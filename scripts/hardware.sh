#!/usr/bin/env bash
# Regenerates docs/hardware.md: the decoder core's cycles per frame and the kernels' throughput in
# co-simulation (Verilator), for both configurations (the fast core, and the low-area core:
# 65x65 grid, 16 patches, serial affine and blend), Yosys synthesis of every kernel and of the
# core at 65x65 on iCE40 and ECP5, and nextpnr-ice40 place-and-route on the iCE40 UP5K of what
# fits there, and icepack's bitstream of the board once it places. Needs a build (scripts/test.sh),
# Debian's yosys, nextpnr-ice40 and fpga-icestorm. Takes about 35 minutes (Yosys on the whole core
# and board is most of it).
set -euo pipefail
cd "$(dirname "$0")/.."
for t in yosys nextpnr-ice40 icepack; do command -v $t >/dev/null || { echo "hardware: $t missing (scripts/setup.sh installs it)"; exit 1; }; done
for t in build/tests/core_cosim_test build/tests/core_lowarea_cosim_test build/tests/idwt_cosim_test \
         build/tests/board_cosim_test build/tests/spi_target_cosim_test build/tests/spi_target_quad_cosim_test \
         build/tests/spi_target_narrow_cosim_test; do [ -x $t ] || { echo "hardware: $t missing: run scripts/test.sh first"; exit 1; }; done
W=build/hardware
mkdir -p "$W"
OUT=$W/hardware.md.part
cnt() { awk -v pat="$2" '$1 ~ pat {s += $2} END {print s + 0}' "$1"; }

echo "hardware: co-simulating the core" >&2
build/tests/core_cosim_test --gtest_filter='CoreCosim.Cycles*:CoreCosim.Memory*:CoreCosim.RealCowheavy*:CoreCosim.Conformance*:CoreCosim.TimedModel*' \
  > $W/core_cosim.txt 2>&1 || { cat $W/core_cosim.txt; echo "hardware: core co-simulation failed"; exit 1; }
build/tests/core_lowarea_cosim_test --gtest_filter='CoreCosim.Cycles*:CoreCosim.Memory*:CoreCosim.RealCowheavy*:CoreCosim.Conformance*:CoreCosim.TimedModel*' \
  > $W/core_lowarea_cosim.txt 2>&1 || { cat $W/core_lowarea_cosim.txt; echo "hardware: low-area core co-simulation failed"; exit 1; }

{
  echo "# Hardware"
  echo
  echo "Regenerate with \`scripts/hardware.sh\` ($(date -u +%Y-%m-%d), Verilator $(verilator --version | cut -d' ' -f2), $(yosys -V | cut -d' ' -f1-2), $(nextpnr-ice40 --version 2>&1 | head -1))."
  echo "The kernels and the decoder core are in \`rtl/\` (\`rtl/README.md\`), its register map and memory"
  echo "port in \`docs/registers.md\`; every figure below comes from this run."
  echo
  echo "## The decoder core in co-simulation"
  echo
  echo "Whole frames through \`rtl/gv_core.sv\` under Verilator, driven by the firmware"
  echo "(\`firmware/core_driver.cpp\`) over the memory model of \`rtl/sim/core_sim.cpp\` (read latency 4"
  echo "clocks unless stated, both ports always ready unless stated), in lockstep with the model: every"
  echo "frame below matched the model sample for sample. The ideal is the kernels' own work at one"
  echo "sample per clock each, run one after another: 3·m² per affine pass, 3·m² per blend, 3 × 2g² per"
  echo "idwt level grid g, 3 × the stitch members (\`rtl/sim/core_sim.hpp\`). The target is 1.25×"
  echo "at 65², 129² and 257² (ball: I P B frames with local transforms and blends; cowheavy: 6 real"
  echo "frames, latency 3, ports ready 90% of clocks)."
  echo
  echo '```'
  grep -E '^core ' $W/core_cosim.txt
  echo '```'
  echo
  echo "At 24 MHz the 65² B-frame above (the costliest type) runs at $(awk '/^core ball 65x65/ {for (i = 1; i <= NF; i++) if ($i == "B") {c = $(i+1)}} END {printf "%.0f", 24e6 / c}' $W/core_cosim.txt) frames/s."
  echo
  echo "### The low-area configuration"
  echo
  echo "The same streams through the core built with \`MaxGrid=65 PatchBits=4 RspDepth=2 Serial=1"
  echo "AddrBits=17 CfgReadable=0 BeatBits=16 ChanOnly=1\` (\`rtl/CMakeLists.txt\`, GV_LOWAREA_PARAMS):"
  echo "the UP5K's 128 KiB of memory, every frame decoded channel by channel (OPS.ONE_CHAN: a"
  echo "PRED_ONLY START, then one that reconstructs, per channel; the firmware's channel plan);"
  echo "\`affine\` and \`blend\` through one serial engine (\`rtl/patch_serial.sv\`), 4 and 3 clocks per"
  echo "weight entry a sample uses; the SPRAM's 16-bit memory port (a coefficient two beats, a table"
  echo "word four, a WEIGHT48 word three, one from each of its planes);"
  echo "two responses queued per read stream, so the 4-clock read latency of the memory model costs it"
  echo "more than the board's 2: the 65² ball runs at the board's latency of 2, as rtl/spram_ctrl.sv; the"
  echo "rest as above. Every frame matched the model. Its"
  echo "budget is a frame rate, 30 frames/s at 24 MHz (800 000 clocks per frame); the ratio to the ideal"
  echo "is against the fast kernels' one sample per clock. The frame rates leave out the SPI traffic"
  echo "of a frame's coefficients, which the board's figures below include."
  echo
  echo '```'
  grep -E '^core |^  slowest' $W/core_lowarea_cosim.txt
  echo '```'
  echo
  echo "### The timed model of the core"
  echo
  echo "The platform model (\`platform/\`, \`gv estimate\`) and the software core time a frame by the"
  echo "core's timed model (\`firmware/core_timing.hpp\`): the work one START asks (table words, affine"
  echo "and blend beats and serial terms, idwt line samples, lines and passes, stitch members and"
  echo "larger groups, from the registers and the tables in memory) times costs fitted per cycle"
  echo "counter against the verilated core on synthetic sequences (\`bench/core_timing_fit.cpp\`), for"
  echo "each configuration at the memory it was calibrated on (fast: read latency 4; low-area: 2)."
  echo "Checked here against the core itself on streams outside the fit: every conformance vector at"
  echo "every level of detail with an MD5 list, the ball and cowheavy's first 6 frames (cowheavy"
  echo "when ../shared/data is present), clocks per frame by stream and frame type"
  echo "(\`CoreCosim.TimedModelWithinFivePercentOfTheCore\`, which fails beyond 5%):"
  echo
  echo '```'
  grep -E '^timed ' $W/core_cosim.txt | sed 's/^timed /fast     /'
  grep -E '^timed ' $W/core_lowarea_cosim.txt | sed 's/^timed /low-area /'
  echo '```'
  echo
  echo "Worst ratio: fast $(grep -E '^timed .*\(' $W/core_cosim.txt | sed -E 's/.*\(([0-9.]+)\)$/\1/' | awk '{d = $1 > 1 ? $1 - 1 : 1 - $1; if (d > m) m = d} END {printf "%.1f%%", 100 * m}'), low-area $(grep -E '^timed .*\(' $W/core_lowarea_cosim.txt | sed -E 's/.*\(([0-9.]+)\)$/\1/' | awk '{d = $1 > 1 ? $1 - 1 : 1 - $1; if (d > m) m = d} END {printf "%.1f%%", 100 * m}') off the core."
  echo
  echo "### The board"
  echo
  echo "The board top level (\`rtl/gv_board.sv\`: the SPI target of \`docs/spi.md\`, the SPRAM and its"
  echo "arbiter, the low-area core with \`AddrBits=17 CfgReadable=0 BeatBits=16 ChanOnly=1\`) through its"
  echo "pins, an SPI master modelled pin by pin at SCK = clk/4: I-frames written, decoded and read back"
  echo "over SPI, equal to the model, one of them at 65² while the next frame's coefficient planes are"
  echo "written over SPI into a second area of the 128 KiB; the firmware itself (\`firmware/player.hpp\`"
  echo "over \`firmware/core_driver.cpp\`, its copy of the memory sent and fetched over SPI through"
  echo "\`CoreBus::put\` and \`get\`) decoding every conformance vector the board takes and 12 real"
  echo "cowheavy frames at 65² (16 patches, local transforms and blends), every frame equal to the"
  echo "model's, with the clocks of each frame type's slowest frame on the board (from the end of the"
  echo "frame before: its registers, tables and coefficients over SPI, a channel's coefficients sent"
  echo "while the core predicts it, the core's STARTs, in a run where the read-back costs nothing;"
  echo "and with the frame read back over SPI, which the firmware needs for the next frames' affine"
  echo "centres); and the SPI target's write rate (a"
  echo "frame's three 65² coefficient planes, 50 700 B):"
  echo
  echo '```'
  build/tests/board_cosim_test 2>/dev/null | grep -E '^board:' | grep -vE '^board: cowheavy frame '
  for t in spi_target spi_target_quad spi_target_narrow; do build/tests/${t}_cosim_test --gtest_filter='*WriteRate' 2>/dev/null | grep -E '^spi_target'; done
  echo '```'
  echo
  echo "## Kernel throughput in co-simulation"
  echo
  echo "Samples per clock with the output always ready (the target is at least 0.9), from the kernel"
  echo "co-simulation tests:"
  echo
  echo '```'
  for k in idwt affine blend stitch; do
    build/tests/${k}_cosim_test 2>/dev/null | grep -E "^$k .*ready[= ]1\.0" | head -8
  done
  echo '```'
  echo
  echo "The serial forms (\`Serial=1\`): the test requires one term issued per clock, so the cycles are"
  echo "the issue clocks (terms + 1 per weight entry used) plus the pipeline's latency:"
  echo
  echo '```'
  for k in affine blend; do
    build/tests/${k}_serial_cosim_test 2>/dev/null | awk -v k=$k '$1 == k && /ready=1\.00/ {line = $0; next} /^  serial:/ && line != "" {print "serial " line ";" substr($0, 10); line = ""}' | head -6
  done
  echo '```'
  echo
  echo "## Synthesis"
  echo
  echo "The 65x65 configuration (16 patches; the idwt has no size parameter), \`synth_ice40 -dsp\` and"
  echo "\`synth_ecp5\`. For scale, the iCE40 UP5K has 5280 LUT4, 5280 flip-flops, 8 SB_MAC16 DSPs and 30"
  echo "EBR block RAMs plus 128 KiB SPRAM; the ECP5-85F has 84 000 LUT4 and 156 MULT18."
  echo
  echo "| design | iCE40 LUT4 | iCE40 FF | iCE40 SB_MAC16 | iCE40 EBR | ECP5 LUT4 | ECP5 FF | ECP5 MULT18 |"
  echo "|---|---|---|---|---|---|---|---|"
} > "$OUT"
# The core is synthesized whole (flattened), and its own logic (sequencer, registers, queues)
# again with the kernels as black boxes, for the breakdown.
rm -f $W/fit.txt.part
for k in idwt idwt_serial affine affine_serial blend blend_serial stitch gv_core core core_lowarea board; do
  case $k in
    blend|affine) F="read_verilog -sv rtl/$k.sv rtl/patch_mix.sv rtl/patch_serial.sv"; P="chparam -set PatchBits 4 $k;" ;;
    blend_serial|affine_serial) F="read_verilog -sv rtl/${k%_serial}.sv rtl/patch_mix.sv rtl/patch_serial.sv"
                                P="chparam -set PatchBits 4 -set Serial 1 ${k%_serial};" ;;
    idwt) F="read_verilog -sv rtl/$k.sv"; P="chparam -set LenBits 13 $k;" ;;
    idwt_serial) F="read_verilog -sv rtl/$k.sv"; P="chparam -set LenBits 7 $k;" ;;  # its line buffers hold lines of 65
    gv_core) F="read_verilog -sv -Irtl rtl/gv_reg_pkg.sv rtl/gv_core.sv rtl/gv_core_regs.sv rtl/fifo_sync.sv; read_verilog -sv -lib rtl/affine.sv rtl/blend.sv rtl/idwt.sv rtl/idwt_serial.sv rtl/stitch.sv"
             P="chparam -set PatchBits 4 -set MaxGrid 65 $k;" ;;
    core|core_lowarea) F="read_verilog -sv -Irtl rtl/gv_reg_pkg.sv rtl/gv_core.sv rtl/gv_core_regs.sv rtl/fifo_sync.sv rtl/affine.sv rtl/blend.sv rtl/patch_mix.sv rtl/patch_serial.sv rtl/idwt.sv rtl/idwt_serial.sv rtl/stitch.sv"
          P="chparam -set PatchBits 4 -set MaxGrid 65 gv_core;"
          [ $k = core_lowarea ] && P="chparam -set PatchBits 4 -set MaxGrid 65 -set RspDepth 2 -set Serial 1 -set AddrBits 18 -set CfgReadable 0 -set BeatBits 16 gv_core;" ;;
    board) F="read_verilog -sv -Irtl rtl/gv_reg_pkg.sv rtl/pnr/gv_board_pnr.sv rtl/gv_board.sv rtl/spi_target.sv rtl/spram_ctrl.sv rtl/gv_core.sv rtl/gv_core_regs.sv rtl/fifo_sync.sv rtl/affine.sv rtl/blend.sv rtl/patch_mix.sv rtl/patch_serial.sv rtl/idwt.sv rtl/idwt_serial.sv rtl/stitch.sv"
           P="" ;;
    *) F="read_verilog -sv rtl/$k.sv"; P="" ;;
  esac
  echo "hardware: synthesizing $k" >&2
  case $k in core|core_lowarea) top=gv_core ;; board) top=gv_board_pnr ;; idwt_serial) top=$k ;; *_serial) top=${k%_serial} ;; *) top=$k ;; esac
  if [ $k = board ]; then  # the SPRAM is the UP5K's: iCE40 only, and this netlist is the one placed below
    yosys -q -p "$F; synth_ice40 -dsp -spram -top $top -json $W/board_pnr.json; tee -o $W/ice40_$k.txt stat" >/dev/null 2>&1
    : > $W/ecp5_$k.txt
  else
    yosys -q -p "$F; $P synth_ice40 -dsp -top $top; tee -o $W/ice40_$k.txt stat" >/dev/null 2>&1 &
    yosys -q -p "$F; $P synth_ecp5 -top $top; tee -o $W/ecp5_$k.txt stat" >/dev/null 2>&1 &
    wait
  fi
  v=($(cnt $W/ice40_$k.txt '^SB_LUT4$') $(cnt $W/ice40_$k.txt '^SB_DFF') $(cnt $W/ice40_$k.txt '^SB_MAC16$') $(cnt $W/ice40_$k.txt '^SB_RAM40')
     $(cnt $W/ecp5_$k.txt '^LUT4$') $(cnt $W/ecp5_$k.txt '^TRELLIS_FF$') $(cnt $W/ecp5_$k.txt '^MULT18X18D$'))
  [ $k = board ] && v[4]=- && v[5]=- && v[6]=-  # not synthesized for ECP5 (the SPRAM is the UP5K's)
  name="\`$k\`"; [ $k = gv_core ] && name="\`gv_core\` without its kernels (sequencer, registers, queues)"
  [ $k = core ] && name="**the core \`gv_core\`, whole**"
  [ $k = core_lowarea ] && name="**the low-area core (\`Serial=1\`), whole**"
  [ $k = board ] && name="**the board (\`gv_board\`: SPI target, SPRAM controller, low-area core), whole; $(cnt $W/ice40_$k.txt '^SB_SPRAM256KA$') SB_SPRAM256KA**"
  case $k in *_serial) name="\`${k%_serial}\`, serial (\`Serial=1\`)" ;; esac
  echo "| $name | ${v[0]} | ${v[1]} | ${v[2]} | ${v[3]} | ${v[4]} | ${v[5]} | ${v[6]} |" >> "$OUT"
  echo "$k ${v[0]} ${v[2]} ${v[3]}" >> $W/fit.txt.part
done
mv $W/fit.txt.part $W/fit.txt

echo "hardware: place and route on the UP5K" >&2
declare -A PNR
BITSTREAM="the board does not place yet"
for k in idwt idwt_serial stitch affine_serial blend_serial board; do
  if [ $k != board ]; then  # the board's netlist comes from its synthesis above
    src="rtl/${k%_serial}.sv"; P=""
    case $k in
      idwt_serial) src="$src rtl/idwt_serial.sv"; P="chparam -set Serial 1 idwt_pnr;" ;;
      *_serial) src="$src rtl/patch_mix.sv rtl/patch_serial.sv" ;;
    esac
    yosys -q -p "read_verilog -sv rtl/pnr/${k%_serial}_pnr.sv $src; $P synth_ice40 -dsp -top ${k%_serial}_pnr -json $W/${k}_pnr.json" >/dev/null 2>&1
  fi
  f=""
  for seed in 1 2 3; do
    rm -f $W/${k}_pnr_$seed.asc
    nextpnr-ice40 --up5k --package sg48 --json $W/${k}_pnr.json --pcf-allow-unconstrained --freq 24 --seed $seed \
      --asc $W/${k}_pnr_$seed.asc > $W/${k}_pnr_$seed.log 2>&1 || true
    f="$f${f:+ / }$(grep 'Max frequency for clock' $W/${k}_pnr_$seed.log | tail -1 | sed -E 's/.*: ([0-9.]+) MHz.*/\1/' || true)"
  done
  lc=$(grep -m1 'ICESTORM_LC:' $W/${k}_pnr_1.log | sed -E 's/.*ICESTORM_LC: *([0-9]+).*/\1/' || true)
  ram=$(grep -m1 'ICESTORM_RAM:' $W/${k}_pnr_1.log | sed -E 's/.*ICESTORM_RAM: *([0-9]+).*/\1/' || true)
  PNR[$k]="$lc of 5280 | $ram of 30 | $f MHz"
  if [ $k = board ]; then
    # nextpnr writes its routing even when timing fails: a bitstream only from a seed that met 24 MHz.
    good=""
    for seed in 1 2 3; do
      if [ -s $W/board_pnr_$seed.asc ] && ! grep -q 'FAIL at 24.00 MHz' $W/board_pnr_$seed.log; then good=$seed; break; fi
    done
    if [ -n "$good" ] && icepack $W/board_pnr_$good.asc $W/gv_board.bin; then
      BITSTREAM="icepack wrote build/hardware/gv_board.bin ($(stat -c %s $W/gv_board.bin) bytes) from seed $good"
    elif [ -s $W/board_pnr_1.asc ]; then
      BITSTREAM="none: the board places and routes, but no seed meets 24 MHz ($f MHz), so icepack is not run"
    else
      BITSTREAM="nextpnr-ice40 did not place it: $(grep -m1 -E 'ERROR' $W/board_pnr_1.log | sed -E 's/^ERROR: //' || true)"
      PNR[$k]="$lc of 5280 (packed, before placement) | $ram of 30 | not placed"
    fi
  fi
done
{
  echo
  echo "## Place and route on the iCE40 UP5K"
  echo
  echo "\`nextpnr-ice40 --up5k --package sg48 --freq 24\`, seeds 1, 2 and 3 (the last post-route figure of"
  echo "each). Each design is wrapped in a harness (\`rtl/pnr/\`) that feeds its inputs from a shift"
  echo "register and folds its registered outputs into one pin, so it needs four pins and is timed"
  echo "register to register; the harness's own flip-flops are included in the cell counts."
  echo
  echo "| design | fits the UP5K by Yosys (LUT4 ≤ 5280, SB_MAC16 ≤ 8, EBR ≤ 30) | logic cells | EBR | fmax, seeds 1 / 2 / 3 |"
  echo "|---|---|---|---|---|"
  while read -r k l m r; do
    if [ "$l" -le 5280 ] && [ "$m" -le 8 ] && [ "$r" -le 30 ]; then fits=yes; else fits="no: $l LUT4, $m SB_MAC16, $r EBR"; fi
    # Yosys's LUT4 count is a lower bound: a design nextpnr could not place does not fit.
    case "${PNR[$k]:-}" in *"not placed"*) fits="no: $l LUT4 by Yosys, but more logic cells than the part once packed" ;; esac
    name="\`$k\`"; case $k in *_serial) name="\`${k%_serial}\`, serial" ;; core_lowarea) name="the low-area core" ;; board) name="the board" ;; esac
    if [ -n "${PNR[$k]:-}" ]; then echo "| $name | $fits | ${PNR[$k]} |"; else echo "| $name | $fits | | | |"; fi
  done < $W/fit.txt
  echo
  echo "Bitstream: $BITSTREAM."
  cat <<'TEXT'

## The 65² core and the UP5K

The whole board fits the UP5K's logic cells with almost none to spare (the table above) and
closes 24 MHz on each seed, with little margin: at this fill most of each critical path is
routing across a full part. What made it close: the reconstruction's sum is registered whole
and saturated between the core's write register and the port, and every function of the
configuration on a datapath (the saturation and overflow masks, the serial engine's shift,
whether the idwt is bypassed, a blend's source words) is a register, as is whether an idwt
pass is the last; START and its checks, the table word count and
the member-list check are registered too, each a clock later than the event it follows.
Its kernels fit with room, each closing 24 MHz in the
harnesses above: `idwt` in both
forms, `stitch`, and `affine` and `blend` in their serial form. The low-area configuration
(MaxGrid 65, 16 patches, two responses queued per read stream, serial kernels, a 16-bit memory
port, 17-bit addresses, configuration registers without read-back, a channel a START) decodes every
stream above bit-exactly in the UP5K's 128 KiB, every frame inside the 800 000 clocks of 30
frames/s at 24 MHz; the board around it decodes, through its pins and driven by the firmware,
every vector it takes and real cowheavy frames, at 30 frames/s or more with each frame's
coefficients sent over SPI. By Yosys's counts the fast core fits the larger family, an
ECP5-85F (LUT4 and MULT18 above); Debian 12 packages no nextpnr for ECP5, so there is no timing
for it here. What the low-area core does to save area, and what is left:

- **idwt.** The fast engine (`rtl/idwt.sv`) keeps no line memory: a 16-sample ring of raw
  samples, one of updated s' samples and a queue of d samples, read at five and four taps a
  clock (copies of each ring in EBR), and two five-stage pipelines. The low-area core runs
  `rtl/idwt_serial.sv` instead: each line is loaded whole into one half of ping-pong line
  buffers while the other half's line is computed, the update and then the output phase read
  one new tap a step into a four-tap window, and one four-stage datapath does both phases, the
  target folded into the weighted sum before a single fixed shift. It sustains about half a
  sample per clock, more than the low-area core's 16-bit memory port feeds it (two beats read
  and two written per coefficient), in 6 EBR and about half the logic cells.
- **affine and blend** (`Serial=1`, `rtl/patch_serial.sv`; in the low-area core one engine
  serves both, as their passes never overlap) evaluate one term per clock: per
  weight entry a sample uses, the bias and then each product (a 29-bit affine coefficient or a
  19-bit blend weight times a sample, as two 16x16 products, one SB_MAC16 each), then the shift,
  the saturation and the entry's weight (a third SB_MAC16); their tables are one memory each
  (48-bit rows for affine, 40-bit for blend: 3 EBR each). A global beat takes 4 (affine) or 3
  (blend) clocks, a sample on a patch seam up to four times that. Both tables hold their
  constant term folded by the firmware (affine's b_c, blend's (gamma << (Fb - Fg)) + 2^(Fb-1)),
  which the engine adds as it is. In the low-area core the engine reads a sample record's
  operands as it issues each term from a memory of four record slots (one EBR), not from
  flip-flops. The fast forms (four entries per clock, tables in flip-flops) take tens of
  thousands of LUT4 and 20–28 SB_MAC16.
- **The memory port** of the low-area core is the SPRAM's own 16 bits (`BeatBits=16`, CAPS.BEAT):
  the read and write generators walk elements of the buffer formats, a sample one beat, a
  coefficient or member entry two, a WEIGHT48 word three (a beat from each of its three planes,
  read like three more sample planes), a table word four, assembled in one 48-bit register
  on the way in; the response queues, the write register, the SPI target's words and the SPRAM
  arbiter are 16 bits wide. The four SPRAMs make one port of 64 K beats (`rtl/spram_ctrl.sv`:
  Yosys picks one by the top address bits and maps the byte strobes onto their nibble write
  masks; one access per clock, registered before the SPRAM: read latency 2). An idwt pass then reads and writes two beats per
  coefficient, which is what bounds it (about a quarter of a sample per clock); the fast core's
  64-bit port keeps its cycles.
- **The sequencer** (registers, read queues, address arithmetic) is the largest part left. In the
  low-area core the buffer address registers live in one EBR, from which the four buffers of a
  step are fetched before it starts (five clocks a step or pass); its two-entry response queues
  are shift pairs (no read mux); the saturation masks are one shift each. What is left over the
  part is mostly flip-flops without a LUT of their own (the fetched buffer addresses, the
  configuration fields written from the register port, the idwt's window and pipeline copies,
  the serial engine's bias and masks, queue entries), which take a logic cell each, the cycle
  counters, and the address and walk arithmetic of the read and write streams.
- **Memory.** 128 KiB of SPRAM (131 072 B) does not hold the frame plan at 65² (five frame
  buffers of 25 350 B, three 16 900 B coefficient planes, a 33 800 B weight table: about 216 KB).
  The low-area core takes a channel a START (`ChanOnly=1`, OPS.ONE_CHAN), and the firmware's
  channel plan (`firmware/core_driver.cpp`) keeps only what one channel needs beside the three
  frame buffers of the references and the output: per channel a PRED_ONLY START predicts into
  the output's own plane (a second affine source into one spare plane), while the channel's
  coefficients arrive in the one coefficient plane, then a START reconstructs in place over the
  prediction (each sample's prediction is read before its reconstruction is written) and
  stitches; the tables hold one channel's rows; the weights are WEIGHT48 words (43 bits at 16
  patches) in three sample-sized planes. The figures of the board test above (its first line)
  give the bytes: the plan fits with about 1.8 KB to spare. The firmware refuses a sequence whose
  buffers exceed the core's memory (CAPS.ADDR_BITS).
- **SPI.** At SCK = clk/4 the SPI target moves 0.75 MB/s over one data line and 3 MB/s over four
  (`docs/spi.md`); a 65² coefficient plane (16 900 B) takes about 135 000 clocks over four lines.
  The firmware sends a channel's plane while the core predicts that channel, and the next
  channel's tables while it reconstructs this one, so a B-frame (whose prediction is the
  longest) hides its coefficients' transfer, and I- and P-frames spend it instead of prediction
  clocks they do not have; the board's figures above are its slowest frames with all of that.
  Reading each decoded frame back (25 350 B, about 203 000 clocks), which this firmware needs
  for the next frames' affine centres, goes a channel at a time while the core predicts the
  next (the last channel after the frame): with it the board runs at 27–30 frames/s (the second
  figure of each line; the first comes from a run in which the read-back costs nothing). An I-
  or P-frame has too little prediction to hide it behind; computing the centres in the core
  would take the read-back out of decoding altogether.
## The original-connectivity layer: in the host or the firmware, not the core

The layer of `bitstream.md` §17 (kernel `vertex`) turns each decoded frame into the user's own
vertices. It stays out of the decoder core, for three reasons that follow from its arithmetic:

- **Its input is the stitched frame, which the firmware already has.** The firmware reads every
  decoded frame back for the next frames' affine centres; the layer samples the same words. In
  the core it would need a second read of the output planes at random addresses (one 2×2 cell
  per vertex, in the original vertex order), which the core's streaming ports do not do.
- **Its work is small, and of another kind.** Per vertex: a bilinear sample (16 multiplies),
  two cross products (12), two normalizations (three squares, an integer square root of a sum
  below 2^62 and three divisions each) and the 3×3 residual product (9): for cowheavy's 2 904
  vertices 124 872 multiplies, 5 808 square roots and 17 424 divisions a frame, counted from
  §17.3. Square roots and 64-bit divisions would each be a new unit in the UP5K, whose 5 280
  cells the core already fills.
- **Its entropy decoding is §7.1's range coder**, which the firmware already runs for the
  coefficients (the core never sees a bit string).

The faces come once per sequence through Draco's edgebreaker; a device without Draco's decoder
receives them from its host already decoded (they do not change from frame to frame). The model
(`model/vertex.cpp`) is the reference: all of it but the faces is integer arithmetic on the frame's
samples, so a firmware port needs no floating point. This firmware does not run the layer yet.
TEXT
} >> "$OUT"
mv "$OUT" docs/hardware.md
echo "hardware: wrote docs/hardware.md" >&2
