#!/usr/bin/env bash
# make demo: the main job on the bundled default. Segments the bundled sample images with both
# heads of the dual-head model and writes masks and overlays.
set -euo pipefail
BUILD=${1:-build}
MODEL=${MODEL:-pvt_tiny}
CLASSES=${CLASSES:-12,13}
SIZE=${SIZE:-512x512}
OUT=${OUT:-out/demo}
CHECKPOINT=${CHECKPOINT:-}
if [ -z "$CHECKPOINT" ] && [ -f models/demo/t4t_demo.pth ] && [ "$MODEL" = pvt_tiny ]; then
  CHECKPOINT=models/demo/t4t_demo.pth
fi
args=(segment --model "$MODEL" --classes "$CLASSES" --size "$SIZE" --input assets/samples --out "$OUT" --palette trans10k,stanford2d3d)
if [ -n "$CHECKPOINT" ]; then
  args+=(--checkpoint "$CHECKPOINT")
else
  echo "NOTE: no trained model ships yet: the weights are RANDOM, so the masks show the pipeline, not real segmentation."
fi
"$BUILD/t4t" "${args[@]}"
echo "masks and overlays: $OUT/"
