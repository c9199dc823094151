#!/usr/bin/env bash
# Soak test of the whole system (issue 38): resident memory of long runs must not grow.
#   1. `t4t assist` over MINUTES (default 30) of frames: a synthetic walk of 30 s (t4t sim walk)
#      looped (its frame list repeated with later timestamps), faster than real time: a replay of
#      its masks and depth (SOURCE=replay, the default: decision, feedback with speech WAVs, event
#      log) or its colour+depth through a dual-head model (SOURCE=model, slower): random weights
#      (pvt_tiny at SIZE), or CHECKPOINT=FILE (e.g. models/demo/t4t_demo.pth, the shipped model);
#   2. `t4t train` over ITERS (default 2000) iterations of a tiny model on a tiny generated dataset
#      (a 160 MB snapshot every 200 iterations).
# VmRSS of each process is read from /proc/PID/status every SAMPLE_S seconds. After the warm-up
# (the first WARMUP_PCT percent of the samples) the median of the last tenth of the samples must be
# within GROWTH_PCT percent (default 5) of the median of the tenth right after the warm-up.
# Prints one Markdown table row per run and exits 1 when a run grew more (or failed).
# ITERS=0 skips the training run, MINUTES=0 the assistance run.
#   scripts/soak.sh [BUILD_DIR]          e.g. MINUTES=30 ITERS=2000 scripts/soak.sh build
set -euo pipefail
BUILD=${1:-build}
T4T=$BUILD/t4t
MINUTES=${MINUTES:-30}
ITERS=${ITERS:-2000}
SAMPLE_S=${SAMPLE_S:-2}
WARMUP_PCT=${WARMUP_PCT:-10}
GROWTH_PCT=${GROWTH_PCT:-5}
SOURCE=${SOURCE:-replay}     # replay (the walk's masks, no network) or model (colour+depth, random weights)
SIZE=${SIZE:-64x64}          # model input (multiples of 32), SOURCE=model
CHECKPOINT=${CHECKPOINT:-}   # SOURCE=model: this checkpoint instead of random weights
THREADS=${THREADS:-1}
OUT=${OUT:-$(mktemp -d /tmp/t4t_soak.XXXXXX)}
[ -x "$T4T" ] || { echo "soak: $T4T not found; build first (make build, or cmake --build $BUILD --target t4t_cli)" >&2; exit 2; }
mkdir -p "$OUT"
echo "soak: outputs in $OUT" >&2

# sample PID's VmRSS (kB) every SAMPLE_S s into FILE as "UNIX_SECONDS KB" until it exits
sample_rss() {
  local pid=$1 file=$2
  : > "$file"
  while kill -0 "$pid" 2>/dev/null; do
    local kb
    kb=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
    [ -n "$kb" ] && echo "$EPOCHREALTIME $kb" >> "$file"
    sleep "$SAMPLE_S"
  done
}

