#!/usr/bin/env bash
# The README's sim-bench table: every row on the same walks and settings. The walks are rendered
# once into WORK and each mode scores them (--reuse-walks). The seed is the held-out one
# (include/t4t/sim/seeds.h: seed 0 tuned the decision rules, seed 1 checked them; 7001 made no choice).
# Usage: scripts/sim_bench_table.sh [BUILD_DIR]    (env: WALKS=160 FRAMES=80 SEED=7001 WORK=runs/sim_bench
#        MODEL_THREADS=0: the model's threads, 0 one per core; on a machine busy with other work, 1)
# Prints the Markdown table on stdout; each mode's JSON stays in WORK/MODE.json.
set -euo pipefail
BUILD=${1:-build}
WALKS=${WALKS:-160}
FRAMES=${FRAMES:-80}
SEED=${SEED:-7001}
WORK=${WORK:-runs/sim_bench_${SEED}_${WALKS}x${FRAMES}}
CHECKPOINT=${CHECKPOINT:-models/demo/t4t_demo.pth}
T4T="$BUILD/t4t"
mkdir -p "$WORK"
MODEL_THREADS=${MODEL_THREADS:-0}
common=(--walks "$WALKS" --frames "$FRAMES" --seed "$SEED" --out "$WORK/walks" --reuse-walks --json)
run() {  # NAME ARGS...: one mode, its JSON kept
  local name=$1; shift
  if [ ! -s "$WORK/$name.json" ]; then
    echo "== $name" >&2
    "$T4T" sim-bench "${common[@]}" "$@" > "$WORK/$name.json.tmp"
    mv "$WORK/$name.json.tmp" "$WORK/$name.json"
  fi
}
run ground_truth --ground-truth
run oracle_masks --oracle-masks
run model --checkpoint "$CHECKPOINT" --model-threads "$MODEL_THREADS"
run random --model pvt_tiny --classes 12,13 --random-weights --model-size 256x256 --model-threads "$MODEL_THREADS"
/usr/bin/env python3 - "$WORK" "$SEED" "$WALKS" "$FRAMES" <<'PY'
import json, sys
work, seed, walks, frames = sys.argv[1:5]
rows = [("ground truth replayed (sanity)", "ground_truth"), ("exact masks + sensor depth", "oracle_masks"),
        ("**shipped demo model**", "model"), ("random weights (pvt_tiny)", "random")]
def rate(r):
    if not r["n"]:
        return "- (n=0)"
    lo, hi = r["ci95"]
    return f'{100*r["rate"]:.1f}% [{100*lo:.1f}, {100*hi:.1f}] (n={r["n"]})'
print(f"{walks} walks x {frames} frames (10 fps, 240x320), seed {seed}; rate [Wilson 95%] (n)\n")
print("| mode | agreement, spoken cycles | precision | recall | glass recall (before 1 m) | named its class | "
      "false glass warnings / min | agreement incl. silent cycles |")
print("|---|---|---|---|---|---|---|---|")
for label, name in rows:
    j = json.load(open(f"{work}/{name}.json"))
    o, g = j["overall"], j["glass"]
    print(f'| {label} | {rate(o["agreement_spoken"])} | {rate(o["precision"])} | {rate(o["recall"])} | '
          f'{rate(g["recall_rate"])} | {rate(g["named_rate"])} | {g["false_warnings_per_minute"]:.2f} | '
          f'{100*o["agreement"]:.1f}% |')
j = json.load(open(f"{work}/model.json"))
print("\nshipped model per function (agreement over spoken cycles; precision; recall):\n")
for f in j["functions"]:
    print(f'- {f["function"]}: {rate(f["agreement_spoken"])}; {rate(f["precision"])}; {rate(f["recall"])}')
PY
