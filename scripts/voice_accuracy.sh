#!/usr/bin/env bash
# Voice command accuracy (issue 35): commands rendered by espeak-ng (two voices x two rates), clean
# and with white or babble noise at 10 dB SNR, N utterances per condition, each condition one
# continuous recording (2 s between utterances) that `t4t listen` decodes; then 5 minutes of
# non-command speech (espeak reading ordinary sentences, some with the wake word inside) and noise,
# where every command is a false one. Prints Markdown tables.
#   right: the expected command (a safety-off command: its confirmation question); wrong: another
#   command or question; rejected: none ("say again" or nothing).
# Usage: scripts/voice_accuracy.sh [T4T_BINARY] [N] [-- extra t4t listen options]
# Environment: VOICES, RATES, NOISES, SNR_DB, FALSE_S, BABBLE_SEED (another babble mix), ORDER_SEED
# (another draw of the commands), FALSE_SET=2 (other sentences for the false commands), NOISY_FALSE=0
# (not the same sentences again under white and babble noise at SNR_DB); KEEP=1 keeps
# the work files (condition WAVs, truth, events); with RENDER_ONLY=1 (and KEEP=1) it only renders
# them, for tuning on a development set apart from the one reported. ENROLL=1: each voice first
# reads configs/voice_enroll.txt (at ENROLL_RATE words a minute, default 160, a rate the commands
# are not said at), scripts/voice_enroll.sh adapts the model to it, and that voice's recordings are
# decoded with its enrolled model (the non-command talk once with each voice's). NOT_COMMANDS=0: without
# the row of things said to the system that are no command ("navigator what time is it": the wake
# word, then words outside the grammar; each phrase by each voice at each rate), where every command
# or question is a false one. PTT=1: push-to-talk,
# the commands said without the wake word and decoded with `t4t listen --push-to-talk --presses`
# (the button held from 0.3 s before each command to 0.4 s after it); no false-command rows, since
# nothing is listened to while the button is up.
set -euo pipefail
# sox in its repeatable mode (-R: fixed seeds for its dither and noise), so that a run renders the
# same audio every time and two runs (with and without ENROLL) decode the very same WAVs
sox() { command sox -R "$@"; }
T4T=${1:-build/t4t}
N=${2:-60}
shift $(($# > 2 ? 2 : $#))
[ "${1:-}" = "--" ] && shift
LISTEN_ARGS=("$@")
PTT=${PTT:-}
[ -n "$PTT" ] && LISTEN_ARGS+=(--push-to-talk)
VOICES=${VOICES:-"en-us+klatt en-us+klatt4"}
RATES=${RATES:-"140 180"}
NOISES=${NOISES:-"clean white babble"}
SNR_DB=${SNR_DB:-10}
FALSE_S=${FALSE_S:-300}
BABBLE_SEED=${BABBLE_SEED:-0}  # another mix of the babble talkers' sentences
ORDER_SEED=${ORDER_SEED:-}     # another draw of the commands' order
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
  "navigator off glass|?off transparency" "navigator on walkable|on walkable" "navigator off walkable|off walkable"
  "navigator on objects|on object" "navigator off objects|off object" "navigator search chair|search chair"
  "navigator search door|search door" "navigator search water bottle|search water bottle" "navigator search cup|search cup"
  "navigator search table|search table" "navigator search sofa|search sofa" "navigator search off|search off"
  "navigator count|count" "navigator count chair|count chair" "navigator count cup|count cup"
  "navigator search window|search window" "navigator count storage box|count storage box" "navigator search shelf|search shelf"
  "navigator search bookcase|search bookcase"
)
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

# Said to the system, but no command: the wake word, then what a wearer who forgot the words might
# say. None has a command that means it ("navigator find the door" would be "search door"; not here).
NOT_COMMAND_PHRASES=(
  "help" "what time is it" "stop" "where am i" "hello" "turn left" "pause" "volume up" "read the sign" "go"
  "speak" "next" "cancel" "start" "lights" "thank you" "good morning" "call my friend" "battery" "take a picture"
)

# FALSE_SET=2: other sentences for the false-command material (a fresh draw beside ORDER_SEED)
SENTENCES2=(
  "The car's navigator told us to turn right after the bridge."
  "Count me in for dinner on Friday."
  "The search for the missing dog went on all night."
  "Could you mute the television while I am on the phone?"
  "He walked faster than the others and reached the top first."
  "The glass door at the bank was open."
  "Please repeat the last question, I did not hear it."
  "What is the status of my order?"
  "The path along the river is closed for repairs."
  "She turned the music louder and started to dance."
  "Slower trains stop at every station on the line."
  "I put the cup and the bottle on the table."
  "The navigator and the pilot checked the weather report."
  "No, we are not going out tonight, it is too cold."
  "The old bookcase by the window needs a new shelf."
  "Turn it off before you leave the office."
  "There is a chair in the corner of the room."
  "Yes, the window in the kitchen is broken."
)
[ "${FALSE_SET:-1}" = 2 ] && FALSE_SENTENCES=("${SENTENCES2[@]}") || FALSE_SENTENCES=("${SENTENCES[@]}")

render() {  # text voice rate out.wav
  espeak-ng -v "$2" -s "$3" -w "$WORK/raw.wav" "$1"
  sox "$WORK/raw.wav" -r 16000 -c 1 -b 16 "$4" norm -3
}
rms() { sox "$1" -n stat 2>&1 | awk '/RMS +amplitude/ {print $3}'; }
sox -n -r 16000 -c 1 -b 16 "$WORK/gap.wav" trim 0 2.0

# babble: six other talkers reading sentences, summed (rendered once), looped from an offset
make_babble() {  # seconds out.wav
  if [ ! -f "$WORK/babble1.wav" ]; then
    local parts=() i=0
    for v in en-us en-gb en-us+f3 en-us+klatt2 en-gb+klatt3 en-us+m3; do
      local files=()
      for k in $(seq 0 17); do
        local s=${SENTENCES[$(( (k + i * 5 + BABBLE_SEED * 7) % ${#SENTENCES[@]} ))]}
        render "$s" "$v" $((150 + i * 8)) "$WORK/b_${i}_$k.wav"
        files+=("$WORK/b_${i}_$k.wav")
      done
      sox "${files[@]}" "$WORK/bt_$i.wav"
      parts+=(-v 1 "$WORK/bt_$i.wav")
      i=$((i + 1))
    done
    sox -m "${parts[@]}" "$WORK/babble1.wav" norm -6
    rm -f "$WORK"/b_*.wav "$WORK"/bt_*.wav
  fi
  BABBLE_CALL=$((BABBLE_CALL + 1))
  local len; len=$(soxi -D "$WORK/babble1.wav")
  local off; off=$(awk -v l="$len" -v c="$BABBLE_CALL" -v s="$BABBLE_SEED" 'BEGIN {srand(c * 7919 + s); printf "%.2f", rand() * l}')
  local reps; reps=$(awk -v t="$1" -v l="$len" 'BEGIN {r = int(t / l) + 1; print r}')
  sox "$WORK/babble1.wav" "$2" repeat "$reps" trim "$off" "$1"
}
BABBLE_CALL=0

add_noise() {  # kind speech.wav speech_rms out.wav
  local kind=$1 in=$2 srms=$3 out=$4 len; len=$(soxi -D "$in")
  if [ "$kind" = clean ]; then cp "$in" "$out"; return; fi
  if [ "$kind" = white ]; then sox -n -r 16000 -c 1 -b 16 "$WORK/noise.wav" synth "$len" whitenoise vol 0.1
  else make_babble "$len" "$WORK/noise.wav"; fi
  local nrms; nrms=$(rms "$WORK/noise.wav")
  local gain; gain=$(awk -v s="$srms" -v n="$nrms" -v d="$SNR_DB" 'BEGIN {print s / (n * 10 ^ (d / 20))}')
  sox -m -v 1 "$in" -v "$gain" "$WORK/noise.wav" "$out"
}

score() {  # truth.tsv events.jsonl -> "n right wrong rejected"
  python3 - "$1" "$2" <<'EOF'
import json, sys
truth = [l.rstrip("\n").split("\t") for l in open(sys.argv[1])]
events = [json.loads(l) for l in open(sys.argv[2]) if l.strip()]
got = [[] for _ in truth]
for e in events:
    if not (e.get("command") or e.get("asked")): continue
    # the utterance the decoded audio overlaps most (in babble the detected speech may run on past
    # the command's end); none: the one in whose window (its start to the next one's) it ended
    best, overlap = None, 0.0
    for i, (start, end, _) in enumerate(truth):
        o = min(e["t"], float(end)) - max(e.get("start", e["t"]), float(start))
        if o > overlap: best, overlap = i, o
    if best is None:
        best = max([i for i, (start, _, _) in enumerate(truth) if float(start) <= e["t"]], default=0)
    got[best].append(("?" + e["asked"]) if e.get("asked") else e["command"])
right = wrong = rejected = 0
for (start, end, expected), g in zip(truth, got):
    if not g: rejected += 1
    elif g[0] == expected and len(g) == 1: right += 1
    else:
        wrong += 1
        print(f"  wrong at {start}: expected {expected!r}, got {g}", file=sys.stderr)
print(len(truth), right, wrong, rejected)
EOF
}

declare -A ENROLLED=()
if [ -n "${ENROLL:-}" ]; then
  mapfile -t enroll_prompts < <(grep -v '^[[:space:]]*#' "$(dirname "$0")/../configs/voice_enroll.txt" | grep -v '^[[:space:]]*$')
  for voice in $VOICES; do
    mkdir -p "$WORK/enroll_$voice"
    for i in "${!enroll_prompts[@]}"; do
      render "${enroll_prompts[$i]}" "$voice" "${ENROLL_RATE:-160}" "$WORK/enroll_$voice/$(printf '%02d' $((i + 1))).wav"
    done
    "$(dirname "$0")/voice_enroll.sh" --wavs "$WORK/enroll_$voice" "$WORK/model_$voice" 2> "$WORK/enroll_$voice.log" ||
      { cat "$WORK/enroll_$voice.log" >&2; exit 1; }
    ENROLLED[$voice]="$WORK/model_$voice"
  done
fi

echo "| voice | rate | noise | n | right | wrong | rejected | right % | wrong % |"
echo "|---|---|---|---|---|---|---|---|---|"
for voice in $VOICES; do
  for rate in $RATES; do
    # one recording of N commands (shuffled with a fixed seed), with the truth times
    files=() ; : > "$WORK/truth.tsv"; t=0; sum_rms=0
    mapfile -t order < <(python3 -c "import random; r=random.Random('$ORDER_SEED$voice$rate'); n=${#COMMANDS[@]}; print('\n'.join(str(r.randrange(n)) for _ in range($N)))")
    for k in "${!order[@]}"; do
      IFS='|' read -r text expected <<< "${COMMANDS[${order[$k]}]}"
      [ -n "$PTT" ] && text=${text#navigator }
      f="$WORK/u_$k.wav"; render "$text" "$voice" "$rate" "$f"
      d=$(soxi -D "$f"); r=$(rms "$f")
      read -r sum_rms t0 t < <(awk -v a="$sum_rms" -v r="$r" -v t="$t" -v d="$d" 'BEGIN {printf "%.6f %.3f %.3f\n", a + r, t + 2.0, t + 2.0 + d}')
      printf '%s\t%s\t%s\n' "$t0" "$t" "$expected" >> "$WORK/truth.tsv"
      files+=("$WORK/gap.wav" "$f")
    done
    files+=("$WORK/gap.wav" "$WORK/gap.wav" "$WORK/gap.wav")
    sox "${files[@]}" "$WORK/speech.wav"
    srms=$(awk -v a="$sum_rms" -v n="$N" 'BEGIN {print a / n}')
    for noise in $NOISES; do
      add_noise "$noise" "$WORK/speech.wav" "$srms" "$WORK/cond.wav"
      if [ -n "${RENDER_ONLY:-}" ]; then cp "$WORK/cond.wav" "$WORK/wav_${voice}_${rate}_$noise.wav"; cp "$WORK/truth.tsv" "$WORK/tr_${voice}_${rate}.tsv"; continue; fi
      own=(); [ -n "${ENROLLED[$voice]:-}" ] && own=(--enrolled-model "${ENROLLED[$voice]}")
      # push-to-talk: the button pressed 0.3 s before each command and let go 0.4 s after it
      [ -n "$PTT" ] && awk -F'\t' '{printf "%.2f %.2f\n", $1 - 0.3, $2 + 0.4}' "$WORK/truth.tsv" > "$WORK/presses.txt" &&
        own+=(--presses "$WORK/presses.txt")
      "$T4T" listen --wav "$WORK/cond.wav" --json "${own[@]}" "${LISTEN_ARGS[@]}" > "$WORK/events.jsonl"
      [ -n "${KEEP:-}" ] && cp "$WORK/events.jsonl" "$WORK/ev_${voice}_${rate}_$noise.jsonl" && cp "$WORK/truth.tsv" "$WORK/tr_${voice}_${rate}.tsv" && cp "$WORK/cond.wav" "$WORK/wav_${voice}_${rate}_$noise.wav"
      read -r n right wrong rejected < <(score "$WORK/truth.tsv" "$WORK/events.jsonl")
      echo "$noise $n $right $wrong" >> "$WORK/tally.txt"
      python3 -c "print(f'| $voice | $rate | $noise | $n | $right | $wrong | $rejected | {100*$right/$n:.1f} | {100*$wrong/$n:.1f} |')"
    done
  done
done

# each condition over all voices and rates (the README's rows)
if [ -f "$WORK/tally.txt" ]; then
  echo
  echo "| noise | n | right | wrong | right % | wrong % |"
  echo "|---|---|---|---|---|---|"
  awk '{n[$1] += $2; r[$1] += $3; w[$1] += $4; if (!($1 in seen)) { seen[$1] = 1; order[++k] = $1 } }
       END { for (i = 1; i <= k; i++) { c = order[i]; printf "| %s | %d | %d | %d | %.1f | %.2f |\n", c, n[c], r[c], w[c], 100 * r[c] / n[c], 100 * w[c] / n[c] } }' "$WORK/tally.txt"
fi
if [ -n "$PTT" ]; then
  echo
  echo "(push-to-talk: no false-command rows; nothing is listened to while the button is up)"
  exit 0
fi
# False commands: FALSE_S seconds of ordinary speech (both voices, both rates, 1 s apart) followed by
# babble and white noise alone, half as long again.
files=(); total=0; k=0; sum_rms=0
while awk -v t="$total" -v f="$FALSE_S" 'BEGIN {exit !(t < f * 2 / 3)}'; do
  for voice in $VOICES; do
    for rate in $RATES; do
      f="$WORK/s_$k.wav"; render "${FALSE_SENTENCES[$((k % ${#FALSE_SENTENCES[@]}))]}" "$voice" "$rate" "$f"
      files+=("$f" "$WORK/gap.wav"); total=$(awk -v t="$total" -v d="$(soxi -D "$f")" 'BEGIN {print t + d + 2.0}'); k=$((k + 1))
      sum_rms=$(awk -v a="$sum_rms" -v r="$(rms "$f")" 'BEGIN {print a + r}')
    done
  done
done
sox "${files[@]}" "$WORK/talk.wav"
# the same talk under white and babble noise at SNR_DB (NOISY_FALSE=0: not)
if [ "${NOISY_FALSE:-1}" = 1 ]; then
  srms=$(awk -v a="$sum_rms" -v n="$k" 'BEGIN {print a / n}')
  for noise in white babble; do add_noise "$noise" "$WORK/talk.wav" "$srms" "$WORK/talk_$noise.wav"; done
fi
half=$(awk -v f="$FALSE_S" -v t="$total" 'BEGIN {r = f - t; if (r < 10) r = 10; print r / 2}')
make_babble "$half" "$WORK/babble_only.wav"
sox -n -r 16000 -c 1 -b 16 "$WORK/white_only.wav" synth "$half" whitenoise vol 0.05
sox "$WORK/talk.wav" "$WORK/babble_only.wav" "$WORK/white_only.wav" "$WORK/false.wav"
[ -n "${RENDER_ONLY:-}" ] && exit 0
false_row() {  # wav label [listen options]
  "$T4T" listen --wav "$1" --json "${@:3}" "${LISTEN_ARGS[@]}" > "$WORK/false.jsonl"
  [ -n "${KEEP:-}" ] && cp "$WORK/false.jsonl" "$WORK/ev_$(basename "$1" .wav).jsonl"
  python3 - "$WORK/false.jsonl" "$(soxi -D "$1")" "$2" <<'EOF'
import json, sys
ev = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
cmds = [e for e in ev if e.get("command")]
asks = [e for e in ev if e.get("asked")]
again = [e for e in ev if e.get("say") == "say again"]
for e in cmds + asks: print(f"  false at {e['t']:.1f}: heard {e['heard']!r}", file=sys.stderr)
print(f"| {sys.argv[3]} | {float(sys.argv[2]):.0f} | {len(cmds)} | {len(asks)} | {len(again)} |")
EOF
}
echo
echo "| non-command audio | seconds | false commands | confirmation questions | 'say again' prompts |"
echo "|---|---|---|---|---|"
false_rows() {  # [label suffix] [listen options]
  false_row "$WORK/false.wav" "$k sentences, then babble and white noise$1" "${@:2}"
  if [ "${NOISY_FALSE:-1}" = 1 ]; then
    for noise in white babble; do false_row "$WORK/talk_$noise.wav" "the $k sentences in $noise noise at $SNR_DB dB$1" "${@:2}"; done
  fi
}
if [ ${#ENROLLED[@]} -eq 0 ]; then false_rows ""
else for voice in $VOICES; do false_rows ", $voice's enrolled model" --enrolled-model "${ENROLLED[$voice]}"; done; fi
if [ "${NOT_COMMANDS:-1}" = 1 ]; then
  files=(); n=0
  for voice in $VOICES; do
    for rate in $RATES; do
      for phrase in "${NOT_COMMAND_PHRASES[@]}"; do
        f="$WORK/n_$n.wav"; render "navigator $phrase" "$voice" "$rate" "$f"; files+=("$WORK/gap.wav" "$f"); n=$((n + 1))
      done
    done
  done
  sox "${files[@]}" "$WORK/gap.wav" "$WORK/not_commands.wav"
  false_row "$WORK/not_commands.wav" "'navigator' and no command: $n phrases (${#NOT_COMMAND_PHRASES[@]} by each voice and rate, the stock model)"
fi
