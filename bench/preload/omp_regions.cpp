// Where the threads of a run wait: an LD_PRELOAD library around libgomp's GOMP_parallel that times
// every parallel region and each thread's share of it, and at exit writes one line per region
// (keyed by its outlined function) with its calls, wall time, the busiest and idlest thread's time,
// and the serial time between regions. Built and run by scripts/omp_regions.sh; not part of t4t
// (outside bench/*.cpp, which t4t_bench is built from: it replaces a libgomp entry point).
//   OMP_REGIONS_DELAY_S  seconds of the run to skip first (set-up, warm-up), default 3
//   OMP_REGIONS_OUT      the file written, default omp_regions.txt
#include <dlfcn.h>
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>

namespace {
double now_us() {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
constexpr int kMaxThreads = 64;
struct Call {
  void (*fn)(void*);
  void* data;
  double start[kMaxThreads], end[kMaxThreads];
};
void trampoline(void* p) {
  auto* c = static_cast<Call*>(p);
  const int t = omp_get_thread_num();
  const bool kept = t >= 0 && t < kMaxThreads;
  if (kept) c->start[t] = now_us();
  c->fn(c->data);
  if (kept) c->end[t] = now_us();
}
struct Region {
  long calls = 0;
  double wall = 0, busiest = 0, idlest = 0;
};
struct State {
  std::mutex mutex;  // regions opened from several threads at once (nested teams) are counted apart
  std::map<void*, Region> regions;
  double first = 0, last_end = 0, serial = 0;
  long calls = 0;
  bool on = false;
};
State& state() {
  static State* s = new State;  // never destroyed: regions may still run while statics go
  return *s;
}
using GompParallel = void (*)(void (*)(void*), void*, unsigned, unsigned);
}  // namespace

extern "C" void GOMP_parallel(void (*fn)(void*), void* data, unsigned threads, unsigned flags) {
  static const auto real = reinterpret_cast<GompParallel>(dlsym(RTLD_NEXT, "GOMP_parallel"));
  static const double started = now_us();
  static const double delay = std::getenv("OMP_REGIONS_DELAY_S") ? std::atof(std::getenv("OMP_REGIONS_DELAY_S")) : 3.0;
  State& s = state();
  if (!s.on && now_us() - started < delay * 1e6) return real(fn, data, threads, flags);
  const int team = threads == 0 ? omp_get_max_threads() : static_cast<int>(threads);
  Call c{fn, data, {}, {}};
  const double a = now_us();
  real(trampoline, &c, threads, flags);
  const double b = now_us();
  double busiest = 0, idlest = 1e300;
  for (int t = 0; t < team && t < kMaxThreads; ++t) {
    const double d = c.end[t] - c.start[t];
    busiest = d > busiest ? d : busiest;
    idlest = d < idlest ? d : idlest;
  }
  std::lock_guard<std::mutex> lock(s.mutex);
  if (!s.on) s.on = true, s.first = a;
  else s.serial += a - s.last_end;
  s.last_end = b;
  ++s.calls;
  Region& r = s.regions[reinterpret_cast<void*>(fn)];
  ++r.calls;
  r.wall += b - a;
  r.busiest += busiest;
  r.idlest += team > 1 ? idlest : busiest;
}

__attribute__((destructor)) static void write_regions() {
  State& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  if (!s.on) return;
  const char* path = std::getenv("OMP_REGIONS_OUT") ? std::getenv("OMP_REGIONS_OUT") : "omp_regions.txt";
  FILE* f = std::fopen(path, "w");
  if (!f) return;
  std::fprintf(f, "span_us %.0f regions %ld serial_us %.0f\n", s.last_end - s.first, s.calls, s.serial);
  for (const auto& [fn, r] : s.regions) {
    Dl_info info{};
    const bool found = dladdr(fn, &info) != 0 && info.dli_fname;
    const auto offset = found ? reinterpret_cast<const char*>(fn) - static_cast<const char*>(info.dli_fbase) : 0;
    std::fprintf(f, "%s 0x%lx calls %ld wall_us %.0f busiest_us %.0f idlest_us %.0f\n", found ? info.dli_fname : "?",
                 static_cast<unsigned long>(offset), r.calls, r.wall, r.busiest, r.idlest);
  }
  std::fclose(f);
}
