#!/usr/bin/env bash
# Reduced precision against float32 (issue 41): `t4t bench` in float32, bfloat16 and int8 on one model
# at each size (2 threads, batch 1, median of RUNS frames, the arg-max agreement with float32 on a real
# image), beside ONNX Runtime float32 on `t4t export`'s graph of the same model, in the same
# run. With EVAL="DATASET:ROOT ..." also `t4t eval --split test --dtype` on those splits: mIoU per
# precision and the pixels' arg-max agreement. int8 needs calibrated input scales: `t4t calibrate-int8`
# on CALIBRATE="DATASET:ROOT:SPLIT" (default: 32 generated close-ups of seed 5, none of the test
# splits' scenes) into a temporary copy of the checkpoint; int8 is left out for --random-weights.
# ROUNDS (default 3) rounds, each timing every precision in turn (this machine drifts by 10-20% over
# minutes): medians over the rounds, each round's ratio to float32, their range. Then each reduced
# precision once more with `t4t bench --paired` (PAIRED_RUNS, default 100: 20 pairs of 5-frame blocks
# of it and of float32 alternating in one process, so that the drift cancels): the median ratio of
# the pairs and its quartiles.
# Prints Markdown tables; progress on stderr.
# The model: the shipped demo model by default; MODEL_ARGS="--model pvt_tiny --classes 12,13
# --random-weights" for the issue's pvt_tiny (speed does not depend on the weights).
# Needs tests/onnx's onnxruntime-node (cd tests/onnx && npm ci --ignore-scripts); NO_ORT=1 skips it.
# Usage: scripts/bench_dtypes.sh [BUILD_DIR] [RUNS] [SIZES...]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
RUNS=${2:-40}
ROUNDS=${ROUNDS:-3}
PAIRED_RUNS=${PAIRED_RUNS:-100}
shift $(( $# > 2 ? 2 : $# ))
SIZES=("$@")
[ ${#SIZES[@]} -gt 0 ] || SIZES=(512x512 256x256)
read -r -a MODEL <<< "${MODEL_ARGS:---checkpoint models/demo/t4t_demo.pth}"
IMAGE=${IMAGE:-assets/samples/glass_closeup_1.jpg}
THREADS=2
T4T="$BUILD/t4t"
ORT=tests/onnx/ort.mjs
[ -x "$T4T" ] || { echo "bench_dtypes: no '$T4T' (build the t4t target first)" >&2; exit 1; }
USE_ORT=1
[ -n "${NO_ORT:-}" ] && USE_ORT=0
if [ $USE_ORT = 1 ] && [ ! -d tests/onnx/node_modules/onnxruntime-node ]; then
  echo "bench_dtypes: onnxruntime-node is missing: (cd tests/onnx && npm ci --ignore-scripts), or NO_ORT=1" >&2; exit 1
fi
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

field() {  # field FILE EXPRESSION: a value of a JSON file
  python3 -c "import json, sys; j = json.load(open(sys.argv[1])); print($2)" "$1"
}

DTYPES=(float32 bfloat16)
INT8_MODEL=()
if [ "${MODEL[0]}" = "--checkpoint" ]; then
  if [ -n "${CALIBRATE:-}" ]; then
    IFS=: read -r cds croot csplit <<< "$CALIBRATE"
  else
    cds=trans10k; croot="$TMP/calibration"; csplit=val
    echo "bench_dtypes: generating 32 close-ups to calibrate int8 on" >&2
    "$T4T" sim dataset --format trans10k --out "$croot" --train 0 --val 32 --test 0 --size 256x256 --seed 5 >&2
  fi
  echo "bench_dtypes: calibrate-int8 on $croot ($csplit)" >&2
  "$T4T" calibrate-int8 "${MODEL[@]}" --dataset "$cds" --data-root "$croot" --split "$csplit" --images 32 \
    --threads "$THREADS" --out "$TMP/int8.pth" >&2
  INT8_MODEL=(--checkpoint "$TMP/int8.pth")
  DTYPES+=(int8)
fi
model_for() {  # model_for DTYPE: the model arguments of that precision
  if [ "$1" = int8 ]; then echo "${INT8_MODEL[@]}"; else echo "${MODEL[@]}"; fi
}

# ROUNDS rounds, each timing every precision once in turn: this machine's speed drifts by 10-20% over
# minutes, so each round's ratios compare runs minutes apart at most; the table gives the median of the
# rounds' medians and ratios, and the ratios' range
median() { python3 -c "import statistics, sys; print(statistics.median(float(v) for v in sys.argv[1:]))" "$@"; }
rows=()
for size in "${SIZES[@]}"; do
  h=${size%x*}; w=${size#*x}
  for ((round = 1; round <= ROUNDS; round++)); do
    for dtype in "${DTYPES[@]}"; do
      echo "bench_dtypes: $size $dtype, $RUNS runs (round $round of $ROUNDS)" >&2
      read -r -a M <<< "$(model_for "$dtype")"
      "$T4T" bench "${M[@]}" --size "$size" --runs "$RUNS" --warmup 5 --threads "$THREADS" --dtype "$dtype" \
        --image "$IMAGE" --json > "$TMP/${dtype}_${size}_$round.json"
    done
  done
  ms() { for ((r = 1; r <= ROUNDS; r++)); do field "$TMP/${1}_${size}_$r.json" "j['latency_ms']['median']"; done; }
  read -r -a F <<< "$(ms float32 | tr '\n' ' ')"
  f=$(median "${F[@]}")
  for dtype in "${DTYPES[@]}"; do
    J="$TMP/${dtype}_${size}_1.json"
    ran=$(field "$J" "j['dtype']")
    agree=$(field "$J" "' / '.join('%.2f%%' % (100 * a) for a in j.get('argmax_agreement_vs_float32', [])) or '-'")
    read -r -a T <<< "$(ms "$dtype" | tr '\n' ' ')"
    ratios=()
    for ((r = 0; r < ROUNDS; r++)); do ratios+=("$(python3 -c "print(${T[$r]} / ${F[$r]})")"); done
    t=$(median "${T[@]}")
    ratio=$(python3 -c "import sys; r = sorted(map(float, sys.argv[2:])); print('%.2fx' % float(sys.argv[1]) + ('' if len(r) < 2 else ' (%.2f-%.2f)' % (r[0], r[-1])))" \
      "$(median "${ratios[@]}")" "${ratios[@]}")
    paired=-
    if [ "$dtype" != float32 ] && [ "$ran" != float32 ]; then
      echo "bench_dtypes: $size $dtype paired with float32, $PAIRED_RUNS runs" >&2
      "$T4T" bench "${M[@]}" --size "$size" --runs "$PAIRED_RUNS" --warmup 5 --threads "$THREADS" --dtype "$dtype" \
        --image "$IMAGE" --paired --json > "$TMP/paired_${dtype}_$size.json"
      paired=$(field "$TMP/paired_${dtype}_$size.json" \
        "(lambda p: '%.3fx (%.3f-%.3f)' % (p['ratio_median'], p['ratio_p25'], p['ratio_p75']))(j['paired_with_float32'])")
    fi
    rows+=("| $size | t4t $ran | $(printf %.1f "$t") | $(python3 -c "print('%.2f' % (1000 / $t))") | $ratio | $paired | $agree |")
  done
  if [ $USE_ORT = 1 ]; then
    echo "bench_dtypes: $size ONNX Runtime float32, $RUNS runs" >&2
    "$T4T" export "${MODEL[@]}" --size "$size" --out "$TMP/model_$size.onnx" >&2
    node "$ORT" bench "$TMP/model_$size.onnx" "1x3x${h}x${w}" --threads "$THREADS" --runs "$RUNS" --warmup 3 > "$TMP/ort_$size.json"
    o=$(field "$TMP/ort_$size.json" "'%.1f' % j['latency_ms']['median']")
    rows+=("| $size | ONNX Runtime $(field "$TMP/ort_$size.json" "j['onnxruntime']") float32 | $o | $(field "$TMP/ort_$size.json" "'%.2f' % j['fps']") | $(python3 -c "print('%.2fx' % ($o / $f))") | - | - |")
  fi
done

echo "$(field "$TMP/float32_${SIZES[0]}_1.json" "j['model'] + ', heads ' + ','.join(map(str, j['classes']))"), batch 1, $THREADS threads; the median of $ROUNDS rounds' medians of $RUNS frames (each round times every precision in turn; of float32's time: the median of the rounds' ratios, and their range; paired: the median of $((PAIRED_RUNS / 5)) ratios of alternating 5-frame blocks in one process, and their quartiles); agreement on '$IMAGE' (head 1 / head 2)"
echo "machine: $(nproc) CPUs ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')), load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| size | path | median ms | frames/s | of float32's time | paired with float32 | arg-max agreement with float32 |"
echo "|---|---|---|---|---|---|---|"
printf '%s\n' "${rows[@]}"

read -r -a SPLITS <<< "${EVAL:-}"
[ ${#SPLITS[@]} -gt 0 ] || exit 0
echo
header="| split | float32 mIoU |"; rule="|---|---|"
for dtype in "${DTYPES[@]:1}"; do header+=" $dtype mIoU (difference) | $dtype pixels' arg-max agreement |"; rule+="---|---|"; done
echo "$header"
echo "$rule"
for s in "${SPLITS[@]}"; do
  ds=${s%%:*}; root=${s#*:}
  echo "bench_dtypes: eval $root" >&2
  for dtype in "${DTYPES[@]}"; do
    read -r -a M <<< "$(model_for "$dtype")"
    "$T4T" eval "${M[@]}" --dataset "$ds" --data-root "$root" --split test --threads "$THREADS" --dtype "$dtype" --json \
      > "$TMP/eval_$dtype.json"
  done
  a=$(field "$TMP/eval_float32.json" "100 * j['mIoU']")
  row="| $ds $root | $(printf %.2f "$a")% |"
  for dtype in "${DTYPES[@]:1}"; do
    b=$(field "$TMP/eval_$dtype.json" "100 * j['mIoU']")
    row+=" $(printf %.2f "$b")% ($(python3 -c "print('%+.2f' % ($b - $a))")) | $(field "$TMP/eval_$dtype.json" "'%.3f%%' % (100 * j.get('argmax_agreement_vs_float32', float('nan')))") |"
  done
  echo "$row"
done
