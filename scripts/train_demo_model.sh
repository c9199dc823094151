#!/usr/bin/env bash
# Reproduces the shipped demo model, models/demo/t4t_demo.pth (stage 70), from random weights: renders
# every stage's data (`t4t sim dataset`), links the mixes, runs every stage's `t4t train` from the
# stage it started from, and every average (`t4t convert --average`), in the order of the record
# (docs/demo_model.md; each stage's config in configs/sim/ has the same commands at its top).
#
#   scripts/train_demo_model.sh [--work DIR] [--from STAGE] [--to STAGE] [--tiny] [--dry-run] [--t4t PATH]
#
#   --work DIR     where data/ and runs/ go (default runs/recipe); the result is DIR/t4t_demo.pth
#   --from, --to   run only the stages in this range (1..70); a stage's inputs must exist
#   --tiny         a few 64x64 images per dataset and one short epoch per stage: checks the chain
#                  works, in minutes (the test does this for stage 1); its model is worth nothing
#   --dry-run      print the commands (stdout), run nothing; a step already done is marked "# done"
#   --t4t PATH     the t4t executable (default: $T4T, else build/t4t, else t4t on the PATH)
#
# Resumable: every step writes its output under a temporary name and renames it when it is complete;
# a step whose output exists is skipped. An interrupted `t4t train` (Ctrl-C writes a snapshot)
# continues from DIR/runs/demoN.tmp/snapshot_last.pth. Progress goes to stderr.
#
# Full size it takes about 32 h on 2 cores (the record's times) and about 18 GB of disk (data/ some
# 11 GB, each run about 140 MB).
# Not bitwise the shipped file: stages 1-21 trained on renders made before the generator changed
# (since stage 23 a door in a glass wall stands under a transom; the recipe renders today's scenes
# for them), with the encoder's stochastic depth at 0.1 (not bitwise reproducible) and stages 1-2 on
# one intra-op thread. From stage 24 on (--drop-path 0) a stage is bitwise reproducible from the
# same start, the same data and the same threads: DIR/runs/demo21/t4t_demo21.pth set to the shipped
# stage-21 weights (git show 6f51407:models/demo/t4t_demo.pth) and --from 24 is the closest replay.
# See "The recipe" in docs/demo_model.md.
set -euo pipefail

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
WORK=runs/recipe
FROM=1
TO=70
TINY=0
DRY=0
T4T=${T4T:-}

die() { echo "train_demo_model.sh: $*" >&2; exit 2; }
log() { echo "[recipe] $*" >&2; }

while (($#)); do
  case $1 in
    --work) WORK=${2:?--work needs a folder}; shift 2 ;;
    --from) FROM=${2:?--from needs a stage}; shift 2 ;;
    --to) TO=${2:?--to needs a stage}; shift 2 ;;
    --tiny) TINY=1; shift ;;
    --dry-run) DRY=1; shift ;;
    --t4t) T4T=${2:?--t4t needs a path}; shift 2 ;;
    -h|--help) awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit 0 ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
done
[[ $FROM =~ ^[0-9]+$ && $FROM -ge 1 && $FROM -le 70 ]] || die "--from: '$FROM' is not a stage; expected 1..70"
[[ $TO =~ ^[0-9]+$ && $TO -ge 1 && $TO -le 70 ]] || die "--to: '$TO' is not a stage; expected 1..70"
((FROM <= TO)) || die "--from $FROM is after --to $TO"
if [[ -z $T4T ]]; then
  if [[ -x $REPO/build/t4t ]]; then T4T=$REPO/build/t4t; else T4T=t4t; fi
fi
if ((!DRY)); then
  command -v "$T4T" > /dev/null || die "t4t not found at '$T4T' (build it: make, or pass --t4t PATH)"
  mkdir -p "$WORK"
fi
WORK=$( ((DRY)) && echo "$WORK" || (cd "$WORK" && pwd))
DATA=$WORK/data
RUNS=$WORK/runs
CONFIGS=$REPO/configs/sim
CONVERT_AS=(--model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only)

# ------------------------------------------------------------------ steps
# Prints the command in a dry run, runs it otherwise (its output to stderr: progress).
run() {
  if ((DRY)); then echo "$*"; else "$@" >&2; fi
}

