#!/usr/bin/env bash
# The speed table of the README: t4t against the eager reference (the PyTorch reference's own op
# sequence in ATen), side by side in one process, at 512x512 and 256x256, float32, batch 1.
#   same BLAS:        the eager path on the OpenMP OpenBLAS that t4t loads through its RPATH;
#   system default:   the eager path as Debian's libtorch runs it out of the box: the pthread
#                     OpenBLAS that update-alternatives selects (preloaded here, since t4t's RPATH
#                     would otherwise pick the OpenMP one). t4t's own path hardly touches the BLAS
#                     (fused attention, oneDNN matmuls and convolutions), so it is timed in the same run.
# Usage: scripts/bench_vs_eager.sh [BUILD_DIR] [RUNS]
set -euo pipefail
BUILD=${1:-build}
RUNS=${2:-40}
ARCH=$(gcc -print-multiarch 2>/dev/null || echo x86_64-linux-gnu)
PTHREAD=/usr/lib/$ARCH/openblas-pthread
for size in 512x512 256x256; do
  echo "### $size, same BLAS (OpenMP OpenBLAS)"
  "$BUILD/t4t" bench --model pvt_tiny --classes 12,13 --random-weights --size "$size" --runs "$RUNS" --warmup 3 --threads 2 --baseline
  echo "### $size, the system's default BLAS (pthread OpenBLAS)"
  LD_PRELOAD="$PTHREAD/libblas.so.3 $PTHREAD/libopenblas.so.0 $PTHREAD/liblapack.so.3" \
    "$BUILD/t4t" bench --model pvt_tiny --classes 12,13 --random-weights --size "$size" --runs "$RUNS" --warmup 3 --threads 2 --baseline
done
