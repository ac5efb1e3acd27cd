#!/usr/bin/env bash
# Regenerates docs/results.md: gv against Draco on the shared sequences, all measured by the same
# `gv eval` / `gv compare` (the thesis' L2 shape distance, x 1e-4 of the bounding-box diagonal).
#   scripts/results.sh [DATA_DIR]      (default ../shared/data; needs a build and Debian's draco)
# Takes about 90 minutes on 2 cores. Work files go to build/results/ (replaced on each run).
set -euo pipefail
cd "$(dirname "$0")/.."
DATA=${1:-../shared/data}
GV=build/host/gv
BENCH=build/bench/bench_pipeline
W=build/results
SAMPLES=20000
command -v draco_encoder >/dev/null || { echo "results: draco_encoder missing (apt-get install draco)"; exit 1; }
command -v gltfpack >/dev/null || { echo "results: gltfpack missing (apt-get install gltfpack)"; exit 1; }
[ -x "$GV" ] && [ -x "$BENCH" ] || { echo "results: build first (scripts/test.sh or scripts/setup.sh)"; exit 1; }
[ -d "$DATA/cowheavy" ] || { echo "results: $DATA/cowheavy not found"; exit 1; }
mkdir -p "$W"
OUT=$W/results.md.part
{
echo "# Results"
echo
echo "Regenerate with \`scripts/results.sh\` ($(date -u +%Y-%m-%d), $(nproc) cores). Error: the thesis' L2 shape"
echo "distance (section 7.1), symmetric RMS point-to-surface distance over $SAMPLES area-uniform samples per"
echo "direction, x 1e-4 of the first frame's bounding-box diagonal, averaged over frames (\`gv eval\`,"
echo "\`gv compare\`). Rate: bits per original vertex per frame, every byte of the file counted."
echo "Geometry images at 257x257 unless said, 4x4 patches, DD 13/7, I-frames where auto finds them cheaper and at least every 250 frames"
echo "(gv encode's default --gop; 60 in the P-global, P-local and B-local rows, as before that default); B-frames get 0.06 of an I-frame's bits (gv encode's default --bbits; 0.1 in B-local). P-frames: 0.3"
echo "(thesis Table 6.2) in the P-global, P-local and B-local rows; in the auto rows gv encode's default --pbits auto, the"
echo "share of 0.2, 0.25 and 0.3 that leaves the least sample error. B-local: one B-frame between references, local"
echo "transforms and blend (global where the local side information alone exceeds a frame's bits). auto: the predictor"
echo "chosen per frame with one B-frame between references, on the grid gv prepare --size auto chooses: gv encode's"
echo "defaults; auto-norep: auto with every frame coded in the GOP pattern (--repeats off: no frame coded as a copy of"
echo "an earlier one it equals); auto-257: the same as auto on 257x257; auto-noB: auto-257 without B-frames. The P-global,"
echo "P-local and B-local rows code every frame in the pattern too (--repeats off). Allocation: in the auto rows gv encode's"
echo "default --allocate slope (the shares place the I-frames' bits, then each P- and B-frame is cut where its error falls by"
echo "less than one slope a byte, B-frames at 3 times it, the slope steered to keep the rate; kept where it lands within 1% of"
echo "the rate with less sample error than every frame at its share); auto-shares: auto with every frame at its share"
echo "(--allocate shares), as the I-only, P-global, P-local and B-local rows."
echo
} > "$OUT"