# True (0) when the step's output exists (says so) or an earlier step of this run makes it (silently:
# stages share data); false when the step is to run now.
declare -A MADE
done_already() {
  [[ -n ${MADE[$1]:-} ]] && return 0
  MADE[$1]=1
  if [[ -e $1 ]]; then
    if ((DRY)); then echo "# done: $1"; else log "done already: $1"; fi
    return 0
  fi
  return 1
}

# Fails unless a stage's input exists (not in a dry run: earlier steps would write it).
need() {
  ((DRY)) || [[ -e $1 ]] ||
    die "stage $STAGE needs '$1', which is not there: run the stage that writes it first (a smaller --from)"
}

# render NAME FORMAT TRAIN VAL TEST SIZE SEED [more t4t sim dataset options]: DATA/NAME
render() {
  local name=$1 format=$2 train=$3 val=$4 test=$5 sz=$6 seed=$7
  shift 7
  local out=$DATA/$name extra=()
  done_already "$out" && return 0
  if ((TINY)); then  # at most 8 training, 2 validation and 2 test images, 64 pixels wide
    ((train > 8)) && train=8
    ((val > 2)) && val=2
    ((test > 2)) && test=2
    if ((${sz%x*} < ${sz#*x})); then sz=48x64; else sz=64x64; fi
  fi
  while (($#)); do
    if [[ $1 == --candidates ]] && ((TINY)); then extra+=(--candidates 16); shift 2; continue; fi
    extra+=("$1"); shift
  done
  log "stage $STAGE: render $name"
  ((DRY)) || rm -rf "$out.tmp"
  run "$T4T" sim dataset --format "$format" --out "$out.tmp" --train "$train" --val "$val" --test "$test" \
    --size "$sz" --seed "$seed" "${extra[@]}"
  run mv "$out.tmp" "$out"
}

# mix_t10k NAME SRC:SPLIT[,SPLIT...]...: DATA/NAME holds hard links to the files of those splits.
mix_t10k() {
  local name=$1 out=$DATA/$1
  shift
  done_already "$out" && return 0
  log "stage $STAGE: mix $name"
  ((DRY)) || rm -rf "$out.tmp"
  local item src splits s
  for item; do
    src=${item%%:*} splits=${item#*:}
    for s in ${splits//,/ }; do
      need "$DATA/$src/$s"
      run mkdir -p "$out.tmp/$s"
      run cp -rl "$DATA/$src/$s/." "$out.tmp/$s/"
    done
  done
  run mv "$out.tmp" "$out"
}

# mix_s2d NAME VALSRC:AREA[,AREA] SRC...: the training areas 1-4 and 6 of every SRC, the validation
# area(s) of VALSRC.
mix_s2d() {
  local name=$1 val=$2 out=$DATA/$1
  shift 2
  done_already "$out" && return 0
  log "stage $STAGE: mix $name"
  ((DRY)) || rm -rf "$out.tmp"
  local src a areas=${val#*:}
  for a in area_1 area_2 area_3 area_4 area_6; do
    run mkdir -p "$out.tmp/$a"
    for src; do
      need "$DATA/$src/$a"
      run cp -rl "$DATA/$src/$a/." "$out.tmp/$a/"
    done
  done
  for a in ${areas//,/ }; do
    need "$DATA/${val%%:*}/$a"
    run cp -rl "$DATA/${val%%:*}/$a" "$out.tmp/"
  done
  run mv "$out.tmp" "$out"
}

# mix_ranges NAME ITEM...: ITEM is SRC:validation (the whole split) or SRC:SEED:FIRST:N (training
# images FIRST..FIRST+N-1 of that seed), as stages 15 and 16 took parts of one rendering.
mix_ranges() {
  local name=$1 out=$DATA/$1
  shift
  done_already "$out" && return 0
  log "stage $STAGE: mix $name"
  ((DRY)) || rm -rf "$out.tmp"
  run mkdir -p "$out.tmp/train/images" "$out.tmp/train/masks_12" "$out.tmp/validation"
  local item src seed first n i stem
  for item; do
    IFS=: read -r src seed first n <<< "$item"
    if [[ $seed == validation ]]; then
      need "$DATA/$src/validation"
      run cp -rl "$DATA/$src/validation/." "$out.tmp/validation/"
      continue
    fi
    need "$DATA/$src/train"
    if ((DRY)); then
      printf 'for i in $(seq -f %%07g %d %d); do ln %s/train/images/sim_%s_$i.jpg %s/train/images/; ln %s/train/masks_12/sim_%s_${i}_mask.png %s/train/masks_12/; done\n' \
        "$first" $((first + n - 1)) "$DATA/$src" "$seed" "$out.tmp" "$DATA/$src" "$seed" "$out.tmp"
      continue
    fi
    for ((i = first; i < first + n; i++)); do
      printf -v stem 'sim_%s_%07d' "$seed" "$i"
      ln "$DATA/$src/train/images/$stem.jpg" "$out.tmp/train/images/"
      ln "$DATA/$src/train/masks_12/${stem}_mask.png" "$out.tmp/train/masks_12/"
    done
  done
  run mv "$out.tmp" "$out"
}

# train CONFIG T10K_DATA S2D_DATA INIT [more t4t train options]: RUNS/demoN (N = $STAGE; stage 1:
# RUNS/demo) from INIT (a name for `checkpoint`, or "" for random weights), then its float16 form
# RUNS/demoN/t4t_demoN.pth, which later stages start from.
train() {
  local config=$1 d1=$2 d2=$3 init
  checkpoint "$4"
  init=$REPLY
  shift 4
  local out=$RUNS/demo$STAGE
  ((STAGE == 1)) && out=$RUNS/demo
  if ! done_already "$out"; then
    local args=(train --config "$CONFIGS/$config" --data-root "$DATA/$d1" --data-root2 "$DATA/$d2" --out "$out.tmp")
    if [[ -n $init ]]; then need "$init"; args+=(--init "$init"); fi
    args+=("$@")
    ((TINY)) && args+=(--size 64x64 --epochs 1)
    if ((!DRY)) && [[ -f $out.tmp/snapshot_last.pth ]]; then
      log "stage $STAGE: continuing from $out.tmp/snapshot_last.pth"
      args+=(--resume "$out.tmp/snapshot_last.pth")
    else
      ((DRY)) || rm -rf "$out.tmp"
    fi
    log "stage $STAGE: train ($config)"
    run mkdir -p "$RUNS"
    run "$T4T" "${args[@]}"
    run rm -f "$out.tmp/snapshot_last.pth"  # 170 MB, only for continuing an interrupted run
    run mv "$out.tmp" "$out"
  fi
  local half=$out/t4t_demo$STAGE.pth
  done_already "$half" && return 0
  log "stage $STAGE: its float16 weights"
  run "$T4T" convert --checkpoint "$out/best.pth" --out "$half" "${CONVERT_AS[@]}"
}

# Sets REPLY to the file a checkpoint name stands for: best:N (stage N's best.pth), half:N (its float16
# form), mean:N (the average of stage N), final:1 (stage 1's final.pth); "" stays "".
checkpoint() {
  case $1 in
    best:*) REPLY=$RUNS/demo${1#best:}/best.pth ;;
    half:*) REPLY=$RUNS/demo${1#half:}/t4t_demo${1#half:}.pth ;;
    mean:*) REPLY=$RUNS/t4t_demo${1#mean:}.pth ;;
    final:1) REPLY=$RUNS/demo/final.pth ;;
    "") REPLY="" ;;
    *) die "internal: unknown checkpoint name '$1'" ;;
  esac
}

# average OUT CHECKPOINT... [--weights W]: the element-wise mean, in float16, as RUNS/OUT.
average() {
  local out=$RUNS/$1 first
  checkpoint "$2"
  first=$REPLY
  shift 2
  done_already "$out" && return 0
  local rest=() weights=()
  while (($#)); do
    if [[ $1 == --weights ]]; then weights=(--weights "$2"); shift 2; continue; fi
    checkpoint "$1"
    rest+=("$REPLY"); shift
  done
  need "$first"
  for c in "${rest[@]}"; do need "$c"; done
  log "stage $STAGE: average"
  run "$T4T" convert --checkpoint "$first" --average "${rest[@]}" "${weights[@]}" --out "$out" "${CONVERT_AS[@]}"
}


# ------------------------------------------------------------------ the stages
# Data at 128x128 (stages 1-13): the first stage's close-ups and general views (data_s2d alone: its
# general validation views, areas 5a/5b, which stages 5-13 keep)
data_s2d() { render s2d stanford2d3d 4000 100 200 128x128 12; }
data_1() {
  render t10k trans10k 4000 100 200 128x128 11
  data_s2d
}
stage_1() {
  data_1
  train pvtv2_b1_dual_sim.yaml t10k s2d ""
}
stage_2() {
  data_1
  render t10k_room trans10k 2000 100 200 96x128 13 --room-views 1
  mix_t10k t10k_mix t10k:train,validation,test t10k_room:train,validation,test
  train pvtv2_b1_dual_sim_stage2.yaml t10k_mix s2d final:1
}
stage_3() {
  data_1
  render t10k_room trans10k 2000 100 200 96x128 13 --room-views 1
  render t10k_room2 trans10k 3000 100 200 96x128 17 --room-views 1
  mix_t10k t10k_mix3 t10k:train,validation t10k_room:train,validation t10k_room2:train,validation
  train pvtv2_b1_dual_sim_stage3.yaml t10k_mix3 s2d best:2
}
data_4() {
  data_1
  render t10k_room trans10k 2000 100 200 96x128 13 --room-views 1
  render t10k_room2 trans10k 3000 100 200 96x128 17 --room-views 1
  render t10k_room3 trans10k 3000 100 200 96x128 19 --room-views 1
}
stage_4() {
  data_4
  mix_t10k t10k_mix4 t10k:train,validation t10k_room:train,validation t10k_room2:train,validation \
    t10k_room3:train,validation
  train pvtv2_b1_dual_sim_stage4.yaml t10k_mix4 s2d best:3
}
stage_5() {
  data_4
  render t10k_c5 trans10k 16000 100 200 128x128 21
  render t10k_room5 trans10k 4000 100 200 96x128 23 --room-views 1
  render s2d5 stanford2d3d 8000 100 200 128x128 22
  mix_t10k t10k_mix5 t10k:train,validation t10k_room:train,validation t10k_room2:train,validation \
    t10k_room3:train,validation t10k_c5:train,validation t10k_room5:train,validation
  mix_s2d s2d_mix5 s2d:area_5a,area_5b s2d s2d5
  train pvtv2_b1_dual_sim_stage5.yaml t10k_mix5 s2d_mix5 best:4
}
# (stage 6, a short try at 1e-4, was not kept; stage 7 starts from stage 5)
stage_7() {
  data_s2d
  render t10k_c6 trans10k 9000 100 200 128x128 25
  render t10k_room6 trans10k 5000 100 200 96x128 27 --room-views 1
  render t10k_c7 trans10k 26000 100 200 128x128 31
  render t10k_room7 trans10k 8000 100 200 96x128 33 --room-views 1
  render s2d6 stanford2d3d 4000 100 200 128x128 26
  render s2d7 stanford2d3d 12000 100 200 128x128 32
  render s2d7b stanford2d3d 16000 100 200 128x128 34
  mix_t10k t10k_mix7 t10k_c6:train,validation t10k_room6:train,validation t10k_c7:train,validation \
    t10k_room7:train,validation
  mix_s2d s2d_mix7 s2d:area_5a,area_5b s2d6 s2d7 s2d7b
  train pvtv2_b1_dual_sim_stage7.yaml t10k_mix7 s2d_mix7 best:5
}
# From stage 8 on every stage starts from the float16 weights of the one before (as they shipped);
# the general validation views are the first stage's data/s2d areas 5a/5b (the configs render them
# again with --train 0: the same images, as a split's scene indices do not depend on the others')
stage_8() {
  data_s2d
  render t10k_c8 trans10k 44000 100 200 128x128 41
  render t10k_c7b trans10k 10000 100 200 128x128 35
  render t10k_room8 trans10k 4000 100 200 96x128 43 --room-views 1
  render t10k_room7b trans10k 6000 100 200 96x128 37 --room-views 1
  render s2d8 stanford2d3d 16000 100 200 128x128 42
  mix_t10k t10k_mix8 t10k_c8:train,validation t10k_room8:train,validation t10k_c7b:train,validation \
    t10k_room7b:train,validation
  mix_s2d s2d_mix8 s2d:area_5a,area_5b s2d8
  train pvtv2_b1_dual_sim_stage8.yaml t10k_mix8 s2d_mix8 half:7
}
stage_9() {
  data_s2d
  render t10k_c9 trans10k 54000 100 200 128x128 51
  render t10k_room9 trans10k 10000 100 200 96x128 53 --room-views 1
  render s2d9 stanford2d3d 16000 100 200 128x128 52
  mix_t10k t10k_mix9 t10k_c9:train,validation t10k_room9:train,validation
  mix_s2d s2d_mix9 s2d:area_5a,area_5b s2d9
  train pvtv2_b1_dual_sim_stage9.yaml t10k_mix9 s2d_mix9 half:8
}
stage_10() {
  data_s2d
  render t10k_c10 trans10k 54000 100 200 128x128 61
  render t10k_c10b trans10k 16000 100 200 128x128 65
  render t10k_room10 trans10k 10000 100 200 96x128 63 --room-views 1
  render s2d10 stanford2d3d 16000 100 200 128x128 62
  mix_t10k t10k_mix10 t10k_c10:train,validation t10k_room10:train,validation t10k_c10b:train
  mix_s2d s2d_mix10 s2d:area_5a,area_5b s2d10
  train pvtv2_b1_dual_sim_stage10.yaml t10k_mix10 s2d_mix10 half:9
}
data_11() {
  data_s2d
  render t10k_c11 trans10k 56000 100 200 128x128 71
  render t10k_room11 trans10k 8000 100 200 96x128 73 --room-views 1
  render s2d11 stanford2d3d 16000 100 200 128x128 72
  mix_t10k t10k_mix11 t10k_c11:train,validation t10k_room11:train,validation
  mix_s2d s2d_mix11 s2d:area_5a,area_5b s2d11
}
stage_11() { data_11; train pvtv2_b1_dual_sim_stage11.yaml t10k_mix11 s2d_mix11 half:10; }
# stages 12 and 13: second and third passes over stage 11's images (other orders, lower rates)
stage_12() { data_11; train pvtv2_b1_dual_sim_stage12.yaml t10k_mix11 s2d_mix11 half:11; }
stage_13() { data_11; train pvtv2_b1_dual_sim_stage13.yaml t10k_mix11 s2d_mix11 half:12; }
# (stage 14, one more 128x128 pass, was a try) 192x192: stages 15 and 16 split one rendering
data_15() {
  render t10k_c15 trans10k 14000 100 200 192x192 91
  render t10k_room15 trans10k 2000 100 200 144x192 93 --room-views 1
  render s2d15 stanford2d3d 4000 100 200 192x192 92
  render s2d15b stanford2d3d 0 100 200 192x192 12
  mix_s2d s2d_mix15 s2d15b:area_5a,area_5b s2d15
}
# the first 8000 close-ups and 1000 room views for stage 15, the rest for stage 16 (--tiny: 4 and 4)
C15=8000 C16=6000 R15=1000 R16=1000
((TINY)) && C15=4 C16=4 R15=4 R16=4
stage_15() {
  data_15
  mix_ranges t10k_mix15 t10k_c15:validation t10k_room15:validation "t10k_c15:91:0:$C15" "t10k_room15:93:0:$R15"
  train pvtv2_b1_dual_sim_stage15.yaml t10k_mix15 s2d_mix15 half:13
}
stage_16() {
  data_15
  mix_ranges t10k_mix16 t10k_c15:validation t10k_room15:validation "t10k_c15:91:$C15:$C16" "t10k_room15:93:$R15:$R16"
  train pvtv2_b1_dual_sim_stage16.yaml t10k_mix16 s2d_mix15 half:15
}
# (stage 17, a further 192x192 pass, was a try) 256x256 from stage 18 on
data_18() {
  render s2d18 stanford2d3d 3000 100 0 256x256 102
  render s2d18b stanford2d3d 0 100 0 256x256 12
  mix_s2d s2d_mix18 s2d18b:area_5a s2d18
}
# one_pass MIX CLOSEUPS CSEED ROOMS RSEED: the close-ups and room views of a 256x256 stage and their mix
one_pass() {
  render "t10k_c$1" trans10k "$2" 100 0 256x256 "$3"
  render "t10k_room$1" trans10k "$4" 50 0 192x256 "$5" --room-views 1
  mix_t10k "t10k_mix$1" "t10k_c$1:train,validation" "t10k_room$1:train,validation"
}
stage_18() {
  data_18
  one_pass 18 7000 101 1000 103
  train pvtv2_b1_dual_sim_stage18.yaml t10k_mix18 s2d_mix18 half:16
}
stage_19() {
  data_18
  one_pass 19 8000 111 1000 113
  train pvtv2_b1_dual_sim_stage19.yaml t10k_mix19 s2d_mix18 half:18
}
# (stage 20, the Lovász loss, was a try) stage 21's data is named 20 in its config
stage_21() {
  data_18
  one_pass 20 8000 121 2000 123
  train pvtv2_b1_dual_sim_stage21.yaml t10k_mix20 s2d_mix18 half:19
}
# (stages 22 and 23 were tries) From stage 24 on: no stochastic depth, and stage 24's mix of 5000
# close-ups (seed X1), 1250 room views (X3) and 2500 general views (X2) per stage, each of new seeds
# mix24 N SEED [t4t sim dataset options for the close-ups]: stage N's data with seeds SEED1..SEED3
mix24() {
  local n=$1 seed=$2
  shift 2
  render s2d24b stanford2d3d 0 100 0 256x256 12
  render "t10k_c$n" trans10k 5000 100 0 256x256 "${seed}1" "$@"
  render "t10k_room$n" trans10k 1250 50 0 192x256 "${seed}3" --room-views 1
  render "s2d$n" stanford2d3d 2500 100 0 256x256 "${seed}2"
  mix_t10k "t10k_mix$n" "t10k_c$n:train,validation" "t10k_room$n:train,validation"
  mix_s2d "s2d_mix$n" s2d24b:area_5a "s2d$n"
}
# chain N SEED INIT [...]: stage N, one pass over mix24 N SEED, from INIT
chain() {
  local n=$1 seed=$2 init=$3
  shift 3
  mix24 "$n" "$seed" "$@"
  train "pvtv2_b1_dual_sim_stage$n.yaml" "t10k_mix$n" "s2d_mix$n" "$init" --drop-path 0
}
stage_24() { chain 24 15 half:21; }
stage_25() {  # a second pass over stage 24's images
  mix24 24 15
  train pvtv2_b1_dual_sim_stage25.yaml t10k_mix24 s2d_mix24 half:24 --drop-path 0
}
stage_26() { chain 26 16 half:25; }
stage_27() { average t4t_demo27.pth best:24 best:25 best:26; }
# (stage 28 was a try whose weights were lost; stage 29 starts from stage 27)
stage_29() { chain 29 18 mean:27; }
stage_30() { chain 30 19 half:29; }
stage_31() { chain 31 21 half:30; }
# stages 32, 36, 40 and 44 were shipped in their time; no later stage starts from them
stage_32() { average t4t_demo32.pth mean:27 mean:27 mean:27 best:29 best:30 best:31; }
stage_33() { chain 33 22 half:31; }
stage_34() { chain 34 23 half:33; }
stage_35() { chain 35 24 half:34; }
stage_36() { average t4t_demo36.pth mean:32 mean:32 mean:32 mean:32 mean:32 mean:32 best:33 best:34 best:35; }
stage_37() { chain 37 25 half:35; }
stage_38() { chain 38 26 half:37; }
stage_39() { chain 39 27 half:38; }
stage_40() { average t4t_demo40.pth best:35 best:37 best:38 best:39; }
stage_41() { chain 41 29 half:39; }
stage_42() { chain 42 30 half:41; }
stage_43() { chain 43 31 half:42; }
stage_44() { average t4t_demo44.pth best:38 best:39 best:41 best:42 best:43; }
stage_45() { chain 45 32 half:43; }
stage_46() { chain 46 33 half:45; }
stage_47() { chain 47 34 half:46; }
# stage 48's close-ups: every scene with eyeglasses, a cup or a shelf among 10000 first
stage_48() { chain 48 35 half:47 --prefer eyeglass,cup,shelf --candidates 10000; }
stage_49() { chain 49 36 half:48; }
stage_50() { chain 50 37 half:49; }
stage_51() {
  average t4t_demo51.pth best:38 best:39 best:41 best:42 best:43 best:45 \
    best:46 best:47 best:48 best:49 best:50
}
# a second chain from stage 51: 52, then 56-59 (stages 53-55 were tries)
stage_52() { chain 52 38 mean:51; }
stage_56() { chain 56 42 half:52; }
stage_57() { chain 57 43 half:56; }
stage_58() { chain 58 44 half:57; }
stage_59() { chain 59 45 half:58; }
stage_60() { average t4t_demo60.pth mean:51 half:57 half:58 half:59; }
# a third chain from stage 60
stage_61() { chain 61 46 mean:60; }
stage_62() { chain 62 47 half:61; }
stage_63() { chain 63 48 half:62; }
stage_64() { chain 64 49 half:63; }
# stage 65, shipped until stage 70: stage 60 counted twice, stages 61-64 once each
stage_65() { average t4t_demo65.pth mean:60 half:61 half:62 half:63 half:64 --weights 2,1,1,1,1; }
# (stages 66-68 were tries for issue 42, which lost glass warnings on the walks: docs/robustness.md)
# stage 69: stage 65 continued with the corruption augmentation and corridor walk views
stage_69() {
  render t10k_c69 trans10k 2000 50 0 256x256 591
  render t10k_w69 trans10k 1000 0 0 256x256 596 --appearance wide
  render t10k_rw69 trans10k 1200 0 0 192x256 593 --room-views 0.35 --walk-views 0.5
  render s2d69 stanford2d3d 1500 50 0 256x256 592
  render s2d_walk69 stanford2d3d 700 0 0 192x256 594 --walk-views 1
  mix_t10k t10k_mix69 t10k_c69:train,validation t10k_w69:train t10k_rw69:train
  mix_s2d s2d_mix69 s2d69:area_5a s2d69 s2d_walk69
  train pvtv2_b1_dual_sim_stage69.yaml t10k_mix69 s2d_mix69 mean:65 --drop-path 0
}
# the shipped weights: stage 65 and stage 69, half each; then WORK/t4t_demo.pth
stage_70() {
  average t4t_demo70.pth mean:65 best:69
  local out=$WORK/t4t_demo.pth
  if ! done_already "$out"; then
    run cp "$RUNS/t4t_demo70.pth" "$out.tmp"
    run mv "$out.tmp" "$out"
  fi
  if ((!DRY)); then
    local ours shipped
    ours=$(md5sum < "$out" | cut -d' ' -f1)
    shipped=$(md5sum < "$REPO/models/demo/t4t_demo.pth" | cut -d' ' -f1)
    if [[ $ours == "$shipped" ]]; then
      log "$out: md5 $ours, the same bytes as the shipped models/demo/t4t_demo.pth"
    else
      log "$out: md5 $ours; the shipped models/demo/t4t_demo.pth: $shipped (expected to differ:" \
        "stages 1-21 cannot be replayed bitwise, see the top of this script)"
    fi
  fi
}

STAGES=(1 2 3 4 5 7 8 9 10 11 12 13 15 16 18 19 21 24 25 26 27 29 30 31 32 33 34 35 36 37 38 39 40 41 42
  43 44 45 46 47 48 49 50 51 52 56 57 58 59 60 61 62 63 64 65 69 70)
AVERAGES=" 27 32 36 40 44 51 60 65 70 "

# The per-stage functions refer to the stage being run as $STAGE.
TINY_NOTE=""
((TINY)) && TINY_NOTE=", tiny"
for STAGE in "${STAGES[@]}"; do
  ((STAGE >= FROM && STAGE <= TO)) || continue
  if [[ $AVERAGES == *" $STAGE "* ]]; then kind=average; else kind=train; fi
  ((DRY)) && echo "# stage $STAGE ($kind)"
  log "stage $STAGE ($kind)${TINY_NOTE}"
  "stage_$STAGE"
done
log "stages $FROM-$TO done; outputs in $WORK"
