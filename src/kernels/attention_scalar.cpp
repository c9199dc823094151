// Fused attention in plain C++: the same blocked algorithm for any CPU (the compiler may still
// vectorise it with the baseline instruction set).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <new>

#include "kernels/attention_internal.h"

namespace t4t::kernels::detail {
namespace {

struct Vec {
  using Reg = float;
  static constexpr int kWidth = 1;
  static inline Reg zero() { return 0.0f; }
  static inline Reg set1(float x) { return x; }
  static inline Reg load(const float* p) { return *p; }
  static inline void store(float* p, Reg v) { *p = v; }
  static inline Reg fmadd(Reg a, Reg b, Reg c) { return a * b + c; }
  static inline Reg mul(Reg a, Reg b) { return a * b; }
  static inline Reg add(Reg a, Reg b) { return a + b; }
  static inline Reg sub(Reg a, Reg b) { return a - b; }
  static inline Reg max(Reg a, Reg b) { return a > b ? a : b; }
  static inline float reduce_max(Reg v) { return v; }
  static inline float reduce_add(Reg v) { return v; }
  static inline Reg exp2(Reg x) { return std::exp2(x); }
};

constexpr int kQkRows = 4;
constexpr int kQkVecs = 4;
constexpr int kPvVecs = 4;
constexpr int pv_rows(int nv) { return 4; }
constexpr int kRowQuantum = 4;
constexpr int kTileRows = 48;
constexpr int kKeyBlock = 256;

#include "kernels/attention_kernel_inl.h"

}  // namespace

void attention_scalar_f32(const AttentionProblem& problem) { run_attention(problem); }

}  // namespace t4t::kernels::detail