for seq in cowheavy horse-gallop; do
  V=$(grep -c '^v ' "$DATA/$seq/$(ls "$DATA/$seq" | sort -V | head -1)")
  P=$W/$seq-257
  echo "results: $seq: prepare" >&2
  $GV prepare "$DATA/$seq" -o "$P" --size 257 -y > "$W/$seq-prepare.txt"
  floor=$($GV compare "$DATA/$seq" "$P" --samples $SAMPLES --csv | awk -F, '$1=="mean"{print $2, $3}')
  resample=${floor% *}; hd0=${floor#* }
  PA=$W/$seq-auto  # gv prepare's default grid (--size auto): its floor, and gv encode's defaults on it
  $GV prepare "$DATA/$seq" -o "$PA" -y > "$W/$seq-prepare-auto.txt"
  floora=$($GV compare "$DATA/$seq" "$PA" --samples $SAMPLES --csv | awk -F, '$1=="mean"{print $2, $3}')
  na=$(sed -n 's/.*"grid": \([0-9]*\).*/\1/p' "$PA/prepare.json")
  {
    echo "## $seq ($V vertices, $(ls "$P/frames" | wc -l) frames)"
    echo
    sf=$(sed -n 's/.*"stretch_frames": "\([a-z]*\)".*/\1/p' "$P/prepare.json")
    echo "Resampling error of the uncompressed 257x257 geometry images: L2 $resample, Hausdorff $hd0 (the stretch"
    echo "minimized over $( [ "$sf" = all ] && echo "every frame" || echo "the first frame"), as \`gv prepare --stretch auto\` measured nearer)."
    echo "On the grid \`gv prepare\` chooses (--size auto, the default), ${na}x${na}: L2 ${floora% *}, Hausdorff ${floora#* }"
    echo "($(sed -n 's/.*"grid_choice": "\([^"]*\)".*/\1/p' "$PA/prepare.json"))."
    echo
    echo "Speed: \`bench_pipeline prepare\` (seconds per stage, least of 3 runs) and \`bench_pipeline encode\`"
    echo "(4 bpvf, one run: each predictor with no B-frames at GOP 20, then gv encode's defaults with the slope"
    echo "pass and with every frame at its share), on 1 thread and on all:"
    echo
    echo '```'
    "$BENCH" prepare "$DATA/$seq"
    echo
    "$BENCH" --repeat 1 encode "$P" 2>/dev/null
    echo '```'
    echo
    echo "| coder | 1 bpvf | 2 bpvf | 4 bpvf | 8 bpvf | encode frames/s | decode frames/s |"
    echo "|---|---|---|---|---|---|---|"
  } >> "$OUT"
  CSV=$W/$seq-rd.csv  # the plot's data: bpvf,L2 per coder, one gnuplot data block each
  : > "$CSV"
  plot=""; block=0; copies=0; allocs=""; norep_note=""
  for mode in I-only P-global P-local B-local auto auto-shares auto-norep auto-257 auto-noB; do
    src=$P
    case $mode in
      I-only)   args="--gop 1 --bframes 0 --predict identity --pbits 0.3" ;;
      P-global) args="--predict global --bframes 0 --pbits 0.3 --repeats off --gop 60 --allocate shares" ;;
      P-local)  args="--predict local --bframes 0 --pbits 0.3 --repeats off --gop 60 --allocate shares" ;;
      B-local)  args="--predict local --bframes 1 --blend local --pbits 0.3 --bbits 0.1 --repeats off --gop 60 --allocate shares" ;;  # local blends' side information is about 0.06 alone
      auto)     args="--predict auto"; src=$PA ;;  # gv encode's defaults: one B-frame at --bbits 0.06, --pbits auto, --allocate slope
      auto-shares) args="--predict auto --allocate shares"; src=$PA ;;
      auto-norep) args="--predict auto --repeats off"; src=$PA ;;  # every frame coded in the GOP pattern
      auto-257) args="--predict auto" ;;
      auto-noB) args="--predict auto --bframes 0" ;;
    esac
    row="| gv $mode |"
    efps=""; dfps=""
    if [ "$mode" = auto-norep ] && [ "${copies:-0}" = 0 ]; then
      # No frame repeats one of its GOP: --repeats off plans the same GOPs, the same streams.
      echo "${autorow/gv auto |/gv auto-norep |} |" >> "$OUT"
      norep_note=" It coded none, so the auto-norep row is auto's streams (--repeats off plans the same GOPs)."
      printf '%s\n\n\n' "$autocsv" >> "$CSV"
      block=$((block + 1))  # the data block kept, the plot's line not drawn twice
      continue
    fi
    for bpv in 1 2 4 8; do
      echo "results: $seq $mode $bpv bpv" >&2
      f=$W/$seq-$mode-$bpv.gv
      enc=$($GV encode "$src" -o "$f" --bpv $bpv $args -y)
      if [ "$mode" = auto ]; then
        copies=$(echo "$enc" | sed -n 's/.*; \([0-9]*\) copies of earlier frames.*/\1/p')
        allocs="$allocs${allocs:+; }$bpv bpvf $(echo "$enc" | sed -n 's/.*allocation: //p')"
      fi
      e=$(echo "$enc" | sed -n 's/.*(\([0-9.]*\) frames\/s).*/\1/p')
      ev=$($GV eval "$DATA/$seq" "$f" --samples $SAMPLES --json)
      l2=$(printf '%.4f' "$(echo "$ev" | sed -n 's/.*"mean_l2_e4":\([0-9.e+-]*\).*/\1/p')")
      rate=$(printf '%.4f' "$(echo "$ev" | sed -n 's/.*"bpvf":\([0-9.e+-]*\).*/\1/p')")
      # Decode rate: gv decode of the whole stream to raw frames (gv eval's time includes the metric).
      d=$($GV decode "$f" -o "$W/decode.raw" -y 2>&1 | sed -n 's/.*output written: \([0-9.]*\) frames\/s.*/\1/p')
      rm -f "$W/decode.raw"
      row="$row $l2 (${rate}) |"
      echo "$rate,$l2" >> "$CSV"
      efps="$efps $e"; dfps="$dfps $d"
    done
    em=$(echo $efps | awk '{s=0; for(i=1;i<=NF;i++) s+=$i; printf "%.1f", s/NF}')
    dm=$(echo $dfps | awk '{s=0; for(i=1;i<=NF;i++) s+=$i; printf "%.1f", s/NF}')
    echo "$row $em | $dm |" >> "$OUT"
    if [ "$mode" = auto ]; then autorow="$row $em | $dm"; autocsv=$(tail -n 4 "$CSV"); fi
    printf '\n\n' >> "$CSV"
    plot="$plot${plot:+, }'$CSV' index $block using 1:2 with linespoints title 'gv $mode'"
    block=$((block + 1))
  done
  {
    echo
    echo "Cells: L2 (actual bpvf). gv auto coded ${copies:-0} of the $(ls "$P/frames" | wc -l) frames as copies of earlier frames that they"
    echo "equal to within half a quantization step (gv encode --repeats on, the default).$norep_note Allocation of gv auto, per rate:"
    echo "$allocs."
    echo
    echo "Draco per frame (Debian's draco, default compression level), decoded and"
    echo "measured by \`gv compare\`:"
    echo
    echo "| Draco | L2 | bpvf |"
    echo "|---|---|---|"
  } >> "$OUT"
  for qp in 8 11 14; do
    echo "results: $seq draco qp $qp" >&2
    D=$W/$seq-draco-$qp
    rm -rf "$D"; mkdir -p "$D"
    bytes=0; n=0
    for obj in $(ls "$DATA/$seq" | sort -V); do
      draco_encoder -i "$DATA/$seq/$obj" -o "$D/${obj%.obj}.drc" -qp $qp >/dev/null
      draco_decoder -i "$D/${obj%.obj}.drc" -o "$D/${obj}" >/dev/null
      bytes=$((bytes + $(stat -c %s "$D/${obj%.obj}.drc"))); n=$((n + 1))
    done
    l2=$($GV compare "$DATA/$seq" "$D" --samples $SAMPLES --csv | awk -F, '$1=="mean"{print $2}')
    rate=$(awk -v b=$bytes -v v=$V -v n=$n 'BEGIN{printf "%.3f", 8*b/(v*n)}')
    echo "| -qp $qp | $l2 | $rate |" >> "$OUT"
    echo "$rate,$l2" >> "$CSV"
  done
  plot="$plot, '$CSV' index $block using 1:2 with linespoints title 'Draco -qp 8, 11, 14'"
  block=$((block + 1))
  printf '\n\n' >> "$CSV"
  # gltfpack (Debian's, meshoptimizer): the whole animation as glTF morph targets (gv convert),
  # positions quantized to -vp bits and compressed with -cc; read back by gv (its
  # EXT_meshopt_compression decoder) and measured by gv compare.
  {
    echo
    echo "gltfpack $(gltfpack -v 2>&1 | head -1 | sed 's/^gltfpack //') morph targets (\`gv convert\` to one .glb, then \`gltfpack -cc -vp N\`), measured by \`gv compare\`:"
    echo
    echo "| gltfpack | L2 | bpvf |"
    echo "|---|---|---|"
  } >> "$OUT"
  $GV convert "$DATA/$seq" -o "$W/$seq-morph.glb" -y -q
  for vp in 8 11 14 16; do
    echo "results: $seq gltfpack -vp $vp" >&2
    g=$W/$seq-gltfpack-$vp.glb
    gltfpack -i "$W/$seq-morph.glb" -o "$g" -cc -vp $vp >/dev/null
    l2=$($GV compare "$DATA/$seq" "$g" --samples $SAMPLES --csv | awk -F, '$1=="mean"{print $2}')
    rate=$(awk -v b=$(stat -c %s "$g") -v v=$V -v n=$(ls "$P/frames" | wc -l) 'BEGIN{printf "%.3f", 8*b/(v*n)}')
    echo "| -cc -vp $vp | $l2 | $rate |" >> "$OUT"
    echo "$rate,$l2" >> "$CSV"
  done
  plot="$plot, '$CSV' index $block using 1:2 with linespoints title 'gltfpack -cc -vp 8, 11, 14, 16'"
  block=$((block + 1))
  printf '\n\n' >> "$CSV"
  # The original-connectivity mode (bitstream.md §17): the user's own mesh back, measured on it;
  # the grid is chosen per sequence by gv encode. One rate is half of Draco -qp 11's.
  half=$(awk -F'|' '$2 ~ /-qp 11/ {gsub(/ /, "", $4); printf "%.4f\n", $4 / 2}' "$OUT" | tail -1)
  {
    echo
    echo "Original connectivity (\`gv encode --connectivity original\`, docs/bitstream.md §17): the original"
    echo "vertices and faces decoded and measured, the grid, B-frames, layer share and P-frame share chosen by gv encode (the least L2 of the decoded original meshes on 24 frames; the geometry images at constant slope where that was nearer), one I-frame. $half bpvf is half"
    echo "of Draco -qp 11's rate. KG error and vertex RMS by \`gv compare\` of the decoded OBJ frames. images: the geometry images at constant slope or at their shares; fit: the weight of their fit to the vertices (smooth between them, near them at their places; host/vertices.hpp fit_images); ratio, rounding: the layer's tangential step over its normal step, and its dead zone (q = floor(|x| + rounding) towards the prediction; a B-frame's rounding 0.75 less)."
    echo
    echo "| target bpvf | L2 | bpvf | Hausdorff | vertex RMS | KG % | grid | B-frames | layer share | P-frame share | images | fit | ratio, rounding | faces, vertices |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
  } >> "$OUT"
  for bpv in 2 3 4 8 $half 16; do
    echo "results: $seq original connectivity $bpv bpv" >&2
    f=$W/$seq-original-$bpv.gv
    enc=$($GV encode "$DATA/$seq" -o "$f" --bpv $bpv --connectivity original -y)
    grid=$(echo "$enc" | sed -n 's/.*grid \([0-9]*x[0-9]*\).*/\1/p')
    nb=$(echo "$enc" | sed -n 's/.*, \([0-9]*\) B-frames,.*/\1/p')
    share=$(echo "$enc" | sed -n 's/.*layer share \([0-9.]*\).*/\1/p')
    pshare=$(echo "$enc" | sed -n 's/.*P-frame share \([0-9.]*\).*/\1/p')
    alloc=$(echo "$enc" | grep -q 'geometry images at constant slope' && echo slope || echo shares)
    fit=$(echo "$enc" | sed -n 's/.*fitted to the vertices (weight \([0-9.e+-]*\)).*/\1/p'); fit=${fit:--}
    rnd=$(echo "$enc" | sed -n 's/.*tangent ratio \([0-9.]*\), rounding \([0-9.]*\)).*/\1, \2/p')
    ev=$($GV eval "$DATA/$seq" "$f" --samples $SAMPLES --json)
    l2=$(printf '%.4f' "$(echo "$ev" | sed -n 's/.*"mean_l2_e4":\([0-9.e+-]*\).*/\1/p')")
    hd=$(printf '%.2f' "$(echo "$ev" | sed -n 's/.*"mean_hausdorff_e4":\([0-9.e+-]*\).*/\1/p')")
    rate=$(printf '%.4f' "$(echo "$ev" | sed -n 's/.*"bpvf":\([0-9.e+-]*\).*/\1/p')")
    rm -rf "$W/orig-frames"; mkdir -p "$W/orig-frames"
    $GV decode "$f" -o "$W/orig-frames/f_%04d.obj" -q
    cmp=$($GV compare "$DATA/$seq" "$W/orig-frames" --samples $SAMPLES --csv | awk -F, '$1=="mean"{printf "%.4f | %.4f", $4, $5}')
    nf=$(grep -c '^f ' "$W/orig-frames/f_0001.obj"); nv=$(grep -c '^v ' "$W/orig-frames/f_0001.obj")
    echo "| $bpv | $l2 | $rate | $hd | $cmp | $grid | $nb | $share | $pshare | $alloc | $fit | $rnd | $nf, $nv |" >> "$OUT"
    echo "$rate,$l2" >> "$CSV"
  done
  rm -rf "$W/orig-frames"
  plot="$plot, '$CSV' index $block using 1:2 with linespoints title 'gv original connectivity'"
  # The rate-distortion plot: L2 against bpvf, both logarithmic.
  gnuplot <<PLOT
set terminal pngcairo size 900,560 noenhanced
set output 'docs/rd-$seq.png'
set datafile separator ','
set logscale xy
set xlabel 'bits per vertex per frame (every byte of the file)'
set ylabel 'L2 shape distance x 1e-4'
set title '$seq: gv against Draco per frame and gltfpack morph targets'
set grid
set key outside right
plot $plot
PLOT
  {
    echo
    echo "![L2 against bpvf on $seq: gv, Draco and gltfpack](rd-$seq.png)"
    echo
  } >> "$OUT"
done
mv "$OUT" docs/results.md
echo "results: wrote docs/results.md" >&2
