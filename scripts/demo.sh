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
# The shipped demo model (models/demo: float16 weights, its encoder and input size beside them) unless
# CHECKPOINT (with MODEL and SIZE) names another one.
if [ -z "$CHECKPOINT" ] && [ -f models/demo/t4t_demo.pth ]; then
  CHECKPOINT=models/demo/t4t_demo.pth
  MODEL=${MODEL:-$(cat models/demo/model.txt)}
  SIZE=${SIZE:-$(cat models/demo/size.txt)}
fi
MODEL=${MODEL:-pvt_tiny}
SIZE=${SIZE:-512x512}
ck=()
if [ -n "$CHECKPOINT" ]; then
  ck=(--checkpoint "$CHECKPOINT")
  echo "model: $MODEL at $SIZE from $CHECKPOINT"
else
  echo "NOTE: no checkpoint: the weights are RANDOM, so the masks and messages show the pipeline at"
  echo "      work, not real segmentation. Give CHECKPOINT=path.pth (and MODEL, SIZE) to use your own."
fi
mkdir -p "$OUT"
echo "== 1/2 segmenting assets/samples"
"$BUILD/t4t" segment --model "$MODEL" --classes 12,13 --size "$SIZE" --input assets/samples --out "$OUT/segment" \
  --palette trans10k,stanford2d3d "${ck[@]}"
echo "== 2/2 a walk through the synthetic world, with the assistance system"
rm -rf "$OUT/walk"
"$BUILD/t4t" sim walk --out "$OUT/walk" --walks 1 --frames 60 --fps 10 --size 240x320 --seed 2026
"$BUILD/t4t" assist --source "tum:$OUT/walk/walk_000" --model "$MODEL" --classes 12,13 --size "$SIZE" "${ck[@]}" \
  --depth-scale 1000 --events "$OUT/events.jsonl" --view "$OUT/view.avi" --speech "wav:$OUT/speech" --haptic log | tee "$OUT/timing.txt"
echo
echo "outputs:"
echo "  masks and overlays:   $OUT/segment/"
echo "  event log:            $OUT/events.jsonl"
echo "  overlay video:        $OUT/view.avi"
echo "  speech:               $OUT/speech/"
echo "  timing summary:       $OUT/timing.txt"
