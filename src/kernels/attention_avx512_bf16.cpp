// Fused attention with bfloat16 matrix products (AVX512-BF16 vdpbf16ps: pairs of bf16 products
// accumulated in float32), the softmax in float32. q, k, v and the probabilities are rounded to
// bfloat16 (8 bits of mantissa), so results differ from float32 by ~1e-2: an inference mode.
//
// The softmax needs an offset per query that no score exceeds. Instead of each row's running
// maximum (scores stored, a pass for the maximum, rescaling the sums as it grows), the kernel takes
// a bound known before the products: |q| * max_j |k_j| >= q . k_j (Cauchy-Schwarz). The
// probabilities 2^(q.k - bound) are then made in the score tile's registers, straight from its
// accumulators, with no pass over stored scores and no rescaling. Where the bound is far above the
// true maximum, the probabilities would lose range (bfloat16 and float32 flush under 2^-126): a
// row whose sum falls under 2^-96 (or is not finite) is computed again the usual way, with the
// running maximum (online softmax), so the result never depends on how tight the bound was.
//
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
#include <vector>

#include <immintrin.h>

#include "kernels/attention_internal.h"

#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"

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
#define T4T_BF16_NATIVE 1  // this file is compiled for, and run on, AVX512-BF16 only
#include "kernels/bf16_avx512_inl.h"
#undef T4T_BF16_NATIVE

// 16-lane loads and stores of the query packing and the output, for either tensor type
inline __m512 load_floats(const float* p, __mmask16 m) { return _mm512_maskz_loadu_ps(m, p); }
inline __m512 load_floats(const uint16_t* p, __mmask16 m) { return load_bf16(p, m); }
inline void store_floats(float* p, __m512 x, __mmask16 m) { _mm512_mask_storeu_ps(p, m, x); }
inline void store_floats(uint16_t* p, __m512 x, __mmask16 m) { store_bf16(p, x, m); }

// 2^x for the probabilities, which are rounded to bfloat16 (relative error up to 2^-9) right after:
// a degree-3 polynomial for 2^f on [-0.5, 0.5] (relative error 7.5e-5, fitted for the relative
// error on Chebyshev nodes), three multiply-adds fewer than the float32 kernel's degree 6. x is
// finite or NaN here (scalef gives 0 for any large negative n); -inf would give NaN.
inline __m512 exp2_ps(__m512 x) {
  const __m512 n = _mm512_roundscale_ps(x, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  const __m512 f = _mm512_sub_ps(x, n);
  __m512 p = _mm512_set1_ps(0.05517166713926362f);
  p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(0.24261112204764668f));
  p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(0.6932609858149104f));
  p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(0.9999280735573232f));
  return _mm512_scalef_ps(p, n);
}

inline __m512 dot_pairs(__m512 acc, __m512i a, __m512i b) {
  return _mm512_dpbf16_ps(acc, (__m512bh)a, (__m512bh)b);
}

constexpr int kRows = 12;        // rows of both register tiles
constexpr int kPanel = 32;       // keys per score tile (2 vectors)
constexpr int kTileRows = 48;    // queries per task
constexpr int kKeyBlock = 512;   // keys per block (probabilities kept for the value tile)
// a row whose probabilities add up to less than this is computed again with its running maximum
constexpr float kMinSum = 0x1p-96f;

// acc + the sums of four products of a's unsigned bytes by b's signed bytes, per int32 lane
// (AVX512-VNNI's vpdpbusd; the int8 kernel below runs only where the CPU has it). GCC 12 keeps a copy
// of every accumulator around its builtin (the register tiles then spill to the stack), so the
// instruction is written here with the accumulator tied to the result.
inline __m512i dot_quads(__m512i acc, __m512i a, __m512i b) {
  asm("vpdpbusd %2, %1, %0" : "+v"(acc) : "v"(a), "vm"(b));
  return acc;
}
struct PairDot {  // bfloat16 pairs, float32 sums
  __m512 operator()(__m512 acc, __m512i a, __m512i b) const { return dot_pairs(acc, a, b); }
};
struct QuadDot {  // unsigned by signed byte quads, int32 sums
  __m512i operator()(__m512i acc, __m512i a, __m512i b) const { return dot_quads(acc, a, b); }
};

// The register tiles' products, for both kernels and both products: acc[r][c] += the sum over
// `groups` groups of the reduced dimension (32 bits each: a pair of bfloat16 or a quad of bytes) of
// row r's group of A, broadcast, dotted with B's vector c of that group, for kRows rows and NV
// vectors. Addresses in bytes: row r's group g of A at a + r * a_row + 4 g; B's group g, vector c at
// b + g * b_group + 64 c.
template <int NV, class Acc, class Dot>
inline void group_products(const void* a, int64_t a_row, const void* b, int64_t b_group, int64_t groups,
                           Acc (&acc)[kRows][NV], Dot dot) {
  const auto* pa = static_cast<const uint8_t*>(a);
  const auto* pb = static_cast<const uint8_t*>(b);
  for (int64_t g = 0; g < groups; ++g) {
    __m512i vv[NV];
#pragma GCC unroll 4
    for (int c = 0; c < NV; ++c) vv[c] = _mm512_loadu_si512(pb + g * b_group + 64 * c);
#pragma GCC unroll 16
    for (int r = 0; r < kRows; ++r) {
      int32_t bits;
      std::memcpy(&bits, pa + r * a_row + 4 * g, 4);
      const __m512i x = _mm512_set1_epi32(bits);
#pragma GCC unroll 4
      for (int c = 0; c < NV; ++c) acc[r][c] = dot(acc[r][c], x, vv[c]);
    }
  }
}

// acc[r][0..2) += sum over channel pairs of Q[r] . K-panel (32 keys), for kRows rows.
inline void score_products(const uint16_t* q, int64_t dp, const uint16_t* panel, __m512 (&acc)[kRows][2]) {
  group_products(q, 2 * dp, panel, 4 * kPanel, dp / 2, acc, PairDot{});
}

