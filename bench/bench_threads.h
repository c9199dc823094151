#pragma once
// The thread count of every t4t_bench benchmark: T4T_BENCH_THREADS, default 2 (this project's machine).
#include <cstdlib>

inline int bench_threads() {
  const char* env = std::getenv("T4T_BENCH_THREADS");
  return env && *env ? std::atoi(env) : 2;
}
