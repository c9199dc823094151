// Fused attention with bfloat16 matrix products (AVX512-BF16 vdpbf16ps: pairs of bf16 products
// accumulated in float32), the softmax in float32. q, k, v and the probabilities are rounded to
// bfloat16 (8 bits of mantissa), so results differ from float32 by ~1e-2: an inference mode.
// Same blocking as attention_kernel_inl.h; the layouts interleave pairs along the reduced dim:
//   keys   [Mpad/32][dp/2][32 keys][2]  (pairs of channels)  -> score tile over 32 keys
//   values [Mpad/2][dp][2]              (pairs of keys)      -> value tile over 16 channels
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>

#include <immintrin.h>

#include "kernels/attention_internal.h"

#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace t4t::kernels::detail {
namespace {

#pragma GCC push_options
#pragma GCC target("avx512f,avx512bw,avx512dq,avx512vl,avx512bf16,fma")

inline int64_t round_up(int64_t x, int64_t m) { return (x + m - 1) / m * m; }

template <class T>
class AlignedArray {
 public:
  explicit AlignedArray(int64_t n) {
    const size_t bytes = static_cast<size_t>(round_up((n > 0 ? n : 1) * sizeof(T), 64));
    data_ = static_cast<T*>(std::aligned_alloc(64, bytes));
    if (!data_) throw std::bad_alloc();
  }
  ~AlignedArray() { std::free(data_); }
  AlignedArray(const AlignedArray&) = delete;
  AlignedArray& operator=(const AlignedArray&) = delete;
  T* get() const { return data_; }

 private:
  T* data_ = nullptr;
};

// float -> bfloat16, round to nearest even (inputs are finite here)
inline uint16_t to_bf16(float x) {
  uint32_t bits;
  std::memcpy(&bits, &x, 4);
  bits += 0x7fffu + ((bits >> 16) & 1u);
  return static_cast<uint16_t>(bits >> 16);
}

inline float to_float(float x) { return x; }
inline float to_float(uint16_t x) {
  const uint32_t bits = static_cast<uint32_t>(x) << 16;
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}
inline void store_as(float* p, float x) { *p = x; }
inline void store_as(uint16_t* p, float x) { *p = to_bf16(x); }

// 2^x for the probabilities, which are rounded to bfloat16 (relative error up to 2^-9) right after:
// a degree-4 polynomial for 2^f on [-0.5, 0.5] (relative error 3.1e-6, fitted on Chebyshev nodes),
// two multiply-adds fewer than the float32 kernel's degree 6.
inline __m512 exp2_ps(__m512 x) {
  x = _mm512_max_ps(_mm512_set1_ps(-125.0f), x);
  const __m512 n = _mm512_roundscale_ps(x, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  const __m512 f = _mm512_sub_ps(x, n);
  __m512 p = _mm512_set1_ps(9.600409235263486e-03f);
  p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(5.591697745691318e-02f));
  p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(2.402371862538657e-01f));
  p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(6.931219847076985e-01f));
  p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(1.0f));
  return _mm512_scalef_ps(p, n);
}

inline __m512 dot_pairs(__m512 acc, __m512i a, __m512i b) {
  return _mm512_dpbf16_ps(acc, (__m512bh)a, (__m512bh)b);
}