// S[r][0..32) = sum over channel pairs of Q[r] . K-panel, for kRows rows (-inf past the valid keys:
// m0, m1 are the valid lanes of the two vectors); mx[r] (16 lanes) takes their running max.
inline void score_tile(const uint16_t* q, int64_t dp, const uint16_t* panel, float* s,
                       int64_t s_stride, float* mx, __mmask16 m0, __mmask16 m1) {
  __m512 acc[kRows][2];
#pragma GCC unroll 16
  for (int r = 0; r < kRows; ++r) acc[r][0] = acc[r][1] = _mm512_setzero_ps();
  score_products(q, dp, panel, acc);
  const __m512 pad = _mm512_set1_ps(-std::numeric_limits<float>::infinity());
#pragma GCC unroll 16
  for (int r = 0; r < kRows; ++r) {
    const __m512 a0 = _mm512_mask_mov_ps(pad, m0, acc[r][0]);
    const __m512 a1 = _mm512_mask_mov_ps(pad, m1, acc[r][1]);
    _mm512_storeu_ps(s + r * s_stride, a0);
    _mm512_storeu_ps(s + r * s_stride + 16, a1);
    _mm512_storeu_ps(mx + 16 * r, _mm512_max_ps(_mm512_loadu_ps(mx + 16 * r), _mm512_max_ps(a0, a1)));
  }
}

// P[r][0..32) = 2^(Q[r] . K-panel - bound[r]) as bfloat16 (lanes past the valid keys 0) for kRows
// rows; sums[r] (16 lanes) adds up the probabilities as rounded, so the weights add up to 1.
template <bool kMasked>
inline void score_exp_tile(const uint16_t* q, int64_t dp, const uint16_t* panel, const float* bound,
                           uint16_t* p, int64_t p_stride, float* sums, __mmask16 m0, __mmask16 m1) {
  __m512 acc[kRows][2];
#pragma GCC unroll 16
  for (int r = 0; r < kRows; ++r) acc[r][0] = acc[r][1] = _mm512_set1_ps(-bound[r]);
  score_products(q, dp, panel, acc);
  const __m512i high = _mm512_set1_epi32(-65536);
#pragma GCC unroll 16
  for (int r = 0; r < kRows; ++r) {
    __m512 e0 = exp2_ps(acc[r][0]), e1 = exp2_ps(acc[r][1]);
    if (kMasked) {
      e0 = _mm512_maskz_mov_ps(m0, e0);
      e1 = _mm512_maskz_mov_ps(m1, e1);
    }
    const __m512i bits = (__m512i)_mm512_cvtne2ps_pbh(e1, e0);
    _mm512_storeu_si512(p + r * p_stride, bits);
    const __m512 lo = _mm512_castsi512_ps(_mm512_slli_epi32(bits, 16));
    const __m512 hi = _mm512_castsi512_ps(_mm512_and_si512(bits, high));
    _mm512_storeu_ps(sums + 16 * r, _mm512_add_ps(_mm512_loadu_ps(sums + 16 * r), _mm512_add_ps(lo, hi)));
  }
}

// O[r][c0..c0+16*NV) = alpha[r] O (O without alpha) + sum over key pairs of P[r] . V, for kRows
// rows.
template <int NV>
inline void value_tile(const uint16_t* p, int64_t p_stride, const uint16_t* v, int64_t dp,
                       int64_t pairs, float* o, int64_t o_stride, const float* alpha,
                       bool first) {
  __m512 acc[kRows][NV];
#pragma GCC unroll 16
  for (int r = 0; r < kRows; ++r) {
#pragma GCC unroll 4
    for (int c = 0; c < NV; ++c) {
      if (first) {
        acc[r][c] = _mm512_setzero_ps();
      } else {
        acc[r][c] = _mm512_loadu_ps(o + r * o_stride + 16 * c);
        if (alpha) acc[r][c] = _mm512_mul_ps(acc[r][c], _mm512_set1_ps(alpha[r]));
      }
    }
  }
  group_products(p, 2 * p_stride, v, 4 * dp, pairs, acc, PairDot{});
#pragma GCC unroll 16
  for (int r = 0; r < kRows; ++r)
#pragma GCC unroll 4
    for (int c = 0; c < NV; ++c) _mm512_storeu_ps(o + r * o_stride + 16 * c, acc[r][c]);
}

// 16 values (the lanes of m; the others 0) as bfloat16 bits in the low halves of 32-bit lanes:
// float32 rounded as to_bf16 rounds, bfloat16 as it is.
inline __m512i bf16_bits(const float* p, __mmask16 m) { return round_to_bf16(_mm512_maskz_loadu_ps(m, p)); }
inline __m512i bf16_bits(const uint16_t* p, __mmask16 m) {
  return _mm512_cvtepu16_epi32(_mm256_maskz_loadu_epi16(m, p));
}

