#!/usr/bin/env bash
# make demo: the main job on the bundled default, with no network and nothing outside the repository.
#  1. segments the bundled sample images (assets/samples) with both heads of the dual-head model:
#     palette masks and overlays;
#  2. generates a short walk through the synthetic indoor world (t4t sim walk, fixed seed: the same
#     walk every time) and runs the navigation-assistance system on it: event log, overlay video,
#     speech WAVs and the timing summary.
set -euo pipefail
BUILD=${1:-build}
OUT=${OUT:-out/demo}
CHECKPOINT=${CHECKPOINT:-}
# The shipped demo model (models/demo: float16 weights, its input size in size.txt beside them) unless
# CHECKPOINT names another one. The encoder and heads come from the checkpoint itself and the input
# size from the size.txt beside it; MODEL and SIZE override them.
if [ -z "$CHECKPOINT" ] && [ -f models/demo/t4t_demo.pth ]; then
  CHECKPOINT=models/demo/t4t_demo.pth
fi
model=()
size=()
[ -n "${MODEL:-}" ] && model=(--model "$MODEL")
[ -n "${SIZE:-}" ] && size=(--size "$SIZE")
ck=()
if [ -n "$CHECKPOINT" ]; then
  ck=(--checkpoint "$CHECKPOINT")
  echo "model: $("$BUILD/t4t" info "${ck[@]}" "${model[@]}" "${size[@]}" 2>/dev/null | head -1) from $CHECKPOINT"
else
  model=(--model "${MODEL:-pvt_tiny}" --classes 12,13 --random-weights)
  size=(--size "${SIZE:-512x512}")
  echo "NOTE: no checkpoint: the weights are RANDOM, so the masks and messages show the pipeline at"
  echo "      work, not real segmentation. Give CHECKPOINT=path.pth (and SIZE) to use your own."
fi
mkdir -p "$OUT"
echo "== 1/2 segmenting assets/samples"
"$BUILD/t4t" segment "${model[@]}" "${size[@]}" --input assets/samples --out "$OUT/segment" \
  --palette trans10k,stanford2d3d "${ck[@]}"
echo "== 2/2 a walk through the synthetic world, with the assistance system"
rm -rf "$OUT/walk"
"$BUILD/t4t" sim walk --out "$OUT/walk" --walks 1 --frames 60 --fps 10 --size 240x320 --seed 2026
"$BUILD/t4t" assist --source "tum:$OUT/walk/walk_000" "${model[@]}" "${size[@]}" "${ck[@]}" \
  --depth-scale 1000 --events "$OUT/events.jsonl" --view "$OUT/view.avi" --speech "wav:$OUT/speech" --haptic log | tee "$OUT/timing.txt"
echo
echo "outputs:"
echo "  masks and overlays:   $OUT/segment/"
echo "  event log:            $OUT/events.jsonl"
echo "  overlay video:        $OUT/view.avi"
echo "  speech:               $OUT/speech/"
echo "  timing summary:       $OUT/timing.txt"
