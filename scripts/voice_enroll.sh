#!/usr/bin/env bash
# The wearer's own voice model (issue 35): pocketsphinx's en-us model adapted to one speaker by a
# global MLLR transform of its means (SphinxTrain's bw, mllr_solve and mllr_transform), from the
# prompts of configs/voice_enroll.txt read once each in a quiet place (about 5 minutes).
# `t4t assist` / `t4t listen` then decode quiet utterances with it (control.voice.enrolled_model_dir;
# noisy ones keep the stock model: an adaptation to quiet speech makes noisy speech worse).
#
# Usage: scripts/voice_enroll.sh --record [ALSA_DEVICE] OUT_DIR   speaks each prompt, then records it
#        scripts/voice_enroll.sh --wavs DIR OUT_DIR               DIR/NN.wav: prompt NN (01, 02, ...)
# Environment: PROMPTS (another prompt list), MODEL_DIR (the stock model, default Debian's),
# RECORD_S (seconds recorded a prompt, default 4).
# Needs: sphinxtrain, pocketsphinx, sphinxbase-utils, sox (and espeak-ng, alsa-utils to record).
# OUT_DIR is written whole or not at all (built beside it, then renamed).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
PROMPTS=${PROMPTS:-$HERE/../configs/voice_enroll.txt}
OWN_DICT=$HERE/../configs/voice_pronunciations.dict  # the voice input's own pronunciations (compiled into t4t)
MODEL_DIR=${MODEL_DIR:-/usr/share/pocketsphinx/model/en-us}
RECORD_S=${RECORD_S:-4}
ST=${SPHINXTRAIN_DIR:-/usr/lib/sphinxtrain}
die() { echo "voice_enroll: $*" >&2; exit 1; }

mode=; src=; device=default
case "${1:-}" in
  --record) mode=record; shift; if [ $# -ge 2 ]; then device=$1; shift; fi ;;
  --wavs) mode=wavs; [ $# -ge 3 ] || die "--wavs needs DIR and OUT_DIR"; src=$2; shift 2 ;;
  *) die "usage: $0 --record [ALSA_DEVICE] OUT_DIR | --wavs DIR OUT_DIR" ;;