// Packs one head's keys and values; returns the largest squared norm of a key as rounded.
template <class T>
float pack_head(const AttentionProblem& pr, const T* kv, int64_t b, int64_t h, int64_t dp,
                int64_t mpad, uint16_t* kt, uint16_t* vp) {
  const int64_t d = pr.head_dim, m = pr.keys, c = pr.heads * d;
  const T* base = kv + b * pr.kv_batch_stride + h * d;
  float max_norm2 = 0.0f;
  // keys: a pair of channels (32 bits) every 2 * kPanel values of the key's panel
  for (int64_t j = 0; j < mpad; ++j) {
    uint16_t* panel = kt + (j / kPanel) * dp * kPanel + (j % kPanel) * 2;
    const T* row = base + j * pr.kv_row_stride;
    __m512 norm2 = _mm512_setzero_ps();
    for (int64_t k = 0; k < dp; k += 16) {
      const __m512i bits = j < m ? bf16_bits(row + k, lanes_below(d - k)) : _mm512_setzero_si512();
      const __m512 rounded = _mm512_castsi512_ps(_mm512_slli_epi32(bits, 16));
      norm2 = _mm512_fmadd_ps(rounded, rounded, norm2);
      alignas(32) uint32_t pairs[8];
      _mm256_store_si256(reinterpret_cast<__m256i*>(pairs), _mm512_cvtepi32_epi16(bits));
      for (int i = 0; i < 8; ++i) std::memcpy(panel + (k / 2 + i) * 2 * kPanel, &pairs[i], 4);
    }
    // NaN propagates (a NaN bound sends every row to the running-maximum path)
    const float n2 = _mm512_reduce_add_ps(norm2);
    if (!(n2 <= max_norm2)) max_norm2 = n2;
  }
  // values: two keys' values side by side per channel
  for (int64_t j = 0; j < mpad; j += 2) {
    const T* row0 = base + j * pr.kv_row_stride + c;
    const T* row1 = row0 + pr.kv_row_stride;
    uint16_t* dst = vp + (j / 2) * 2 * dp;
    for (int64_t k = 0; k < dp; k += 16) {
      const __mmask16 lanes = lanes_below(d - k);
      const __m512i lo = j < m ? bf16_bits(row0 + k, lanes) : _mm512_setzero_si512();
      const __m512i hi = j + 1 < m ? bf16_bits(row1 + k, lanes) : _mm512_setzero_si512();
      _mm512_storeu_si512(dst + 2 * k, _mm512_or_si512(lo, _mm512_slli_epi32(hi, 16)));
    }
  }
  return max_norm2;
}

// Scratch of one task (kTileRows queries of one head).
struct TileBuffers {
  explicit TileBuffers(int64_t dp, int64_t key_block)
      : q(kTileRows * dp), p(kTileRows * key_block), s(kTileRows * key_block), o(kTileRows * dp),
        sums(kTileRows * 16), stats(kTileRows * 4) {}
  AlignedArray<uint16_t> q, p;
  AlignedArray<float> s, o, sums, stats;
};

// The rows' masks of valid keys in the panel at j0 of a block with `valid` keys.
inline void panel_masks(int64_t valid, int64_t j0, __mmask16* m0, __mmask16* m1) {
  const int64_t left = valid - j0;
  *m0 = left >= 16 ? 0xffff : static_cast<__mmask16>((1u << left) - 1);
  *m1 = left >= 32 ? 0xffff
                   : left <= 16 ? 0 : static_cast<__mmask16>((1u << (left - 16)) - 1);
}

// O = P . V over one block of keys for rows_c rows (P in buf.p), accumulated onto O unless first.
inline void value_block(const uint16_t* pb, int64_t key_block, const uint16_t* vblock, int64_t dp,
                        int64_t pairs, float* o, int64_t rows_c, const float* alpha, bool first) {
  int64_t c0 = 0;
  for (; c0 + 32 <= dp; c0 += 32)
    for (int64_t r0 = 0; r0 < rows_c; r0 += kRows)
      value_tile<2>(pb + r0 * key_block, key_block, vblock + 2 * c0, dp, pairs, o + r0 * dp + c0,
                    dp, alpha ? alpha + r0 : nullptr, first);
  if (c0 < dp)
    for (int64_t r0 = 0; r0 < rows_c; r0 += kRows)
      value_tile<1>(pb + r0 * key_block, key_block, vblock + 2 * c0, dp, pairs, o + r0 * dp + c0,
                    dp, alpha ? alpha + r0 : nullptr, first);
}

