// AVX512 helpers for bfloat16 data, shared by the bfloat16 kernels (attention_avx512_bf16.cpp,
// eltwise_bf16.cpp). No include guard and no target of its own: include it inside a
// `#pragma GCC target("avx512f,avx512bw,avx512dq,avx512vl,...")` region, in an anonymous namespace,
// so that it is compiled for the file's instruction set only (callers check cpu_has_avx512()).
// Needs <immintrin.h> and <cstdint>.

// The first n of 16 lanes (all for n >= 16, none for n <= 0).
inline __mmask16 lanes_below(int64_t n) {
  return n >= 16 ? static_cast<__mmask16>(0xffff)
                 : n <= 0 ? static_cast<__mmask16>(0) : static_cast<__mmask16>((1u << n) - 1);
}

// 16 bfloat16 values (the lanes of m; the others 0) as float32.
inline __m512 load_bf16(const uint16_t* p, __mmask16 m) {
  const __m512i x = _mm512_cvtepu16_epi32(_mm256_maskz_loadu_epi16(m, p));
  return _mm512_castsi512_ps(_mm512_slli_epi32(x, 16));
}

// float32 -> bfloat16 bits in the low half of each 32-bit lane: round to nearest even, NaN stays NaN.
inline __m512i round_to_bf16(__m512 x) {
  const __m512i bits = _mm512_castps_si512(x);
  const __m512i odd = _mm512_and_si512(_mm512_srli_epi32(bits, 16), _mm512_set1_epi32(1));
  const __m512i r = _mm512_srli_epi32(_mm512_add_epi32(bits, _mm512_add_epi32(odd, _mm512_set1_epi32(0x7fff))), 16);
  return _mm512_mask_mov_epi32(r, _mm512_cmp_ps_mask(x, x, _CMP_UNORD_Q), _mm512_set1_epi32(0x7fc0));
}

// The lanes of m of x, rounded to bfloat16, to p. With T4T_BF16_NATIVE defined (a region compiled
// for AVX512-BF16 too) by the CPU's conversion: the same rounding, except that it takes float32
// subnormals (below 1.2e-38) for zero.
#ifdef T4T_BF16_NATIVE
inline void store_bf16(uint16_t* p, __m512 x, __mmask16 m) {
  _mm256_mask_storeu_epi16(p, m, reinterpret_cast<__m256i>(_mm512_cvtneps_pbh(x)));
}
#else
inline void store_bf16(uint16_t* p, __m512 x, __mmask16 m) {
  _mm256_mask_storeu_epi16(p, m, _mm512_cvtepi32_epi16(round_to_bf16(x)));
}
#endif
