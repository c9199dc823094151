#!/usr/bin/env bash
# The Debian package: cpack -G DEB on the build; its control file (Depends: installed Debian packages),
# its contents, and the t4t it holds run from a clean root where it is unpacked.
source "$(dirname "$0")/common.sh"
command -v dpkg-deb > /dev/null || { echo "no dpkg-deb: skipped"; exit 77; }
cd "$TMP"
cpack -G DEB --config "$BUILD/CPackConfig.cmake" -B "$TMP/pkg" > cpack.log 2>&1 || { cat cpack.log; exit 1; }
DEB=$(ls "$TMP"/pkg/t4t_*.deb)
dpkg-deb -I "$DEB" > control.txt
cat control.txt
expect "Package: t4t" control.txt
expect "Architecture: $(dpkg --print-architecture)" control.txt
depends=$(dpkg-deb -f "$DEB" Depends)
for lib in libtorch libopencv-core libyaml-cpp libspdlog libopenblas0-openmp; do
  case "$depends" in *"$lib"*) ;; *) echo "FAIL: Depends has no $lib: $depends"; exit 1 ;; esac
done
# every dependency is a Debian package name (installed here, where t4t was built and runs)
IFS=',' read -ra deps <<< "$depends"
for d in "${deps[@]}"; do
  name=$(echo "$d" | sed 's/|.*//; s/(.*//' | tr -d ' ')
  # a real package, or a virtual one an installed package provides (libspdlog1.10-fmt9 is
  # provided by libspdlog1.10). No grep -q in these pipelines: under pipefail, a grep that stops at
  # its first match leaves the writers before it to die of SIGPIPE, and the pipeline then fails.
  dpkg-query -W -f='${Status}\n' "$name" 2>/dev/null | grep "install ok installed" > /dev/null ||
    dpkg-query -W -f='${Status} ${Provides}\n' 2>/dev/null | grep "^install ok installed" |
      tr ',' '\n' | sed 's/(.*//; s/^.* installed //' | tr -d ' ' | grep -x "$name" > /dev/null ||
    { echo "FAIL: '$name' (Depends) is neither an installed Debian package nor provided by one"; exit 1; }
done
dpkg-deb -c "$DEB" > contents.txt
for f in ./usr/bin/t4t ./usr/share/t4t/models/demo/t4t_demo.pth ./usr/share/t4t/models/demo/size.txt \
         ./usr/share/t4t/web/assist/index.html ./usr/share/t4t/configs/assist.yaml ./usr/include/t4t/t4t.h t4tConfig.cmake; do
  expect "$f" contents.txt
done
if grep -F "$SRC" contents.txt; then echo "FAIL: the package holds source-tree paths"; exit 1; fi
dpkg-deb -x "$DEB" root
mkdir elsewhere && cd elsewhere
"$TMP/root/usr/bin/t4t" segment --input "$SRC/assets/samples/room_1.png" --out seg 2> seg.err
expect "the shipped demo model '$TMP/root/usr/share/t4t/models/demo/t4t_demo.pth'" seg.err
test -f seg/room_1_head1_mask.png
echo "$(basename "$DEB"): control, contents and the unpacked t4t are right"