// The tile with each row's running maximum: scores stored, the maximum taken, the sums and
// outputs rescaled as it grows. Leaves the unnormalised outputs in buf.o, the sums in row_sum.
void online_tile(const uint16_t* qs, const uint16_t* kt, const uint16_t* vp, int64_t dp,
                 int64_t m, int64_t key_block, int64_t rows_c, TileBuffers& buf, float* row_sum) {
  uint16_t* const pb = buf.p.get();
  float* const s = buf.s.get();
  float* const mxb = buf.sums.get();
  float* const row_max = buf.stats.get() + 2 * kTileRows;
  float* const alpha = row_max + kTileRows;
  for (int64_t r = 0; r < rows_c; ++r) {
    row_max[r] = -std::numeric_limits<float>::infinity();
    row_sum[r] = 0.0f;
  }
  for (int64_t kb0 = 0; kb0 < m; kb0 += key_block) {
    const int64_t valid = std::min<int64_t>(key_block, m - kb0);
    const int64_t width = round_up(valid, kPanel);
    for (int64_t r = 0; r < rows_c * 16; r += 16)
      _mm512_storeu_ps(mxb + r, _mm512_set1_ps(-std::numeric_limits<float>::infinity()));
    for (int64_t j0 = 0; j0 < width; j0 += kPanel) {
      const uint16_t* panel = kt + ((kb0 + j0) / kPanel) * dp * kPanel;
      __mmask16 m0, m1;
      panel_masks(valid, j0, &m0, &m1);
      for (int64_t r0 = 0; r0 < rows_c; r0 += kRows)
        score_tile(qs + r0 * dp, dp, panel, s + r0 * key_block + j0, key_block, mxb + 16 * r0,
                   m0, m1);
    }
    for (int64_t r = 0; r < rows_c; ++r) {
      const float* srow = s + r * key_block;
      const float new_max =
          std::max(row_max[r], _mm512_reduce_max_ps(_mm512_loadu_ps(mxb + 16 * r)));
      alpha[r] = std::exp2(row_max[r] - new_max);
      row_max[r] = new_max;
      const __m512 sub = _mm512_set1_ps(new_max);
      // the padding's -inf (and any score far under the maximum) clamped to 2^-125
      const __m512 low = _mm512_set1_ps(-125.0f);
      __m512 sum = _mm512_setzero_ps();
      uint16_t* prow = pb + r * key_block;
      for (int64_t j = 0; j < width; j += 32) {
        const __m512 e0 = exp2_ps(_mm512_max_ps(low, _mm512_sub_ps(_mm512_loadu_ps(srow + j), sub)));
        const __m512 e1 =
            exp2_ps(_mm512_max_ps(low, _mm512_sub_ps(_mm512_loadu_ps(srow + j + 16), sub)));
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
    // an odd tail pairs with a zero value row
    value_block(pb, key_block, vp + kb0 * dp, dp, (valid + 1) / 2, buf.o.get(), rows_c, alpha,
                kb0 == 0);
  }
}

// The tile with the bound as every row's offset (see the top). Returns false where a row's sum is
// under kMinSum or not finite: then the caller runs online_tile.
bool bounded_tile(const uint16_t* qs, const uint16_t* kt, const uint16_t* vp, int64_t dp, int64_t m,
                  int64_t key_block, int64_t rows, int64_t rows_c, const float* bound,
                  TileBuffers& buf, float* row_sum) {
  uint16_t* const pb = buf.p.get();
  float* const sums = buf.sums.get();
  for (int64_t r = 0; r < rows_c * 16; r += 16) _mm512_storeu_ps(sums + r, _mm512_setzero_ps());
  for (int64_t kb0 = 0; kb0 < m; kb0 += key_block) {
    const int64_t valid = std::min<int64_t>(key_block, m - kb0);
    const int64_t width = round_up(valid, kPanel);
    for (int64_t j0 = 0; j0 < width; j0 += kPanel) {
      const uint16_t* panel = kt + ((kb0 + j0) / kPanel) * dp * kPanel;
      if (j0 + kPanel <= valid) {
        for (int64_t r0 = 0; r0 < rows_c; r0 += kRows)
          score_exp_tile<false>(qs + r0 * dp, dp, panel, bound + r0, pb + r0 * key_block + j0,
                                key_block, sums + 16 * r0, 0, 0);
      } else {
        __mmask16 m0, m1;
        panel_masks(valid, j0, &m0, &m1);
        for (int64_t r0 = 0; r0 < rows_c; r0 += kRows)
          score_exp_tile<true>(qs + r0 * dp, dp, panel, bound + r0, pb + r0 * key_block + j0,
                               key_block, sums + 16 * r0, m0, m1);
      }
    }
    value_block(pb, key_block, vp + kb0 * dp, dp, (valid + 1) / 2, buf.o.get(), rows_c, nullptr,
                kb0 == 0);
  }
  bool ok = true;
  for (int64_t r = 0; r < rows; ++r) {
    row_sum[r] = _mm512_reduce_add_ps(_mm512_loadu_ps(sums + 16 * r));
    if (!(row_sum[r] >= kMinSum && row_sum[r] <= std::numeric_limits<float>::max())) ok = false;
  }
  return ok;
}

// The rows of one task: kTileRows queries (from n0; `rows` of them real, rows_c with the padding to
// whole register tiles) of one (batch b, head h).
struct TaskRows {
  int64_t b, h, n0, rows, rows_c;
};
inline TaskRows task_rows(const AttentionProblem& pr, int64_t task, int64_t tiles) {
  const int64_t bh = task / tiles, n0 = (task % tiles) * kTileRows;
  const int64_t rows = std::min<int64_t>(kTileRows, pr.queries - n0);
  return {bh / pr.heads, bh % pr.heads, n0, rows, round_up(rows, kRows)};
}

// The task's outputs: its rows of o (unnormalised, dp apart) divided by their sums, into out.
template <class T>
void write_rows(const AttentionProblem& pr, const TaskRows& t, const float* o, int64_t dp, const float* row_sum,
                T* out) {
  const int64_t d = pr.head_dim;
  for (int64_t r = 0; r < t.rows; ++r) {
    const __m512 inv = _mm512_set1_ps(1.0f / row_sum[r]);
    T* dst = out + t.b * pr.out_batch_stride + (t.n0 + r) * pr.out_row_stride + t.h * d;
    const float* src = o + r * dp;
    for (int64_t k = 0; k < d; k += 16)
      store_floats(dst + k, _mm512_mul_ps(_mm512_loadu_ps(src + k), inv), lanes_below(d - k));
  }
}

// One task of the bfloat16 kernel: kTileRows queries of one (batch, head) against its packed keys
// and values (kt, vp; key_norm2 the largest squared norm of a key), written to out.
template <class T>
void bf16_task(const AttentionProblem& pr, const T* q, T* out, int64_t task, int64_t tiles, const uint16_t* kt,
               const uint16_t* vp, float key_norm2, int64_t dp, int64_t key_block, TileBuffers& buf) {
  const int64_t d = pr.head_dim, m = pr.keys;
  const float q_scale = static_cast<float>(static_cast<double>(pr.scale) * 1.4426950408889634);
  const __m512 scale_v = _mm512_set1_ps(q_scale);
  uint16_t* const qs = buf.q.get();
  float* const bound = buf.stats.get();
  float* const row_sum = bound + kTileRows;
  const TaskRows t = task_rows(pr, task, tiles);
  const int64_t b = t.b, h = t.h, n0 = t.n0, rows = t.rows, rows_c = t.rows_c;

  for (int64_t r = 0; r < rows_c; ++r) {
    uint16_t* dst = qs + r * dp;
    if (r >= rows) {
      std::memset(dst, 0, dp * sizeof(uint16_t));
      bound[r] = 0.0f;
      continue;
    }
    const T* src = q + b * pr.q_batch_stride + (n0 + r) * pr.q_row_stride + h * d;
    __m512 norm2 = _mm512_setzero_ps();
    for (int64_t k = 0; k < dp; k += 16) {
      const __mmask16 valid = lanes_below(d - k);
      const __m512i x = round_to_bf16(_mm512_mul_ps(load_floats(src + k, valid), scale_v));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + k), _mm512_cvtepi32_epi16(x));
      const __m512 rounded = _mm512_castsi512_ps(_mm512_slli_epi32(x, 16));
      norm2 = _mm512_fmadd_ps(rounded, rounded, norm2);
    }
    // the scale may be negative: |q . k| <= |q| |k| either way
    bound[r] = std::sqrt(_mm512_reduce_add_ps(norm2) * key_norm2);
  }
  if (!bounded_tile(qs, kt, vp, dp, m, key_block, rows, rows_c, bound, buf, row_sum))
    online_tile(qs, kt, vp, dp, m, key_block, rows_c, buf, row_sum);

  write_rows(pr, t, buf.o.get(), dp, row_sum, out);
}

