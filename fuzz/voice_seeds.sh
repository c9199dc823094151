#!/usr/bin/env bash
# The starting corpus of voice_fuzz: spoken commands rendered by espeak-ng at 16 kHz mono (as WAV
# files, first byte 0, and as raw samples, first byte 1, with push-to-talk off and on, and with the
# system speaking over them from 0.7 s), a command in
# other WAV formats (rates, channels, 8/24/32-bit, float), and a stretch of silence and of noise.
# Without espeak-ng or sox: the silence and noise only.
#   fuzz/voice_seeds.sh OUT_DIR
set -euo pipefail
out=${1:?usage: fuzz/voice_seeds.sh OUT_DIR}
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
seed() {  # NAME WAV: the WAV whole, and its samples raw
  { printf '\x00'; cat "$2"; } > "$out/$1.wav"
  { printf '\x01\x00'; tail -c +45 "$2"; } > "$out/$1.raw"
  { printf '\x01\x01'; tail -c +45 "$2"; } > "$out/$1.ptt"
  { printf '\x01\x1e'; tail -c +45 "$2"; } > "$out/$1.cut"  # the system speaks from 0.7 s, for 1 s
}
head -c 32000 /dev/zero > "$tmp/zeros"
{ printf '\x01\x00'; cat "$tmp/zeros"; } > "$out/silence.raw"
{ printf '\x01\x00'; head -c 32000 /dev/urandom; } > "$out/noise.raw"
if command -v espeak-ng >/dev/null && command -v sox >/dev/null; then
  i=0
  for words in "navigator mute" "navigator off glass" "navigator search chair" "navigator count" "yes"; do
    espeak-ng -v en-us -s 160 -w "$tmp/s.wav" "$words"
    sox "$tmp/s.wav" -r 16000 -c 1 -b 16 "$tmp/c.wav"
    seed "spoken$i" "$tmp/c.wav"
    i=$((i + 1))
  done
  # the other sample formats the reader converts (rate, channels, 8/24/32-bit, float, extensible)
  espeak-ng -v en-us -s 160 -w "$tmp/s.wav" "navigator status"
  j=0
  for fmt in "" "-r 8000 -b 8 -e unsigned" "-r 44100 -c 2 -b 24" "-r 48000 -c 3 -b 32" "-e floating-point -b 32" \
             "-r 16000 -e floating-point -b 64"; do
    # shellcheck disable=SC2086
    sox -R "$tmp/s.wav" $fmt "$tmp/f.wav"
    { printf '\x00'; cat "$tmp/f.wav"; } > "$out/format$j.wav"
    j=$((j + 1))
  done
fi
