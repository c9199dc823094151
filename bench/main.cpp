// The one main of t4t_bench: every bench/*.cpp registers its benchmarks with BENCHMARK(...).
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