// The bfloat16 layout of every (batch, head): keys and values packed, the keys' largest squared norms.
struct Bf16Packs {
  int64_t dp, mpad, key_block, head_elems;
  AlignedArray<uint16_t> packed;
  AlignedArray<float> key_norm2;
  template <class T>
  Bf16Packs(const AttentionProblem& pr, const T* kv)
      : dp(round_up(pr.head_dim, 16)), mpad(round_up(pr.keys, kPanel)), key_block(std::min<int64_t>(kKeyBlock, mpad)),
        head_elems(mpad * dp * 2), packed(pr.batch * pr.heads * head_elems), key_norm2(pr.batch * pr.heads) {
    parallel_tasks(pr.batch * pr.heads, [&](int64_t begin, int64_t end) {
      for (int64_t bh = begin; bh < end; ++bh)
        key_norm2.get()[bh] = pack_head(pr, kv, bh / pr.heads, bh % pr.heads, dp, mpad, keys(bh), values(bh));
    });
  }
  uint16_t* keys(int64_t bh) const { return packed.get() + bh * head_elems; }
  uint16_t* values(int64_t bh) const { return keys(bh) + mpad * dp; }
};

template <class T>
void run_attention(const AttentionProblem& pr, const T* q, const T* kv, T* out) {
  if (pr.batch == 0 || pr.queries == 0) return;
  const Bf16Packs packs(pr, kv);
  const int64_t tiles = (pr.queries + kTileRows - 1) / kTileRows;
  parallel_tasks(pr.batch * pr.heads * tiles, [&](int64_t begin, int64_t end) {
    TileBuffers buf(packs.dp, packs.key_block);
    for (int64_t task = begin; task < end; ++task) {
      const int64_t bh = task / tiles;
      bf16_task(pr, q, out, task, tiles, packs.keys(bh), packs.values(bh), packs.key_norm2.get()[bh], packs.dp,
                packs.key_block, buf);
    }
  });
}

#pragma GCC pop_options

// ---------------------------------------------------------------------------------------------
// The int8 mode's attention (AVX512-VNNI, vpdpbusd: four products of unsigned by signed bytes
// added to each int32 lane), the softmax in float32. The scales are taken at run time, so nothing
// is calibrated: each query row has its own (max |q| / 127), each key its own, each value channel
// its own, and the probabilities of each row and key block theirs (their largest / 255, unsigned).
// vpdpbusd takes the queries as unsigned bytes, q + 128: the excess, 128 * sum(k), starts each sum
// negative. The offset is the bound |q| max |k| as in the bfloat16 kernel above, computed from the
// quantised values; a task where a row's probabilities underflow (or a value is not finite) is
// computed again by the bfloat16 kernel, so the result never depends on how tight the bound was.
// Layouts (bytes): keys [Mpad/32][dp/4][32 keys][4 channels] (a quad of channels per key) with
// their sums and scales per key; values [Mpad/4][dp][4 keys] with their scales per channel.
#pragma GCC push_options
#pragma GCC target("avx512f,avx512bw,avx512dq,avx512vl,avx512bf16,avx512vnni,fma")

// One (batch, head)'s keys and values in int8.
struct Int8Head {
  int8_t* k = nullptr;        // [Mpad/32][dp/4][32][4]
  int32_t* k_start = nullptr; // [Mpad] -128 * sum of the key's bytes
  float* k_scale = nullptr;   // [Mpad] (0 past the keys)
  int8_t* v = nullptr;        // [Mpad/4][dp][4]
  float* v_scale = nullptr;   // [dp]
};

// Lanes of x that are NaN or infinite.
inline __mmask16 not_finite(__m512 x) { return _mm512_fpclass_ps_mask(x, 0x99); }

// amax with |x|'s finite lanes; finite cleared where a lane is not.
inline __m512 finite_abs_max(__m512 amax, __m512 x, bool& finite) {
  const __mmask16 bad = not_finite(x);
  if (bad) finite = false;
  return _mm512_mask_max_ps(amax, static_cast<__mmask16>(~bad), amax, _mm512_abs_ps(x));
}

// 16 floats times inv, to nearest even, as 16 signed bytes (|x * inv| <= 127 here; not finite: 0).
inline __m128i to_bytes(__m512 x, __m512 inv) {
  const __m512i i = _mm512_maskz_cvtps_epi32(static_cast<__mmask16>(~not_finite(x)), _mm512_mul_ps(x, inv));
  return _mm512_cvtepi32_epi8(i);
}

