#!/usr/bin/env bash
# Where the threads of a t4t run wait (speed work, issue 41): times every OpenMP parallel region of
# the run and each thread's share of it, and prints per frame: the serial time between regions, the
# time one thread waits for another at a region's end (busiest - idlest), fork and join (wall -
# busiest), and a table of the regions by wall time, each named by its function (addr2line).
# Usage: scripts/omp_regions.sh [BUILD_DIR] [-- t4t bench options]
#   e.g. scripts/omp_regions.sh build -- --dtype bfloat16 --size 256x256 --threads 2 --runs 400
# Environment: DELAY_S (seconds of the run skipped first, default 3).
set -euo pipefail
B=${1:-build}
shift $(($# > 0 ? 1 : 0))
[ "${1:-}" = "--" ] && shift
ARGS=("$@")
[ ${#ARGS[@]} -eq 0 ] && ARGS=(--dtype bfloat16 --size 256x256 --threads 2 --runs 400)
[ -x "$B/t4t" ] || { echo "no $B/t4t (build it first)" >&2; exit 1; }
W=$(mktemp -d /tmp/t4t-omp-regions.XXXXXX)
trap 'rm -rf "$W"' EXIT
g++ -O2 -shared -fPIC -fopenmp "$(dirname "$0")/../bench/preload/omp_regions.cpp" -o "$W/omp_regions.so" -ldl
out=$(OMP_REGIONS_DELAY_S=${DELAY_S:-3} OMP_REGIONS_OUT="$W/regions.txt" LD_PRELOAD="$W/omp_regions.so" \
  "$B/t4t" bench "${ARGS[@]}")
echo "$out" | grep -E '^\| (path|t4t)' >&2 || true
python3 - "$W/regions.txt" <<'PY'
import subprocess, sys
lines = open(sys.argv[1]).read().split("\n")
head = lines[0].split()
span, calls, serial = float(head[1]), int(head[3]), float(head[5])
rows = []
for l in lines[1:]:
    if not l.strip(): continue
    p = l.split()
    lib, off = p[0], p[1]
    name = "?"
    if lib != "?":
        try:
            name = subprocess.run(["addr2line", "-f", "-C", "-e", lib, off], capture_output=True, text=True).stdout.split("\n")[0]
        except OSError: pass
    if "libdnnl" in lib: name = "oneDNN's primitives (the products)"  # one region for all; its library has no symbols
    if name in ("??", ""): name = lib.rsplit("/", 1)[-1] + " " + off
    rows.append((name, int(p[3]), float(p[5]), float(p[7]), float(p[9])))
# the least-called region runs once a frame (the heads side by side): its count is the frames'
frames = min((r[1] for r in rows), default=1)
wall = sum(r[2] for r in rows); wait = sum(r[3] - r[4] for r in rows); fork = sum(r[2] - r[3] for r in rows)
print(f"{calls} regions over {span / 1e3:.0f} ms, about {frames} frames (the least-called region's count):")
print(f"per frame: {span / frames:.0f} us; serial between regions {serial / frames:.0f} us; in regions {wall / frames:.0f} us, "
      f"of which a thread waiting for another {wait / frames:.0f} us, fork and join {fork / frames:.0f} us\n")
print("| region (its function) | calls a frame | wall us | busiest thread us | idlest thread us |")
print("|---|---:|---:|---:|---:|")
for name, n, w, busy, idle in sorted(rows, key=lambda r: -r[2]):
    print(f"| {name[:90]} | {n / frames:.1f} | {w / frames:.0f} | {busy / frames:.0f} | {idle / frames:.0f} |")
PY
