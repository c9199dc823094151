#!/usr/bin/env bash
# The installed t4t away from the source tree: installs the build into a temporary prefix, then, in
# another folder, segments an image, runs the assistance system on a generated walk and evaluates on
# a generated split, each with the demo model the installation holds.
source "$(dirname "$0")/common.sh"
PREFIX=$TMP/prefix
cmake --install "$BUILD" --prefix "$PREFIX" --component runtime > "$TMP/install.log"
T4T=$PREFIX/bin/t4t
DEMO=$PREFIX/share/t4t/models/demo/t4t_demo.pth
test -x "$T4T" && test -f "$DEMO" && test -f "$PREFIX/share/t4t/web/assist/index.html" &&
  test -f "$PREFIX/share/t4t/configs/assist.yaml" && test -f "$PREFIX/share/t4t/data/stanford2d3d/name2label.json"
if readelf -d "$T4T" | grep -F "$BUILD"; then echo "FAIL: the installed t4t's RPATH names the build folder"; exit 1; fi
mkdir "$TMP/elsewhere" && cd "$TMP/elsewhere"
cp "$SRC/assets/samples/room_1.png" .

"$T4T" segment --input room_1.png --out seg 2> seg.err
expect "the shipped demo model '$DEMO'" seg.err
expect "model input size 256x256" seg.err
test -f seg/room_1_head1_mask.png && test -f seg/room_1_head2_overlay.jpg

"$T4T" sim walk --out walk --walks 1 --frames 12 --fps 10 --size 96x128 --seed 5 --threads 1 2> walk.err
"$T4T" assist --source tum:walk/walk_000 --depth-scale 1000 --speech off --tones off --haptic log --events events.jsonl \
  --threads 1 > assist.out 2> assist.err
expect "the shipped demo model '$DEMO'" assist.err
expect "frames: 12 (12 used" assist.out
test -s events.jsonl

"$T4T" sim dataset --format trans10k --out t10k --train 0 --val 2 --test 0 --size 64x64 --seed 3 --threads 1 2> ds.err
"$T4T" eval --dataset trans10k --data-root t10k --split val --workers 1 --threads 1 --json > eval.json 2> eval.err
expect "\"checkpoint\": \"$DEMO\"" eval.json
expect "\"images\": 2" eval.json
echo "installed t4t: segment, assist and eval ran from $PWD with $DEMO"
