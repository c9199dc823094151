// Fused attention, AVX2 + FMA: the fallback for CPUs without AVX-512. Compiled for that
// instruction set through a target pragma, called only when the CPU reports it.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <new>

#include <immintrin.h>

#include "kernels/attention_internal.h"

namespace t4t::kernels::detail {
namespace {

#pragma GCC push_options
#pragma GCC target("avx2,fma")

struct Vec {
  using Reg = __m256;
  static constexpr int kWidth = 8;
  static inline Reg zero() { return _mm256_setzero_ps(); }
  static inline Reg set1(float x) { return _mm256_set1_ps(x); }
  static inline Reg load(const float* p) { return _mm256_loadu_ps(p); }
  static inline void store(float* p, Reg v) { _mm256_storeu_ps(p, v); }
  static inline Reg fmadd(Reg a, Reg b, Reg c) { return _mm256_fmadd_ps(a, b, c); }
  static inline Reg mul(Reg a, Reg b) { return _mm256_mul_ps(a, b); }
  static inline Reg add(Reg a, Reg b) { return _mm256_add_ps(a, b); }
  static inline Reg sub(Reg a, Reg b) { return _mm256_sub_ps(a, b); }
  static inline Reg max(Reg a, Reg b) { return _mm256_max_ps(a, b); }
  static inline float reduce_max(Reg v) {
    __m128 m = _mm_max_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
    m = _mm_max_ps(m, _mm_movehl_ps(m, m));
    m = _mm_max_ss(m, _mm_shuffle_ps(m, m, 1));
    return _mm_cvtss_f32(m);
  }
  static inline float reduce_add(Reg v) {
    __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
    s = _mm_add_ps(s, _mm_movehl_ps(s, s));
    s = _mm_add_ss(s, _mm_shuffle_ps(s, s, 1));
    return _mm_cvtss_f32(s);
  }
  // 2^x for x <= 0 (see the AVX-512 version); 2^n is built in the exponent bits.
  static inline Reg exp2(Reg x) {
    x = _mm256_max_ps(_mm256_set1_ps(-125.0f), x);
    const Reg n = _mm256_round_ps(x, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    const Reg f = _mm256_sub_ps(x, n);
    Reg p = _mm256_set1_ps(1.5461444854736328e-04f);
    p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(1.3400427997112274e-03f));
    p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(9.6180569380521774e-03f));
    p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(5.5503271520137787e-02f));
    p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(2.4022650718688965e-01f));
    p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(6.9314718246459961e-01f));
    p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(1.0f));
    const __m256i bits = _mm256_slli_epi32(
        _mm256_add_epi32(_mm256_cvtps_epi32(n), _mm256_set1_epi32(127)), 23);
    return _mm256_mul_ps(p, _mm256_castsi256_ps(bits));
  }
};

// 6 x 16 tiles: 12 accumulators of the 16 registers.
constexpr int kQkRows = 6;
constexpr int kQkVecs = 2;
constexpr int kPvVecs = 2;
constexpr int pv_rows(int nv) { return 6; }
constexpr int kRowQuantum = 6;
constexpr int kTileRows = 48;
constexpr int kKeyBlock = 256;

#include "kernels/attention_kernel_inl.h"

#pragma GCC pop_options

}  // namespace

void attention_avx2_f32(const AttentionProblem& problem) { run_attention(problem); }

}  // namespace t4t::kernels::detail
