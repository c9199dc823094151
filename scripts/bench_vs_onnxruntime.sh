#!/usr/bin/env bash
# t4t against ONNX Runtime on the same model: the graph `t4t export` writes, run by ONNX Runtime's
# CPU execution provider (float32, all graph optimisations, 2 intra-op threads, batch 1), beside
# `t4t bench` (float32, 2 threads, batch 1), at 512x512 and 256x256. Prints a Markdown table.
# The model: pvt_tiny dual-head with random weights by default (speed does not depend on them, as in
# scripts/bench_vs_eager.sh); MODEL_ARGS="--checkpoint models/demo/t4t_demo.pth" for another.
# Needs node and tests/onnx's onnxruntime-node (cd tests/onnx && npm ci --ignore-scripts).
# Usage: scripts/bench_vs_onnxruntime.sh [BUILD_DIR] [RUNS] [SIZES...]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
RUNS=${2:-40}
shift $(( $# > 2 ? 2 : $# ))
SIZES=("$@")
[ ${#SIZES[@]} -gt 0 ] || SIZES=(512x512 256x256)
read -r -a MODEL <<< "${MODEL_ARGS:---model pvt_tiny --classes 12,13 --random-weights}"
THREADS=2
T4T="$BUILD/t4t"
ORT=tests/onnx/ort.mjs
[ -x "$T4T" ] || { echo "bench_vs_onnxruntime: no '$T4T' (build the t4t target first)" >&2; exit 1; }
[ -d tests/onnx/node_modules/onnxruntime-node ] ||
  { echo "bench_vs_onnxruntime: onnxruntime-node is missing: (cd tests/onnx && npm ci --ignore-scripts)" >&2; exit 1; }
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

field() {  # field FILE EXPRESSION: a value of a JSON file
  node -e "const j = JSON.parse(require('fs').readFileSync(process.argv[1], 'utf8')); console.log($2)" "$1"
}

rows=()
for size in "${SIZES[@]}"; do
  h=${size%x*}; w=${size#*x}
  echo "bench_vs_onnxruntime: $size: exporting, then t4t and ONNX Runtime, $RUNS runs each" >&2
  "$T4T" export "${MODEL[@]}" --size "$size" --out "$TMP/model_$size.onnx" >&2
  "$T4T" bench "${MODEL[@]}" --size "$size" --runs "$RUNS" --warmup 3 --threads "$THREADS" --json > "$TMP/t4t_$size.json"
  node "$ORT" bench "$TMP/model_$size.onnx" "1x3x${h}x${w}" --threads "$THREADS" --runs "$RUNS" --warmup 3 > "$TMP/ort_$size.json"
  t=$(field "$TMP/t4t_$size.json" "j.latency_ms.median.toFixed(1)")
  o=$(field "$TMP/ort_$size.json" "j.latency_ms.median.toFixed(1)")
  rows+=("| $size | $t | $(field "$TMP/t4t_$size.json" "j.fps.toFixed(2)") | $o | $(field "$TMP/ort_$size.json" "j.fps.toFixed(2)") | $(node -e "console.log(($o / $t).toFixed(2))")x |")
done

model=$(field "$TMP/t4t_${SIZES[0]}.json" "j.model + ', heads ' + j.classes.join(',')")
ortv=$(field "$TMP/ort_${SIZES[0]}.json" "j.onnxruntime")
echo "$model, float32, batch 1, $THREADS threads, median of $RUNS runs; ONNX Runtime $ortv (CPU EP, all graph optimisations) on \`t4t export\`'s graph"
echo "machine: $(nproc) CPUs ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')), load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| size | t4t ms | t4t frames/s | ONNX Runtime ms | ONNX Runtime frames/s | t4t speed-up |"
echo "|---|---|---|---|---|---|"
printf '%s\n' "${rows[@]}"
