#!/usr/bin/env bash
# The C++ API as a user of the package gets it: installs the build into a temporary prefix,
# configures and builds examples/segment_and_decide against it (find_package(t4t)), and runs it on
# the demo model with a frame and depth of a generated walk.
source "$(dirname "$0")/common.sh"
PREFIX=$TMP/prefix
cmake --install "$BUILD" --prefix "$PREFIX" > "$TMP/install.log"
test -f "$PREFIX/include/t4t/t4t.h"
cmake -S "$SRC/examples/segment_and_decide" -B "$TMP/example" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$PREFIX" \
  > "$TMP/configure.log" 2>&1 || { cat "$TMP/configure.log"; exit 1; }
cmake --build "$TMP/example" -j2 > "$TMP/build.log" 2>&1 || { cat "$TMP/build.log"; exit 1; }
mkdir "$TMP/elsewhere" && cd "$TMP/elsewhere"
"$PREFIX/bin/t4t" sim walk --out walk --walks 1 --frames 2 --fps 10 --size 96x128 --seed 5 --threads 1 2> walk.err
rgb=$(ls walk/walk_000/rgb/*.png | head -1)
depth=$(ls walk/walk_000/depth/*.png | head -1)
"$TMP/example/segment_and_decide" "$PREFIX/share/t4t/models/demo/t4t_demo.pth" "$rgb" "$depth" > out.txt 2> err.txt ||
  { cat out.txt err.txt; exit 1; }
cat out.txt
expect "segmented 128x96" out.txt
grep -Eq '^[1-9][0-9]* message\(s\)$' out.txt || { echo "FAIL: the decision engine said nothing in a whole cycle"; exit 1; }
# bad input: one clear line, exit 1
if "$TMP/example/segment_and_decide" "$PREFIX/share/t4t/models/demo/t4t_demo.pth" nothing.png 2> bad.err; then exit 1; fi
expect "cannot read the image 'nothing.png'" bad.err
