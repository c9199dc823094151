#!/usr/bin/env bash
# Issue 42's walk-level check: the shipped model on the same held-out walks, rendered clean and
# through the camera model (t4t/sim/camera.h: noise that grows in the dark, auto-exposure lag,
# motion blur from the walker's speed, MJPEG), agreement over spoken cycles and glass recall of each.
# Usage: scripts/sim_bench_camera.sh [BUILD_DIR]   (env: WALKS=40 FRAMES=80 SEED=7001 MODEL_THREADS=0
#        CHECKPOINT=models/demo/t4t_demo.pth CONDITION=0 WORK=runs/sim_bench_camera_SEED_WALKSxFRAMES[_condition])
#        CONDITION=1: the input conditioning before the model (t4t sim-bench --condition, as t4t assist runs)
# Prints a Markdown table on stdout; each JSON stays in WORK/.
set -euo pipefail
BUILD=${1:-build}
WALKS=${WALKS:-40}
FRAMES=${FRAMES:-80}
SEED=${SEED:-7001}
MODEL_THREADS=${MODEL_THREADS:-0}
CHECKPOINT=${CHECKPOINT:-models/demo/t4t_demo.pth}
CONDITION=${CONDITION:-0}
SUFFIX=""
[ "$CONDITION" = 1 ] && SUFFIX=_condition
WORK=${WORK:-runs/sim_bench_camera_${SEED}_${WALKS}x${FRAMES}${SUFFIX}}
mkdir -p "$WORK"
for mode in clean camera; do
  if [ ! -s "$WORK/$mode.json" ]; then
    echo "== $mode" >&2
    extra=()
    [ "$mode" = camera ] && extra=(--camera)
    [ "$CONDITION" = 1 ] && extra+=(--condition)
    "$BUILD/t4t" sim-bench --walks "$WALKS" --frames "$FRAMES" --seed "$SEED" --out "$WORK/walks_$mode" --reuse-walks \
      --json --checkpoint "$CHECKPOINT" --model-threads "$MODEL_THREADS" "${extra[@]}" > "$WORK/$mode.json.tmp"
    mv "$WORK/$mode.json.tmp" "$WORK/$mode.json"
  fi
done
/usr/bin/env python3 - "$WORK" "$SEED" "$WALKS" "$FRAMES" <<'PY'
import json, sys
work, seed, walks, frames = sys.argv[1:5]
def rate(r):
    lo, hi = r["ci95"]
    return f'{100*r["rate"]:.1f}% [{100*lo:.1f}, {100*hi:.1f}] ({r["n"]})' if r["n"] else "- (0)"
print(f"{walks} walks x {frames} frames, seed {seed}; rate [Wilson 95%] (n)\n")
print("| walks rendered | agreement, spoken cycles | glass recall (before 1 m) | false glass / min |")
print("|---|---|---|---|")
res = {}
for mode in ("clean", "camera"):
    j = json.load(open(f"{work}/{mode}.json")); o, g = j["overall"], j["glass"]
    res[mode] = o["agreement_spoken"]["rate"]
    print(f'| {mode} | {rate(o["agreement_spoken"])} | {rate(g["recall_rate"])} | {g["false_warnings_per_minute"]:.2f} |')
print(f'\nagreement, camera minus clean: {100*(res["camera"]-res["clean"]):+.1f} points')
PY
