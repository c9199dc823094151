// Fused attention, AVX-512 (F, BW, DQ, VL) + FMA. Compiled for that instruction set through a
// target pragma (no special compiler flags), called only when the CPU reports it.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <new>

#include <immintrin.h>

// GCC 12 warns about the deliberately undefined registers inside its own reduce intrinsics
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "kernels/attention_internal.h"

namespace t4t::kernels::detail {
namespace {

#pragma GCC push_options
#pragma GCC target("avx512f,avx512bw,avx512dq,avx512vl,fma")

struct Vec {
  using Reg = __m512;
  static constexpr int kWidth = 16;
  static inline Reg zero() { return _mm512_setzero_ps(); }
  static inline Reg set1(float x) { return _mm512_set1_ps(x); }
  static inline Reg load(const float* p) { return _mm512_loadu_ps(p); }
  static inline void store(float* p, Reg v) { _mm512_storeu_ps(p, v); }
  static inline Reg fmadd(Reg a, Reg b, Reg c) { return _mm512_fmadd_ps(a, b, c); }
  static inline Reg mul(Reg a, Reg b) { return _mm512_mul_ps(a, b); }
  static inline Reg add(Reg a, Reg b) { return _mm512_add_ps(a, b); }
  static inline Reg sub(Reg a, Reg b) { return _mm512_sub_ps(a, b); }
  static inline Reg max(Reg a, Reg b) { return _mm512_max_ps(a, b); }
  static inline float reduce_max(Reg v) { return _mm512_reduce_max_ps(v); }
  static inline float reduce_add(Reg v) { return _mm512_reduce_add_ps(v); }
  // 2^x for x <= 0, relative error < 1e-7: 2^round(x) * p(x - round(x)), p a degree-6 fit of
  // 2^f on [-0.5, 0.5]. Below -125 the result is 2^-125 (about 2e-38), which is as good as 0.
  static inline Reg exp2(Reg x) {
    x = _mm512_max_ps(_mm512_set1_ps(-125.0f), x);
    const Reg n = _mm512_roundscale_ps(x, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    const Reg f = _mm512_sub_ps(x, n);
    Reg p = _mm512_set1_ps(1.5461444854736328e-04f);
    p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(1.3400427997112274e-03f));
    p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(9.6180569380521774e-03f));
    p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(5.5503271520137787e-02f));
    p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(2.4022650718688965e-01f));
    p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(6.9314718246459961e-01f));
    p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(1.0f));
    return _mm512_scalef_ps(p, n);
  }
};

// 12 x 32 score tile and 12 x 32 value tile: 24 accumulators of the 32 registers.
constexpr int kQkRows = 12;
constexpr int kQkVecs = 2;
constexpr int kPvVecs = 2;
constexpr int pv_rows(int nv) { return 12; }
constexpr int kRowQuantum = 12;
constexpr int kTileRows = 48;
constexpr int kKeyBlock = 256;

#include "kernels/attention_kernel_inl.h"

#pragma GCC pop_options

}  // namespace

void attention_avx512_f32(const AttentionProblem& problem) { run_attention(problem); }

}  // namespace t4t::kernels::detail