esac
[ $# -eq 1 ] || die "usage: $0 --record [ALSA_DEVICE] OUT_DIR | --wavs DIR OUT_DIR"
OUT=$1
for t in sox sphinx_fe pocketsphinx_mdef_convert python3 "$ST/bw" "$ST/mllr_solve" "$ST/mllr_transform"; do
  command -v "$t" >/dev/null || die "needs $t (apt-get install sphinxtrain pocketsphinx sphinxbase-utils sox)"
done
[ "$mode" = record ] && for t in espeak-ng arecord; do command -v $t >/dev/null || die "--record needs $t (espeak-ng, alsa-utils)"; done
[ -f "$PROMPTS" ] || die "no prompt list '$PROMPTS'"
[ -f "$OWN_DICT" ] || die "no pronunciation list '$OWN_DICT'"
for f in mdef means variances sendump transition_matrices feat.params noisedict; do
  [ -f "$MODEL_DIR/en-us/$f" ] || die "no acoustic model in '$MODEL_DIR/en-us' (missing $f; install pocketsphinx-en-us)"
done
[ -f "$MODEL_DIR/cmudict-en-us.dict" ] || die "no dictionary '$MODEL_DIR/cmudict-en-us.dict'"
[ "$mode" = wavs ] && { [ -d "$src" ] || die "no directory '$src'"; }

mkdir -p "$(dirname "$OUT")"
WORK=$(mktemp -d "$(dirname "$OUT")/.voice_enroll.XXXXXX")
trap '[ -n "${KEEP:-}" ] && echo "voice_enroll: work files in $WORK" >&2 || rm -rf "$WORK"' EXIT
mkdir -p "$WORK/wav" "$WORK/mfc" "$WORK/acc" "$WORK/am" "$WORK/out/en-us"

mapfile -t prompts < <(grep -v '^[[:space:]]*#' "$PROMPTS" | sed 's/[[:space:]]*$//' | grep -v '^$')
[ ${#prompts[@]} -ge 10 ] || die "'$PROMPTS' has ${#prompts[@]} prompts; at least 10 are needed"
: > "$WORK/ctl"; : > "$WORK/lsn"
[ "$mode" = record ] && sox -n -r 16000 -c 1 -b 16 "$WORK/beep.wav" synth 0.15 sine 880 vol 0.3
for i in "${!prompts[@]}"; do
  id=$(printf '%02d' $((i + 1))); text=${prompts[$i]}
  case "$text" in *[!a-z\ \']*) die "$PROMPTS: prompt $id '$text': expected lower-case words" ;; esac
  if [ "$mode" = record ]; then
    echo "prompt $id of ${#prompts[@]}: $text" >&2
    espeak-ng "say: $text" 2>/dev/null || true
    aplay -q "$WORK/beep.wav" 2>/dev/null || true
    arecord -q -D "$device" -f S16_LE -r 16000 -c 1 -d "$RECORD_S" "$WORK/rec.wav" || die "cannot record from ALSA device '$device'"
    in="$WORK/rec.wav"
  else
    in="$src/$id.wav"
    [ -f "$in" ] || die "no recording '$in' for prompt $id '$text'"
  fi
  sox "$in" -r 16000 -c 1 -b 16 "$WORK/wav/$id.wav" 2>/dev/null || die "'$in' is not a sound file sox can read"
  d=$(soxi -D "$WORK/wav/$id.wav")
  awk -v d="$d" 'BEGIN {exit !(d >= 0.3 && d <= 30)}' || die "'$in' lasts $d s; expected 0.3 to 30 s"
  echo "$id" >> "$WORK/ctl"
  echo "<s> $text </s> ($id)" >> "$WORK/lsn"
done

# The training tools read the model's mixture weights as floats; Debian's model has them only
# quantised (sendump: 8-bit negative log values per codeword). Expand them.
python3 - "$MODEL_DIR/en-us/sendump" "$WORK/am/mixture_weights" <<'EOF'
import array, struct, sys
src, dst = sys.argv[1], sys.argv[2]
f = open(src, "rb")
def read_str():
    n = struct.unpack("<I", f.read(4))[0]
    return f.read(n)
read_str()
header = {}
while True:
    h = read_str()
    if not h:
        break
    parts = h.rstrip(b"\0").split()
    if len(parts) == 2:
        header[parts[0].decode()] = parts[1].decode()
if int(header.get("cluster_count", 0)) != 0:
    sys.exit("voice_enroll: clustered mixture weights in %s are not supported" % src)
n_feat, shift = int(header.get("feature_count", 1)), int(header.get("mixw_shift", 10))
n_den, n_sen = struct.unpack("<II", f.read(8))
raw = f.read(n_feat * n_den * n_sen)
if len(raw) != n_feat * n_den * n_sen or f.read(1):
    sys.exit("voice_enroll: %s: unexpected size" % src)
prob = [1.0001 ** -(b << shift) for b in range(256)]
out = array.array("f", bytes(4 * n_sen * n_feat * n_den))
for ft in range(n_feat):
    for d in range(n_den):
        row = raw[(ft * n_den + d) * n_sen:(ft * n_den + d + 1) * n_sen]
        base = ft * n_den + d
        for s, b in enumerate(row):
            out[(s * n_feat * n_den) + base] = prob[b]
for k in range(n_sen * n_feat):
    seg = out[k * n_den:(k + 1) * n_den]
    t = sum(seg)
    out[k * n_den:(k + 1) * n_den] = array.array("f", (v / t for v in seg))
with open(dst, "wb") as o:
    o.write(b"s3\nversion 1.0\n")
    o.write(b" " * ((4 - (o.tell() + 7) % 4) % 4) + b"endhdr\n")
    o.write(struct.pack("=i", 0x11223344))
    o.write(struct.pack("=IIII", n_sen, n_feat, n_den, n_sen * n_feat * n_den))
    out.tofile(o)
EOF
for f in means variances transition_matrices feat.params noisedict; do cp "$MODEL_DIR/en-us/$f" "$WORK/am/"; done
pocketsphinx_mdef_convert -text "$MODEL_DIR/en-us/mdef" "$WORK/am/mdef.txt" >/dev/null 2>&1 ||
  die "pocketsphinx_mdef_convert could not read '$MODEL_DIR/en-us/mdef'"
# the dictionary the voice input makes (src/assist/control/voice.cpp, make_dictionary): the model's,
# with its entries of the words of configs/voice_pronunciations.dict replaced by that file's
own_lines=$(grep -v -e '^;;;' -e '^[[:space:]]*$' "$OWN_DICT")
own_words=$(printf '%s\n' "$own_lines" | awk '{ sub(/\(.*/, "", $1); print $1 }' | sort -u | paste -sd'|')
{ grep -v -E "^(${own_words})(\([0-9]+\))? " "$MODEL_DIR/cmudict-en-us.dict"; printf '%s\n' "$own_lines"; } > "$WORK/dict"

# every prompt word must have a pronunciation (bw would skip its recording, unexplained)
unknown=$(printf '%s\n' "${prompts[@]}" | tr ' ' '\n' | grep -v '^$' | sort -u |
  awk 'NR == FNR { sub(/\(.*/, "", $1); d[$1] = 1; next } !($1 in d)' "$WORK/dict" - | head -5 | tr '\n' ' ')
[ -z "$unknown" ] || die "$PROMPTS: words without a pronunciation in '$MODEL_DIR/cmudict-en-us.dict': $unknown"

echo "voice_enroll: features, alignment and the transform (${#prompts[@]} recordings)" >&2
sphinx_fe -argfile "$WORK/am/feat.params" -samprate 16000 -dither yes -seed 1 -c "$WORK/ctl" -di "$WORK/wav" \
  -do "$WORK/mfc" -ei wav -eo mfc -mswav yes > "$WORK/fe.log" 2>&1 || die "sphinx_fe failed: see below
$(tail -5 "$WORK/fe.log")"
"$ST/bw" -hmmdir "$WORK/am" -moddeffn "$WORK/am/mdef.txt" -ts2cbfn .ptm. -feat 1s_c_d_dd -svspec 0-12/13-25/26-38 \
  -cmn batch -agc none -dictfn "$WORK/dict" -fdictfn "$WORK/am/noisedict" -ctlfn "$WORK/ctl" -lsnfn "$WORK/lsn" \
  -cepdir "$WORK/mfc" -accumdir "$WORK/acc" > "$WORK/bw.log" 2>&1 || die "bw failed: $(tail -3 "$WORK/bw.log")"
# a recording bw could not align to its prompt (another text, silence, clipped) adds nothing
aligned=$(grep -c '^utt>' "$WORK/bw.log" || true)
failed=$(grep -c 'Skipped utterance\|Failed to align' "$WORK/bw.log" || true)
echo "voice_enroll: $aligned recordings read, $failed not aligned to their prompt" >&2
[ $((failed * 8)) -le ${#prompts[@]} ] || die "$failed of ${#prompts[@]} recordings do not match their prompts (read each prompt as written, in a quiet place)"
"$ST/mllr_solve" -meanfn "$WORK/am/means" -varfn "$WORK/am/variances" -outmllrfn "$WORK/out/mllr_matrix" \
  -accumdir "$WORK/acc" > "$WORK/mllr.log" 2>&1 || die "mllr_solve failed: $(tail -3 "$WORK/mllr.log")"
"$ST/mllr_transform" -inmeanfn "$WORK/am/means" -outmeanfn "$WORK/out/en-us/means" -mllrmat "$WORK/out/mllr_matrix" \
  > "$WORK/tr.log" 2>&1 || die "mllr_transform failed: $(tail -3 "$WORK/tr.log")"
for f in mdef variances sendump transition_matrices feat.params noisedict; do cp "$MODEL_DIR/en-us/$f" "$WORK/out/en-us/"; done
cp "$PROMPTS" "$WORK/out/prompts.txt"
sync
rm -rf "$OUT.old"; [ -e "$OUT" ] && mv "$OUT" "$OUT.old"
mv "$WORK/out" "$OUT"; rm -rf "$OUT.old"
echo "voice_enroll: wrote $OUT; use it with control.voice.enrolled_model_dir: $OUT (or t4t listen --enrolled-model $OUT)" >&2