inline int32_t load_pair(const uint16_t* p) {
  int32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

constexpr int kRows = 12;        // rows of both register tiles
constexpr int kPanel = 32;       // keys per score tile (2 vectors)
constexpr int kTileRows = 48;    // queries per task
constexpr int kKeyBlock = 256;   // keys per online-softmax block

// S[r][0..32) = sum over channel pairs of Q[r] . K-panel, for kRows rows.
inline void score_tile(const uint16_t* q, int64_t dp, const uint16_t* panel, float* s,
                       int64_t s_stride) {
  __m512 acc[kRows][2];
#pragma GCC unroll 16
  for (int r = 0; r < kRows; ++r) acc[r][0] = acc[r][1] = _mm512_setzero_ps();
  for (int64_t kp = 0; kp < dp / 2; ++kp) {
    const __m512i k0 = _mm512_loadu_si512(panel + kp * 2 * kPanel);
    const __m512i k1 = _mm512_loadu_si512(panel + kp * 2 * kPanel + 32);
#pragma GCC unroll 16
    for (int r = 0; r < kRows; ++r) {
      const __m512i a = _mm512_set1_epi32(load_pair(q + r * dp + 2 * kp));
      acc[r][0] = dot_pairs(acc[r][0], a, k0);
      acc[r][1] = dot_pairs(acc[r][1], a, k1);
    }
  }
#pragma GCC unroll 16
  for (int r = 0; r < kRows; ++r) {
    _mm512_storeu_ps(s + r * s_stride, acc[r][0]);
    _mm512_storeu_ps(s + r * s_stride + 16, acc[r][1]);
  }
}

// O[r][c0..c0+16*NV) = alpha[r] O + sum over key pairs of P[r] . V, for kRows rows.
template <int NV>
inline void value_tile(const uint16_t* p, int64_t p_stride, const uint16_t* v, int64_t dp,
                       int64_t pairs, float* o, int64_t o_stride, const float* alpha,
                       bool first) {
  __m512 acc[kRows][NV];
#pragma GCC unroll 16
  for (int r = 0; r < kRows; ++r) {
    const __m512 a = _mm512_set1_ps(first ? 0.0f : alpha[r]);
#pragma GCC unroll 4
    for (int c = 0; c < NV; ++c)
      acc[r][c] = first ? _mm512_setzero_ps()
                        : _mm512_mul_ps(_mm512_loadu_ps(o + r * o_stride + 16 * c), a);
  }
  for (int64_t jp = 0; jp < pairs; ++jp) {
    __m512i vv[NV];
#pragma GCC unroll 4
    for (int c = 0; c < NV; ++c) vv[c] = _mm512_loadu_si512(v + jp * 2 * dp + 32 * c);
#pragma GCC unroll 16
    for (int r = 0; r < kRows; ++r) {
      const __m512i a = _mm512_set1_epi32(load_pair(p + r * p_stride + 2 * jp));
#pragma GCC unroll 4
      for (int c = 0; c < NV; ++c) acc[r][c] = dot_pairs(acc[r][c], a, vv[c]);
    }
  }
#pragma GCC unroll 16
  for (int r = 0; r < kRows; ++r)
#pragma GCC unroll 4
    for (int c = 0; c < NV; ++c) _mm512_storeu_ps(o + r * o_stride + 16 * c, acc[r][c]);
}

template <class T>
void pack_head(const AttentionProblem& pr, const T* kv, int64_t b, int64_t h, int64_t dp,
               int64_t mpad, uint16_t* kt, uint16_t* vp) {
  const int64_t d = pr.head_dim, m = pr.keys, c = pr.heads * d;
  const T* base = kv + b * pr.kv_batch_stride + h * d;
  for (int64_t j0 = 0; j0 < mpad; j0 += kPanel) {
    uint16_t* panel = kt + (j0 / kPanel) * dp * kPanel;
    for (int64_t jj = 0; jj < kPanel; ++jj) {
      const int64_t j = j0 + jj;
      const T* row = base + j * pr.kv_row_stride;
      for (int64_t k = 0; k < dp; ++k)
        panel[(k / 2) * 2 * kPanel + jj * 2 + (k & 1)] =
            (j < m && k < d) ? to_bf16(to_float(row[k])) : 0;
    }
  }
  for (int64_t j = 0; j < mpad; ++j) {
    const T* row = base + j * pr.kv_row_stride + c;
    uint16_t* dst = vp + (j / 2) * 2 * dp + (j & 1);
    for (int64_t k = 0; k < dp; ++k) dst[2 * k] = (j < m && k < d) ? to_bf16(to_float(row[k])) : 0;
  }
}

template <class T>
void run_attention(const AttentionProblem& pr, const T* q, const T* kv, T* out) {
  const int64_t d = pr.head_dim, n = pr.queries, m = pr.keys, heads = pr.heads;
  if (pr.batch == 0 || n == 0) return;
  const int64_t dp = round_up(d, 16);
  const int64_t mpad = round_up(m, kPanel);
  const int64_t key_block = std::min<int64_t>(kKeyBlock, mpad);
  const int64_t head_elems = mpad * dp * 2;
  const int64_t pairs_bh = pr.batch * heads;
  AlignedArray<uint16_t> packed(pairs_bh * head_elems);
  uint16_t* const packed_ptr = packed.get();
  parallel_tasks(pairs_bh, [&](int64_t begin, int64_t end) {
    for (int64_t bh = begin; bh < end; ++bh) {
      uint16_t* kt = packed_ptr + bh * head_elems;
      pack_head(pr, kv, bh / heads, bh % heads, dp, mpad, kt, kt + mpad * dp);
    }
  });

  const int64_t tiles = (n + kTileRows - 1) / kTileRows;
  const float q_scale = static_cast<float>(static_cast<double>(pr.scale) * 1.4426950408889634);
  parallel_tasks(pairs_bh * tiles, [&](int64_t begin, int64_t end) {
    AlignedArray<uint16_t> q_buf(kTileRows * dp), p_buf(kTileRows * key_block);
    AlignedArray<float> s_buf(kTileRows * key_block), o_buf(kTileRows * dp), stats(kTileRows * 3);
    uint16_t* const qs = q_buf.get();
    uint16_t* const pb = p_buf.get();
    float* const s = s_buf.get();
    float* const o = o_buf.get();
    float* const row_max = stats.get();
    float* const row_sum = row_max + kTileRows;
    float* const alpha = row_sum + kTileRows;
    for (int64_t task = begin; task < end; ++task) {
      const int64_t bh = task / tiles, tile = task % tiles;
      const int64_t b = bh / heads, h = bh % heads;
      const uint16_t* kt = packed_ptr + bh * head_elems;
      const uint16_t* vp = kt + mpad * dp;
      const int64_t n0 = tile * kTileRows;
      const int64_t rows = std::min<int64_t>(kTileRows, n - n0);
      const int64_t rows_c = round_up(rows, kRows);

      for (int64_t r = 0; r < rows_c; ++r) {
        uint16_t* dst = qs + r * dp;
        const T* src = q + b * pr.q_batch_stride + (n0 + r) * pr.q_row_stride + h * d;
        for (int64_t k = 0; k < dp; ++k)
          dst[k] = (r < rows && k < d) ? to_bf16(to_float(src[k]) * q_scale) : 0;
        row_max[r] = -std::numeric_limits<float>::infinity();
        row_sum[r] = 0.0f;
      }

      for (int64_t kb0 = 0; kb0 < m; kb0 += key_block) {
        const int64_t valid = std::min<int64_t>(key_block, m - kb0);
        const int64_t width = round_up(valid, kPanel);
        for (int64_t j0 = 0; j0 < width; j0 += kPanel) {
          const uint16_t* panel = kt + ((kb0 + j0) / kPanel) * dp * kPanel;
          for (int64_t r0 = 0; r0 < rows_c; r0 += kRows)
            score_tile(qs + r0 * dp, dp, panel, s + r0 * key_block + j0, key_block);
        }
        for (int64_t r = 0; r < rows_c; ++r) {
          float* srow = s + r * key_block;
          for (int64_t j = valid; j < width; ++j) srow[j] = -std::numeric_limits<float>::infinity();
          __m512 mx = _mm512_loadu_ps(srow);
          for (int64_t j = 16; j < width; j += 16) mx = _mm512_max_ps(mx, _mm512_loadu_ps(srow + j));
          const float new_max = std::max(row_max[r], _mm512_reduce_max_ps(mx));
          alpha[r] = std::exp2(row_max[r] - new_max);
          row_max[r] = new_max;
          const __m512 sub = _mm512_set1_ps(new_max);
          __m512 sum = _mm512_setzero_ps();
          uint16_t* prow = pb + r * key_block;
          for (int64_t j = 0; j < width; j += 32) {
            const __m512 e0 = exp2_ps(_mm512_sub_ps(_mm512_loadu_ps(srow + j), sub));
            const __m512 e1 = exp2_ps(_mm512_sub_ps(_mm512_loadu_ps(srow + j + 16), sub));
            // the sum uses the probabilities as rounded, so the weights still add up to 1
            const __m512bh pair = _mm512_cvtne2ps_pbh(e1, e0);
            _mm512_storeu_si512(prow + j, (__m512i)pair);
            const __m512i bits = (__m512i)pair;
            const __m512 lo = _mm512_castsi512_ps(_mm512_slli_epi32(bits, 16));
            const __m512 hi = _mm512_castsi512_ps(_mm512_and_si512(bits, _mm512_set1_epi32(-65536)));
            sum = _mm512_add_ps(sum, _mm512_add_ps(lo, hi));
          }
          row_sum[r] = row_sum[r] * alpha[r] + _mm512_reduce_add_ps(sum);
        }
        const int64_t pairs = (valid + 1) / 2;  // an odd tail pairs with a zero value row
        const uint16_t* vblock = vp + kb0 * dp;
        const bool first = kb0 == 0;
        int64_t c0 = 0;
        for (; c0 + 32 <= dp; c0 += 32)
          for (int64_t r0 = 0; r0 < rows_c; r0 += kRows)
            value_tile<2>(pb + r0 * key_block, key_block, vblock + 2 * c0, dp, pairs,
                          o + r0 * dp + c0, dp, alpha + r0, first);
        if (c0 < dp)
          for (int64_t r0 = 0; r0 < rows_c; r0 += kRows)
            value_tile<1>(pb + r0 * key_block, key_block, vblock + 2 * c0, dp, pairs,
                          o + r0 * dp + c0, dp, alpha + r0, first);
      }

      for (int64_t r = 0; r < rows; ++r) {
        const float inv = 1.0f / row_sum[r];
        T* dst = out + b * pr.out_batch_stride + (n0 + r) * pr.out_row_stride + h * d;
        const float* src = o + r * dp;
        for (int64_t k = 0; k < d; ++k) store_as(dst + k, src[k] * inv);
      }
    }
  });
}

#pragma GCC pop_options

}  // namespace

void attention_avx512_bf16(const AttentionProblem& problem) {
  if (problem.q_bf16)
    run_attention(problem, problem.q_bf16, problem.kv_bf16, problem.out_bf16);
  else
    run_attention(problem, problem.q, problem.kv, problem.out);
}

}  // namespace t4t::kernels::detail