// Packs one head; returns the largest squared norm of a key as quantised (NaN where a key or value is
// not finite: every task then takes the bfloat16 kernel, which propagates it as float32 would).
template <class T>
float pack_head_int8(const AttentionProblem& pr, const T* kv, int64_t b, int64_t h, int64_t dp, int64_t mpad,
                     const Int8Head& out) {
  const int64_t d = pr.head_dim, m = pr.keys, c = pr.heads * d;
  const T* base = kv + b * pr.kv_batch_stride + h * d;
  bool finite = true;
  float max_norm2 = 0.0f;
  // keys: each its own scale; a quad of channels (4 bytes) every 4 * kPanel bytes of its panel
  for (int64_t j = 0; j < mpad; ++j) {
    int8_t* panel = out.k + (j / kPanel) * dp * kPanel + (j % kPanel) * 4;
    const T* row = base + j * pr.kv_row_stride;
    __m512 amax = _mm512_setzero_ps();
    if (j < m)
      for (int64_t k = 0; k < d; k += 16) amax = finite_abs_max(amax, load_floats(row + k, lanes_below(d - k)), finite);
    const float top = _mm512_reduce_max_ps(amax), scale = top / 127.0f;
    const __m512 inv = _mm512_set1_ps(top > 0.0f ? 127.0f / top : 0.0f);
    // the bytes' sum (the queries' +128 is taken off through it) and sum of squares (|k|^2 as quantised)
    __m512i sum = _mm512_setzero_si512(), sq = _mm512_setzero_si512();
    for (int64_t k = 0; k < dp; k += 16) {
      const __m512 x = j < m ? load_floats(row + k, lanes_below(d - k)) : _mm512_setzero_ps();
      const __m128i bytes = to_bytes(x, inv);
      const __m512i i = _mm512_cvtepi8_epi32(bytes);
      sum = _mm512_add_epi32(sum, i);
      sq = _mm512_add_epi32(sq, _mm512_mullo_epi32(i, i));
      alignas(16) int32_t quads[4];
      _mm_store_si128(reinterpret_cast<__m128i*>(quads), bytes);
      for (int i4 = 0; i4 < 4; ++i4) std::memcpy(panel + (k / 4 + i4) * 4 * kPanel, &quads[i4], 4);
    }
    out.k_start[j] = -128 * _mm512_reduce_add_epi32(sum);
    out.k_scale[j] = scale;
    max_norm2 = std::max(max_norm2, static_cast<float>(_mm512_reduce_add_epi32(sq)) * scale * scale);
  }
  // values: each channel its own scale; four keys' bytes side by side per channel
  for (int64_t k0 = 0; k0 < dp; k0 += 16) {
    const __mmask16 lanes = lanes_below(d - k0);
    __m512 amax = _mm512_setzero_ps();
    for (int64_t j = 0; j < m; ++j) amax = finite_abs_max(amax, load_floats(base + j * pr.kv_row_stride + c + k0, lanes), finite);
    _mm512_storeu_ps(out.v_scale + k0, _mm512_mul_ps(amax, _mm512_set1_ps(1.0f / 127.0f)));
    const __m512 inv = _mm512_maskz_div_ps(_mm512_cmp_ps_mask(amax, _mm512_setzero_ps(), _CMP_GT_OQ),
                                           _mm512_set1_ps(127.0f), amax);
    for (int64_t j0 = 0; j0 < mpad; j0 += 4) {
      __m128i r[4];
      for (int i = 0; i < 4; ++i) {
        const int64_t j = j0 + i;
        r[i] = j < m ? to_bytes(load_floats(base + j * pr.kv_row_stride + c + k0, lanes), inv) : _mm_setzero_si128();
      }
      const __m128i ab_lo = _mm_unpacklo_epi8(r[0], r[1]), ab_hi = _mm_unpackhi_epi8(r[0], r[1]);
      const __m128i cd_lo = _mm_unpacklo_epi8(r[2], r[3]), cd_hi = _mm_unpackhi_epi8(r[2], r[3]);
      __m128i* dst = reinterpret_cast<__m128i*>(out.v + j0 * dp + k0 * 4);
      _mm_storeu_si128(dst + 0, _mm_unpacklo_epi16(ab_lo, cd_lo));
      _mm_storeu_si128(dst + 1, _mm_unpackhi_epi16(ab_lo, cd_lo));
      _mm_storeu_si128(dst + 2, _mm_unpacklo_epi16(ab_hi, cd_hi));
      _mm_storeu_si128(dst + 3, _mm_unpackhi_epi16(ab_hi, cd_hi));
    }
  }
  return finite ? max_norm2 : std::numeric_limits<float>::quiet_NaN();
}

// P[r][0..32) = 2^(Q[r] . K-panel - bound[r]) in float32 (lanes past the valid keys 0) for kRows
// rows; mx[r] (16 lanes) takes their running maximum.
template <bool kMasked>
inline void score_exp_tile_i8(const uint8_t* q, int64_t dp, const int8_t* panel, const int32_t* k_start,
                              const float* k_scale, const float* q_scale, const float* bound, float* p,
                              int64_t p_stride, float* mx, __mmask16 m0, __mmask16 m1) {
  __m512i acc[kRows][2];
  const __m512i start0 = _mm512_loadu_si512(k_start), start1 = _mm512_loadu_si512(k_start + 16);
#pragma GCC unroll 16
  for (int r = 0; r < kRows; ++r) {
    acc[r][0] = start0;
    acc[r][1] = start1;
  }
  group_products(q, dp, panel, 4 * kPanel, dp / 4, acc, QuadDot{});  // the queries' channel quads
  const __m512 ks0 = _mm512_loadu_ps(k_scale), ks1 = _mm512_loadu_ps(k_scale + 16);
#pragma GCC unroll 16
  for (int r = 0; r < kRows; ++r) {
    const __m512 qs = _mm512_set1_ps(q_scale[r]), b = _mm512_set1_ps(bound[r]);
    __m512 e0 = exp2_ps(_mm512_fmsub_ps(_mm512_cvtepi32_ps(acc[r][0]), _mm512_mul_ps(ks0, qs), b));
    __m512 e1 = exp2_ps(_mm512_fmsub_ps(_mm512_cvtepi32_ps(acc[r][1]), _mm512_mul_ps(ks1, qs), b));
    if (kMasked) {
      e0 = _mm512_maskz_mov_ps(m0, e0);
      e1 = _mm512_maskz_mov_ps(m1, e1);
    }
    _mm512_storeu_ps(p + r * p_stride, e0);
    _mm512_storeu_ps(p + r * p_stride + 16, e1);
    _mm512_storeu_ps(mx + 16 * r, _mm512_max_ps(_mm512_loadu_ps(mx + 16 * r), _mm512_max_ps(e0, e1)));
  }
}

