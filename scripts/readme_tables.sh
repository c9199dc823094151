#!/usr/bin/env bash
# Regenerates the figures of the README's "Results beside the paper", section by section, into
# OUT/ (default runs/readme): one Markdown file per section. Usage:
#   scripts/readme_tables.sh [BUILD_DIR] [SECTION ...]
# Sections: complexity exactness demo robust simbench faults speed onnx dtypes timing voice fuzz soak
# (default: all; simbench, robust, speed, voice, fuzz and soak take from minutes to an hour here).
set -euo pipefail
BUILD=${1:-build}
shift || true
SECTIONS=("$@")
[ ${#SECTIONS[@]} -eq 0 ] && SECTIONS=(complexity exactness demo robust simbench faults speed onnx dtypes timing voice fuzz soak)
OUT=${OUT:-runs/readme}
T4T="$BUILD/t4t"
REF=../shared/fixtures/reference
mkdir -p "$OUT"
section() { echo "== $1 -> $OUT/$1.md" >&2; }
for s in "${SECTIONS[@]}"; do
  section "$s"
  case "$s" in
    complexity)
      for mc in pvt_tiny:12 pvt_small:12 pvt_medium:12 pvt_tiny:12,13 pvtv2_b1:19; do
        "$T4T" info --model "${mc%%:*}" --classes "${mc#*:}" --size 512x512 --json
      done > "$OUT/complexity.md" ;;
    exactness)
      { "$T4T" check --checkpoint "$REF/pvt_tiny_dual_e64_c12_c13.pth" --io "$REF/pvt_tiny_dual_io_224x224.pth"
        "$T4T" check --checkpoint "$REF/pvtv2_b1_single_e64_c19.pth" --io "$REF/pvtv2_b1_single_io_256x256.pth"
      } > "$OUT/exactness.md" ;;
    demo)  # the shipped model's published splits (200 images each, its own input size)
      W=$(mktemp -d)
      for seed in 11 21 31 35 41 51 61 65 71 81; do
        "$T4T" sim dataset --format trans10k --out "$W/t$seed" --train 0 --val 0 --test 200 --size 256x256 --seed $seed
        echo "close-ups seed $seed: $("$T4T" eval --dataset trans10k --data-root "$W/t$seed" --split test --checkpoint models/demo/t4t_demo.pth --json | \
          /usr/bin/env python3 -c 'import json,sys; print(round(100*json.load(sys.stdin)["mIoU"],2))')"
        rm -rf "$W/t$seed"
      done > "$OUT/demo.md"
      for seed in 12 22 32 42 52 62 72 82; do
        "$T4T" sim dataset --format stanford2d3d --out "$W/g$seed" --train 0 --val 0 --test 200 --size 256x256 --seed $seed
        echo "general seed $seed: $("$T4T" eval --dataset stanford2d3d --data-root "$W/g$seed" --split test --checkpoint models/demo/t4t_demo.pth --json | \
          /usr/bin/env python3 -c 'import json,sys; print(round(100*json.load(sys.stdin)["mIoU"],2))')"
        rm -rf "$W/g$seed"
      done >> "$OUT/demo.md"
      rm -rf "$W" ;;
    robust) "$T4T" robust --help > /dev/null && echo "see docs/robustness.md for the command" > "$OUT/robust.md" ;;
    simbench) scripts/sim_bench_table.sh "$BUILD" > "$OUT/simbench.md" ;;
    faults)
      "$T4T" sim-bench --ground-truth --walks 10 --frames 150 --size 120x160 --seed 1 \
        --faults stall:1-2.5,nodepth:3.5-5.5,gone:6.5-8.5,black:9.5-10.5,slow:11-12:900,drop:12.5-14 > "$OUT/faults.md" ;;
    speed) scripts/bench_vs_eager.sh "$BUILD" 40 > "$OUT/speed.md" ;;
    onnx) [ -x scripts/bench_vs_onnxruntime.sh ] && scripts/bench_vs_onnxruntime.sh "$BUILD" > "$OUT/onnx.md" ;;
    dtypes) scripts/bench_dtypes.sh "$BUILD" 40 > "$OUT/dtypes.md" ;;
    timing) OUT_DEMO="$OUT/demo_run" ; OUT="$OUT_DEMO" scripts/demo.sh "$BUILD" > "$OUT/timing.md" ;;
    voice) ORDER_SEED=1 BABBLE_SEED=1 FALSE_SET=2 scripts/voice_accuracy.sh "$T4T" 60 > "$OUT/voice.md"  # the README's draw
      ORDER_SEED=1 BABBLE_SEED=1 FALSE_SET=2 ENROLL=1 scripts/voice_accuracy.sh "$T4T" 60 > "$OUT/voice_enrolled.md"
      PTT=1 ORDER_SEED=1 BABBLE_SEED=1 scripts/voice_accuracy.sh "$T4T" 60 > "$OUT/voice_ptt.md" ;;
    fuzz) make fuzz FUZZ_SECONDS=600 > "$OUT/fuzz.md" 2>&1 ;;
    soak) [ -x scripts/soak.sh ] && scripts/soak.sh "$BUILD" > "$OUT/soak.md" ;;
    *) echo "unknown section '$s' (expected: complexity exactness demo robust simbench faults speed onnx dtypes timing voice fuzz soak)" >&2; exit 2 ;;
  esac
done