# verdict on FILE: prints "samples warm_kb end_kb growth_pct peak_kb pass|FAIL"
judge() {
  python3 - "$1" "$WARMUP_PCT" "$GROWTH_PCT" <<'EOF'
import statistics, sys
rows = [tuple(map(float, l.split())) for l in open(sys.argv[1]) if l.strip()]
warm, limit = float(sys.argv[2]) / 100, float(sys.argv[3])
n = len(rows)
if n < 20:
    print(n, 0, 0, 0, 0, "FAIL(too few samples)"); sys.exit()
kb = [r[1] for r in rows]
w = int(n * warm); tenth = max(1, n // 10)
base = statistics.median(kb[w:w + tenth]); end = statistics.median(kb[-tenth:])
growth = 100 * (end - base) / base
print(n, int(base), int(end), f"{growth:+.2f}", int(max(kb)), "pass" if growth <= limit else "FAIL")
EOF
}

status=0
rows=()

# watch_run PID START RSS_FILE LABEL: samples the run until it ends, judges it, adds its table row
watch_run() {
  local pid=$1 start=$2 file=$3 label=$4 rc=0 n base end growth peak verdict
  sample_rss "$pid" "$file"
  wait "$pid" || rc=$?
  local secs=$(( $(date +%s) - start ))
  read -r n base end growth peak verdict < <(judge "$file")
  [ "$rc" -eq 0 ] || verdict="FAIL(exit $rc)"
  [ "$verdict" = pass ] || status=1
  rows+=("| $label | ${secs} s | $n | $((base / 1024)) MiB | $((end / 1024)) MiB | ${growth}% | $((peak / 1024)) MiB | $verdict |")
}

# ---- 1. t4t assist over MINUTES of frames
if [ "$MINUTES" != 0 ]; then
frames=$((MINUTES * 60 * 10))  # 10 fps
[ -d "$OUT/walk/walk_000" ] || "$T4T" sim walk --out "$OUT/walk" --walks 1 --frames 300 --fps 10 --size 120x160 --seed 2026 > /dev/null
W=$(cd "$OUT/walk/walk_000" && pwd)
L=$OUT/looped
mkdir -p "$L"
if [ "$SOURCE" = replay ]; then
  # the walk's ground-truth masks and depth as a replay (no network: the pipeline around it)
  for d in t g depth; do ln -sfn "$W/gt/$d" "$L/$d"; done
  lists=(gt/frames.txt)
  source_arg=replay:$L
  model_args=()
else
  # colour and depth through a dual-head model with random weights (the network too; slower)
  for d in rgb depth; do ln -sfn "$W/$d" "$L/$d"; done
  lists=(rgb.txt depth.txt)
  source_arg=tum:$L
  model_args=(--model pvt_tiny --classes 12,13 --random-weights --size "$SIZE" --threads "$THREADS")
  [ -n "$CHECKPOINT" ] && model_args=(--checkpoint "$CHECKPOINT" --threads "$THREADS") && SOURCE="model $(basename "$CHECKPOINT")"
  cp "$W/walk.json" "$L/"
fi
# the frame lists repeated with later timestamps: "NAME SECONDS" (replay) or "SECONDS PATH" (TUM)
python3 - "$W" "$L" "$frames" "${lists[@]}" <<'EOF'
import os, sys
src, dst, want = sys.argv[1], sys.argv[2], int(sys.argv[3])
for name in sys.argv[4:]:
    lines = [l.split() for l in open(f"{src}/{name}") if l.strip() and not l.startswith("#")]
    replay = name.endswith("frames.txt")
    times = [float(l[1] if replay else l[0]) for l in lines]
    period = (times[-1] - times[0]) + (times[-1] - times[0]) / max(1, len(lines) - 1)
    with open(f"{dst}/{os.path.basename(name)}", "w") as out:
        for k in range(want):
            l, t = lines[k % len(lines)], times[k % len(lines)] + (k // len(lines)) * period
            out.write(f"{l[0]} {t:.6f}\n" if replay else f"{t:.6f} {l[1]}\n")
EOF
start=$(date +%s)
"$T4T" assist --source "$source_arg" "${model_args[@]}" \
  --events "$OUT/assist.jsonl" --speech "wav:$OUT/speech" --tones off --haptic log --view off \
  > "$OUT/assist.txt" 2> "$OUT/assist.log" &
watch_run $! "$start" "$OUT/assist_rss.txt" "t4t assist, ${MINUTES} min of frames ($frames frames, $SOURCE)"
fi

# ---- 2. t4t train over ITERS iterations (4 images, batch 2: 2 iterations an epoch)
if [ "$ITERS" != 0 ]; then
"$T4T" sim dataset --format trans10k --out "$OUT/data" --train 4 --val 2 --test 0 --size 64x64 --seed 5 --threads 1 > /dev/null
epochs=$(( (ITERS + 1) / 2 ))
start=$(date +%s)
"$T4T" train --dataset trans10k --data-root "$OUT/data" --model pvt_tiny --size 64x64 --epochs "$epochs" --batch 2 \
  --threads "$THREADS" --no-validate --set TRAIN.SNAPSHOT_EPOCH=100 --out "$OUT/train" > "$OUT/train.txt" 2> "$OUT/train.log" &
watch_run $! "$start" "$OUT/train_rss.txt" "t4t train, $((epochs * 2)) iterations (pvt_tiny, 64x64, batch 2)"
fi

echo "| run | wall time | RSS samples | RSS after warm-up | RSS at the end | growth | peak | verdict |"
echo "|---|---|---|---|---|---|---|---|"
printf '%s\n' "${rows[@]}"
exit $status