// O[r][c0..c0+16*NV) (+)= (sum over key quads of P8[r] . V8) * v_scale * p_step[r], for kRows rows.
template <int NV>
inline void value_tile_i8(const uint8_t* p8, int64_t p_stride, const int8_t* v, int64_t dp, int64_t quads,
                          float* o, int64_t o_stride, const float* v_scale, const float* p_step, bool first) {
  __m512i acc[kRows][NV];
#pragma GCC unroll 16
  for (int r = 0; r < kRows; ++r)
#pragma GCC unroll 4
    for (int c = 0; c < NV; ++c) acc[r][c] = _mm512_setzero_si512();
  group_products(p8, p_stride, v, 4 * dp, quads, acc, QuadDot{});
#pragma GCC unroll 4
  for (int c = 0; c < NV; ++c) {
    const __m512 vs = _mm512_loadu_ps(v_scale + 16 * c);
#pragma GCC unroll 16
    for (int r = 0; r < kRows; ++r) {
      const __m512 x = _mm512_cvtepi32_ps(acc[r][c]);
      const __m512 sc = _mm512_mul_ps(vs, _mm512_set1_ps(p_step[r]));
      float* dst = o + r * o_stride + 16 * c;
      _mm512_storeu_ps(dst, first ? _mm512_mul_ps(x, sc) : _mm512_fmadd_ps(x, sc, _mm512_loadu_ps(dst)));
    }
  }
}

// Scratch of one int8 task (kTileRows queries of one head).
struct Int8TileBuffers {
  Int8TileBuffers(int64_t dp, int64_t key_block)
      : q(kTileRows * dp), p8(kTileRows * key_block), p(kTileRows * key_block), o(kTileRows * dp),
        mx(kTileRows * 16), stats(kTileRows * 4) {}
  AlignedArray<uint8_t> q, p8;
  AlignedArray<float> p, o, mx, stats;
};

// One task in int8; false (nothing written) where the bfloat16 kernel must do it.
template <class T>
bool int8_task(const AttentionProblem& pr, const T* q, T* out, int64_t task, int64_t tiles, const Int8Head& kh,
               float key_norm2, int64_t dp, int64_t key_block, Int8TileBuffers& buf) {
  const int64_t d = pr.head_dim, m = pr.keys;
  const __m512 scale_v = _mm512_set1_ps(static_cast<float>(static_cast<double>(pr.scale) * 1.4426950408889634));
  uint8_t* const qs = buf.q.get();
  float* const q_scale = buf.stats.get();
  float* const bound = q_scale + kTileRows;
  float* const row_sum = bound + kTileRows;
  float* const p_step = row_sum + kTileRows;
  const TaskRows t = task_rows(pr, task, tiles);
  const int64_t b = t.b, h = t.h, n0 = t.n0, rows = t.rows, rows_c = t.rows_c;
  if (!(key_norm2 <= std::numeric_limits<float>::max())) return false;

  // the queries, scaled (log2 units), quantised per row, + 128
  for (int64_t r = 0; r < rows_c; ++r) {
    uint8_t* dst = qs + r * dp;
    if (r >= rows) {
      std::memset(dst, 128, dp);
      q_scale[r] = bound[r] = 0.0f;
      continue;
    }
    const T* src = q + b * pr.q_batch_stride + (n0 + r) * pr.q_row_stride + h * d;
    __m512 amax = _mm512_setzero_ps();
    for (int64_t k = 0; k < d; k += 16)
      amax = _mm512_max_ps(amax, _mm512_abs_ps(_mm512_mul_ps(load_floats(src + k, lanes_below(d - k)), scale_v)));
    const float top = _mm512_reduce_max_ps(amax);
    if (!(top <= std::numeric_limits<float>::max())) return false;
    const float step = top / 127.0f;
    const __m512 inv = _mm512_set1_ps(top > 0.0f ? 127.0f / top : 0.0f);
    __m512 norm2 = _mm512_setzero_ps();
    for (int64_t k = 0; k < dp; k += 16) {
      const __m512 x = _mm512_mul_ps(_mm512_mul_ps(load_floats(src + k, lanes_below(d - k)), scale_v), inv);
      const __m512i i = _mm512_cvtps_epi32(x);  // to nearest even; |x| <= 127
      const __m512 back = _mm512_cvtepi32_ps(i);
      norm2 = _mm512_fmadd_ps(back, back, norm2);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + k),
                       _mm512_cvtepi32_epi8(_mm512_add_epi32(i, _mm512_set1_epi32(128))));
    }
    q_scale[r] = step;
    bound[r] = std::sqrt(_mm512_reduce_add_ps(norm2) * key_norm2) * step;
    if (!(bound[r] <= std::numeric_limits<float>::max())) return false;
  }

  float* const pf = buf.p.get();
  uint8_t* const p8 = buf.p8.get();
  float* const mx = buf.mx.get();
  float* const o = buf.o.get();
  for (int64_t r = 0; r < rows_c; ++r) row_sum[r] = 0.0f;
  for (int64_t kb0 = 0; kb0 < m; kb0 += key_block) {
    const int64_t valid = std::min<int64_t>(key_block, m - kb0);
    const int64_t width = round_up(valid, kPanel);
    for (int64_t r = 0; r < rows_c * 16; r += 16) _mm512_storeu_ps(mx + r, _mm512_setzero_ps());
    for (int64_t j0 = 0; j0 < width; j0 += kPanel) {
      const int64_t j = kb0 + j0;
      const int8_t* panel = kh.k + (j / kPanel) * dp * kPanel;
      if (j0 + kPanel <= valid) {
        for (int64_t r0 = 0; r0 < rows_c; r0 += kRows)
          score_exp_tile_i8<false>(qs + r0 * dp, dp, panel, kh.k_start + j, kh.k_scale + j, q_scale + r0,
                                   bound + r0, pf + r0 * key_block + j0, key_block, mx + 16 * r0, 0, 0);
      } else {
        __mmask16 m0, m1;
        panel_masks(valid, j0, &m0, &m1);
        for (int64_t r0 = 0; r0 < rows_c; r0 += kRows)
          score_exp_tile_i8<true>(qs + r0 * dp, dp, panel, kh.k_start + j, kh.k_scale + j, q_scale + r0,
                                  bound + r0, pf + r0 * key_block + j0, key_block, mx + 16 * r0, m0, m1);
      }
    }
    // the probabilities to unsigned bytes, each row on its own scale; the sums as quantised, so the
    // weights still add up to 1
    for (int64_t r = 0; r < rows_c; ++r) {
      const float top = _mm512_reduce_max_ps(_mm512_loadu_ps(mx + 16 * r));
      if (!(top >= kMinSum && top <= std::numeric_limits<float>::max())) return false;
      const __m512 to_byte = _mm512_set1_ps(255.0f / top);
      p_step[r] = top / 255.0f;
      const float* src = pf + r * key_block;
      uint8_t* dst = p8 + r * key_block;
      // p <= top, so p * (255 / top) rounds to at most 255; 64 at a time packed (per 128-bit lane,
      // then the lanes' dwords transposed back into key order), the sum by a product with ones
      const __m512i order = _mm512_setr_epi32(0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15);
      const __m512i ones = _mm512_set1_epi8(1);
      __m512i sum = _mm512_setzero_si512();
      int64_t j = 0;
      for (; j + 64 <= width; j += 64) {
        const __m512i i0 = _mm512_cvtps_epi32(_mm512_mul_ps(_mm512_loadu_ps(src + j), to_byte));
        const __m512i i1 = _mm512_cvtps_epi32(_mm512_mul_ps(_mm512_loadu_ps(src + j + 16), to_byte));
        const __m512i i2 = _mm512_cvtps_epi32(_mm512_mul_ps(_mm512_loadu_ps(src + j + 32), to_byte));
        const __m512i i3 = _mm512_cvtps_epi32(_mm512_mul_ps(_mm512_loadu_ps(src + j + 48), to_byte));
        const __m512i bytes = _mm512_permutexvar_epi32(
            order, _mm512_packus_epi16(_mm512_packus_epi32(i0, i1), _mm512_packus_epi32(i2, i3)));
        sum = dot_quads(sum, bytes, ones);
        _mm512_storeu_si512(dst + j, bytes);
      }
      for (; j < width; j += 16) {
        const __m512i i = _mm512_cvtps_epi32(_mm512_mul_ps(_mm512_loadu_ps(src + j), to_byte));
        sum = _mm512_add_epi32(sum, i);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + j), _mm512_cvtepi32_epi8(i));
      }
      row_sum[r] += static_cast<float>(_mm512_reduce_add_epi32(sum)) * p_step[r];
    }
    const int8_t* vblock = kh.v + kb0 * dp;
    const int64_t quads = width / 4;
    int64_t c0 = 0;
    for (; c0 + 32 <= dp; c0 += 32)
      for (int64_t r0 = 0; r0 < rows_c; r0 += kRows)
        value_tile_i8<2>(p8 + r0 * key_block, key_block, vblock + 4 * c0, dp, quads, o + r0 * dp + c0, dp,
                         kh.v_scale + c0, p_step + r0, kb0 == 0);
    if (c0 < dp)
      for (int64_t r0 = 0; r0 < rows_c; r0 += kRows)
        value_tile_i8<1>(p8 + r0 * key_block, key_block, vblock + 4 * c0, dp, quads, o + r0 * dp + c0, dp,
                         kh.v_scale + c0, p_step + r0, kb0 == 0);
  }

  write_rows(pr, t, o, dp, row_sum, out);
  return true;
}

