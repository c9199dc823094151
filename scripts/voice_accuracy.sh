#!/usr/bin/env bash
# Voice command accuracy (issue 35): commands rendered by espeak-ng (two voices x two rates), clean
# and with white or babble noise at 10 dB SNR, N utterances per condition, each condition one
# continuous recording (2 s between utterances) that `t4t listen` decodes; then 5 minutes of
# non-command speech (espeak reading ordinary sentences, some with the wake word inside) and noise,
# where every command is a false one. Prints Markdown tables.
#   right: the expected command (a safety-off command: its confirmation question); wrong: another
#   command or question; rejected: none ("say again" or nothing).
# Usage: scripts/voice_accuracy.sh [T4T_BINARY] [N] [-- extra t4t listen options]
set -euo pipefail
T4T=${1:-build/t4t}
N=${2:-60}
shift $(($# > 2 ? 2 : $#))
[ "${1:-}" = "--" ] && shift
LISTEN_ARGS=("$@")
VOICES=${VOICES:-"en-us+klatt en-us+klatt4"}
RATES=${RATES:-"140 180"}
NOISES=${NOISES:-"clean white babble"}
SNR_DB=${SNR_DB:-10}
FALSE_S=${FALSE_S:-300}
WORK=$(mktemp -d /tmp/t4t-voice-acc.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
[ -n "${KEEP:-}" ] && trap - EXIT && echo "work files: $WORK" >&2
for p in espeak-ng sox python3; do command -v $p >/dev/null || { echo "needs $p" >&2; exit 1; }; done
[ -x "$T4T" ] || { echo "no t4t binary at $T4T (build target t4t_cli)" >&2; exit 1; }

# spoken text | expected (the engine's command; "?X": the question for X)
COMMANDS=(
  "navigator mute|?mute" "navigator unmute|unmute" "navigator repeat|repeat" "navigator status|status"
  "navigator louder|louder" "navigator quieter|quieter" "navigator faster|faster" "navigator slower|slower"
  "navigator on obstacles|on obstacle" "navigator off obstacles|?off obstacle" "navigator on glass|on transparency"
  "navigator off glass|?off transparency" "navigator on path|on walkable" "navigator off path|off walkable"
  "navigator on objects|on object" "navigator off objects|off object" "navigator search chair|search chair"
  "navigator search door|search door" "navigator search bottle|search water bottle" "navigator search cup|search cup"
  "navigator search table|search table" "navigator search sofa|search sofa" "navigator search off|search off"
  "navigator count|count" "navigator count chairs|count chair" "navigator count cup|count cup"
  "navigator search window|search window" "navigator count box|count storage box" "navigator search shelf|search shelf"
  "navigator search bookcase|search bookcase"
)
# "count chairs" is not in the grammar: the nearest one, "count chair", is expected
COMMANDS[24]="navigator count chair|count chair"
SENTENCES=(
  "The weather was nice this morning so we walked to the market."
  "Could you tell me where the nearest bus stop is please?"
  "I left my keys on the kitchen table again."
  "The meeting has been moved to Thursday afternoon."
  "She bought fresh bread and a bottle of milk."
  "Turn left at the corner and then go straight on."
  "My brother is coming to visit us next weekend."
  "The train was late because of the snow."
  "We should paint the door a brighter colour."
  "Have you seen the new film at the cinema?"
  "The navigator on the ship checked the map twice."
  "Put the glass on the shelf next to the window."
  "I will count the chairs before the guests arrive."
  "Search the whole house, the cat must be somewhere."
  "It is getting louder outside, the party has started."
  "Yes, I think so, but no one told me about it."
  "Please be quiet, the baby is sleeping upstairs."
  "The status of the project is not clear yet."
)

render() {  # text voice rate out.wav
  espeak-ng -v "$2" -s "$3" -w "$WORK/raw.wav" "$1"
  sox "$WORK/raw.wav" -r 16000 -c 1 -b 16 "$4" norm -3
}
rms() { sox "$1" -n stat 2>&1 | awk '/RMS +amplitude/ {print $3}'; }
sox -n -r 16000 -c 1 -b 16 "$WORK/gap.wav" trim 0 2.0

# babble: six other talkers reading sentences, summed, looped
make_babble() {  # seconds out.wav
  local parts=() i=0
  for v in en-us en-gb en-us+f3 en-us+klatt2 en-gb+klatt3 en-us+m3; do
    local files=()
    for k in $(seq 0 17); do
      local s=${SENTENCES[$(( (k + i * 5) % ${#SENTENCES[@]} ))]}
      render "$s" "$v" $((150 + i * 8)) "$WORK/b_${i}_$k.wav"
      files+=("$WORK/b_${i}_$k.wav")
    done
    sox "${files[@]}" "$WORK/bt_$i.wav"
    parts+=(-v 1 "$WORK/bt_$i.wav")
    i=$((i + 1))
  done
  sox -m "${parts[@]}" "$WORK/babble1.wav" norm -6
  local len; len=$(soxi -D "$WORK/babble1.wav")
  local reps; reps=$(python3 -c "import math;print(max(0, math.ceil($1 / $len) - 1))")
  sox "$WORK/babble1.wav" "$2" repeat "$reps" trim 0 "$1"
}

add_noise() {  # kind speech.wav speech_rms out.wav
  local kind=$1 in=$2 srms=$3 out=$4 len; len=$(soxi -D "$in")
  if [ "$kind" = clean ]; then cp "$in" "$out"; return; fi
  if [ "$kind" = white ]; then sox -n -r 16000 -c 1 -b 16 "$WORK/noise.wav" synth "$len" whitenoise vol 0.1
  else make_babble "$len" "$WORK/noise.wav"; fi
  local nrms; nrms=$(rms "$WORK/noise.wav")
  local gain; gain=$(python3 -c "print($srms / ($nrms * 10 ** ($SNR_DB / 20)))")
  sox -m -v 1 "$in" -v "$gain" "$WORK/noise.wav" "$out"
}

score() {  # truth.tsv events.jsonl -> "n right wrong rejected"
  python3 - "$1" "$2" <<'EOF'
import json, sys
truth = [l.rstrip("\n").split("\t") for l in open(sys.argv[1])]
events = [json.loads(l) for l in open(sys.argv[2]) if l.strip()]
right = wrong = rejected = 0
for i, (start, end, expected) in enumerate(truth):
    lo, hi = float(start), float(truth[i + 1][0]) if i + 1 < len(truth) else 1e9
    got = [("?" + e["asked"]) if e.get("asked") else e["command"] for e in events
           if lo <= e["t"] < hi and (e.get("command") or e.get("asked"))]
    if not got: rejected += 1
    elif got[0] == expected and len(got) == 1: right += 1
    else:
        wrong += 1
        print(f"  wrong at {start}: expected {expected!r}, got {got}", file=sys.stderr)
print(len(truth), right, wrong, rejected)
EOF
}

echo "| voice | rate | noise | n | right | wrong | rejected | right % | wrong % |"
echo "|---|---|---|---|---|---|---|---|---|"
for voice in $VOICES; do
  for rate in $RATES; do
    # one recording of N commands (shuffled with a fixed seed), with the truth times
    files=() ; : > "$WORK/truth.tsv"; t=0; sum_rms=0
    mapfile -t order < <(python3 -c "import random; r=random.Random('$voice$rate'); n=${#COMMANDS[@]}; print('\n'.join(str(r.randrange(n)) for _ in range($N)))")
    for k in "${!order[@]}"; do
      IFS='|' read -r text expected <<< "${COMMANDS[${order[$k]}]}"
      f="$WORK/u_$k.wav"; render "$text" "$voice" "$rate" "$f"
      d=$(soxi -D "$f"); r=$(rms "$f")
      sum_rms=$(python3 -c "print($sum_rms + $r)")
      t0=$(python3 -c "print($t + 2.0)")
      t=$(python3 -c "print($t0 + $d)")
      printf '%s\t%s\t%s\n' "$t0" "$t" "$expected" >> "$WORK/truth.tsv"
      files+=("$WORK/gap.wav" "$f")
    done
    files+=("$WORK/gap.wav" "$WORK/gap.wav" "$WORK/gap.wav")
    sox "${files[@]}" "$WORK/speech.wav"
    srms=$(python3 -c "print($sum_rms / $N)")
    for noise in $NOISES; do
      add_noise "$noise" "$WORK/speech.wav" "$srms" "$WORK/cond.wav"
      "$T4T" listen --wav "$WORK/cond.wav" --json "${LISTEN_ARGS[@]}" > "$WORK/events.jsonl"
      [ -n "${KEEP:-}" ] && cp "$WORK/events.jsonl" "$WORK/ev_${voice}_${rate}_$noise.jsonl" && cp "$WORK/truth.tsv" "$WORK/tr_${voice}_${rate}.tsv"
      read -r n right wrong rejected < <(score "$WORK/truth.tsv" "$WORK/events.jsonl")
      python3 -c "print(f'| $voice | $rate | $noise | $n | $right | $wrong | $rejected | {100*$right/$n:.1f} | {100*$wrong/$n:.1f} |')"
    done
  done
done

# False commands: FALSE_S seconds of ordinary speech (both voices, both rates, 1 s apart) followed by
# babble and white noise alone, half as long again.
files=(); total=0; k=0
while python3 -c "import sys; sys.exit(0 if $total < $FALSE_S * 2 / 3 else 1)"; do
  for voice in $VOICES; do
    for rate in $RATES; do
      f="$WORK/s_$k.wav"; render "${SENTENCES[$((k % ${#SENTENCES[@]}))]}" "$voice" "$rate" "$f"
      files+=("$f" "$WORK/gap.wav"); total=$(python3 -c "print($total + $(soxi -D "$f") + 2.0)"); k=$((k + 1))
    done
  done
done
sox "${files[@]}" "$WORK/talk.wav"
rest=$(python3 -c "print(max(10, $FALSE_S - $total))")
make_babble "$(python3 -c "print($rest / 2)")" "$WORK/babble_only.wav"
sox -n -r 16000 -c 1 -b 16 "$WORK/white_only.wav" synth "$(python3 -c "print($rest / 2)")" whitenoise vol 0.05
sox "$WORK/talk.wav" "$WORK/babble_only.wav" "$WORK/white_only.wav" "$WORK/false.wav"
"$T4T" listen --wav "$WORK/false.wav" --json "${LISTEN_ARGS[@]}" > "$WORK/false.jsonl"
echo
echo "| non-command audio | seconds | false commands | confirmation questions | 'say again' prompts |"
echo "|---|---|---|---|---|"
python3 - "$WORK/false.jsonl" "$(soxi -D "$WORK/false.wav")" "$k" <<'EOF'
import json, sys
ev = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
cmds = [e for e in ev if e.get("command")]
asks = [e for e in ev if e.get("asked")]
again = [e for e in ev if e.get("say") == "say again"]
for e in cmds + asks: print(f"  false at {e['t']:.1f}: heard {e['heard']!r}", file=sys.stderr)
print(f"| {sys.argv[3]} sentences, then babble and white noise | {float(sys.argv[2]):.0f} | {len(cmds)} | {len(asks)} | {len(again)} |")
EOF
