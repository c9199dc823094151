#!/usr/bin/env bash
# The input conditioning's effect (t4t/data/condition.h, docs/robustness.md), the shipped model with and
# without `--condition`:
#   1. clean mIoU on the ten close-up and eight general test splits of the README (200 images each,
#      256x256): the conditioning must leave clean scores where they are;
#   2. `t4t robust --corrupt all:3` on the first 50 close-ups of seed 11 and room views of seed 12
#      (docs/robustness.md's table), both heads.
# Usage: scripts/robust_condition.sh [BUILD_DIR] > table.md   (THREADS=2 by default; about 15 min on 2 cores)
set -euo pipefail
BUILD=${1:-build}
T4T="$BUILD/t4t"
THREADS=${THREADS:-2}
CKPT=${CHECKPOINT:-models/demo/t4t_demo.pth}
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
miou() { /usr/bin/env python3 -c 'import json,sys; print("%.2f" % (100 * json.load(sys.stdin)["mIoU"]))'; }
echo "| split | seed | mIoU | with --condition |"
echo "|---|---|---|---|"
for spec in "trans10k close-ups 11 21 31 35 41 51 61 65 71 81" "stanford2d3d room 12 22 32 42 52 62 72 82"; do
  set -- $spec
  ds=$1 what=$2
  shift 2
  for seed in "$@"; do
    "$T4T" sim dataset --format "$ds" --out "$W/d" --train 0 --val 0 --test 200 --size 256x256 --seed "$seed" >/dev/null 2>&1
    a=$("$T4T" eval --dataset "$ds" --data-root "$W/d" --split test --checkpoint "$CKPT" --threads "$THREADS" --size 256x256 --json 2>/dev/null | miou)
    b=$("$T4T" eval --dataset "$ds" --data-root "$W/d" --split test --checkpoint "$CKPT" --threads "$THREADS" --size 256x256 --condition --json 2>/dev/null | miou)
    echo "| $what | $seed | $a | $b |"
    rm -rf "$W/d"
  done
done
for spec in "trans10k 11" "stanford2d3d 12"; do
  set -- $spec
  "$T4T" sim dataset --format "$1" --out "$W/r$2" --train 0 --val 0 --test 50 --size 256x256 --seed "$2" >/dev/null 2>&1
  for c in "" --condition; do
    echo
    echo "### $1, first 50 test images of seed $2, severity 3 ${c:-(no conditioning)}"
    "$T4T" robust --dataset "$1" --data-root "$W/r$2" --split test --checkpoint "$CKPT" --corrupt all:3 --threads "$THREADS" \
      --size 256x256 $c 2>/dev/null
  done
done