template <class T>
void run_attention_int8(const AttentionProblem& pr, const T* q, const T* kv, T* out) {
  const int64_t n = pr.queries, m = pr.keys;
  if (pr.batch == 0 || n == 0) return;
  const int64_t dp = round_up(pr.head_dim, 16);
  const int64_t mpad = round_up(m, kPanel);
  const int64_t key_block = std::min<int64_t>(kKeyBlock, mpad);
  const int64_t pairs_bh = pr.batch * pr.heads;
  AlignedArray<int8_t> keys(pairs_bh * mpad * dp), values(pairs_bh * mpad * dp);
  AlignedArray<int32_t> starts(pairs_bh * mpad);
  AlignedArray<float> key_scales(pairs_bh * mpad), value_scales(pairs_bh * dp), key_norm2(pairs_bh);
  const auto head = [&](int64_t bh) {
    Int8Head kh;
    kh.k = keys.get() + bh * mpad * dp;
    kh.k_start = starts.get() + bh * mpad;
    kh.k_scale = key_scales.get() + bh * mpad;
    kh.v = values.get() + bh * mpad * dp;
    kh.v_scale = value_scales.get() + bh * dp;
    return kh;
  };
  parallel_tasks(pairs_bh, [&](int64_t begin, int64_t end) {
    for (int64_t bh = begin; bh < end; ++bh)
      key_norm2.get()[bh] = pack_head_int8(pr, kv, bh / pr.heads, bh % pr.heads, dp, mpad, head(bh));
  });
  const int64_t tiles = (n + kTileRows - 1) / kTileRows;
  std::vector<char> redo(static_cast<size_t>(pairs_bh * tiles), 0);
  parallel_tasks(pairs_bh * tiles, [&](int64_t begin, int64_t end) {
    Int8TileBuffers buf(dp, key_block);
    for (int64_t task = begin; task < end; ++task) {
      const int64_t bh = task / tiles;
      if (!int8_task(pr, q, out, task, tiles, head(bh), key_norm2.get()[bh], dp, key_block, buf)) redo[task] = 1;
    }
  });
  std::vector<int64_t> again;
  for (int64_t t = 0; t < pairs_bh * tiles; ++t)
    if (redo[t]) again.push_back(t);
  if (again.empty()) return;
  const Bf16Packs packs(pr, kv);
  parallel_tasks(static_cast<int64_t>(again.size()), [&](int64_t begin, int64_t end) {
    TileBuffers buf(packs.dp, packs.key_block);
    for (int64_t i = begin; i < end; ++i) {
      const int64_t task = again[i], bh = task / tiles;
      bf16_task(pr, q, out, task, tiles, packs.keys(bh), packs.values(bh), packs.key_norm2.get()[bh], packs.dp,
                packs.key_block, buf);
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

void attention_avx512_vnni(const AttentionProblem& problem) {
  if (problem.q_bf16)
    run_attention_int8(problem, problem.q_bf16, problem.kv_bf16, problem.out_bf16);
  else
    run_attention_int8(problem, problem.q, problem.kv, problem.out);
}

}  // namespace t4t::kernels::detail
