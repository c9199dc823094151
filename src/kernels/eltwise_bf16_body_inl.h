// The bodies of eltwise_bf16.cpp's kernels, included twice there: for AVX512 (the rounding to
// bfloat16 done with integer operations) and for AVX512 with AVX512-BF16 (T4T_BF16_NATIVE: the
// CPU's own conversion, a fifth of the instructions). No include guard, no target of its own.
// Needs bf16_avx512_inl.h first.

// GELU for values rounded to bfloat16 (or quantised to int8) right after: x Phi(x), Phi the normal
// distribution function as a cubic in each of kGeluPieces equal pieces of [kGeluLow, kGeluHigh)
// (gelu_phi_table(): interpolated at each piece's Chebyshev nodes), 0 below that range and x above
// it. Within 0.27 (2^-11 |GELU(x)| + 1e-6) of the exact GELU for every float32 x, the negative tail
// included (Phi itself is the cubic, so nothing cancels), in 17 operations where the rational erf
// took 22: the four coefficients are picked from two registers each by the piece's index.
struct GeluTable {
  __m512 c[4][2];  // c[k]: the pieces' coefficients of t^k, 16 pieces a register
};

inline GeluTable load_gelu_table() {
  const float* coefficients = gelu_phi_table();
  GeluTable t;
  for (int k = 0; k < 4; ++k)
    for (int h = 0; h < 2; ++h) t.c[k][h] = _mm512_loadu_ps(coefficients + k * kGeluPieces + 16 * h);
  return t;
}

inline __m512 gelu_ps(__m512 x, const GeluTable& t) {
  constexpr float kScale = kGeluPieces / (kGeluHigh - kGeluLow);
  // the piece (NaN: the first; the product below keeps it NaN) and the place in it, t in [0, 1)
  __m512 u = _mm512_fmadd_ps(x, _mm512_set1_ps(kScale), _mm512_set1_ps(-kGeluLow * kScale));
  u = _mm512_min_ps(_mm512_max_ps(u, _mm512_setzero_ps()), _mm512_set1_ps(kGeluPieces - 0x1p-10f));
  const __m512 floor = _mm512_roundscale_ps(u, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
  const __m512i piece = _mm512_cvttps_epi32(floor);
  const __m512 f = _mm512_sub_ps(u, floor);
  __m512 phi = _mm512_permutex2var_ps(t.c[3][0], piece, t.c[3][1]);
  phi = _mm512_fmadd_ps(phi, f, _mm512_permutex2var_ps(t.c[2][0], piece, t.c[2][1]));
  phi = _mm512_fmadd_ps(phi, f, _mm512_permutex2var_ps(t.c[1][0], piece, t.c[1][1]));
  phi = _mm512_fmadd_ps(phi, f, _mm512_permutex2var_ps(t.c[0][0], piece, t.c[0][1]));
  const __mmask16 below = _mm512_cmp_ps_mask(x, _mm512_set1_ps(kGeluLow), _CMP_LT_OQ);
  const __mmask16 above = _mm512_cmp_ps_mask(x, _mm512_set1_ps(kGeluHigh), _CMP_GE_OQ);
  phi = _mm512_mask_mov_ps(phi, above, _mm512_set1_ps(1.0f));
  return _mm512_maskz_mul_ps(static_cast<__mmask16>(~below), x, phi);
}

// x * relu6(x + 3) / 6, as ATen writes it
inline __m512 hardswish_ps(__m512 x) {
  const __m512 r = _mm512_min_ps(_mm512_max_ps(_mm512_add_ps(x, _mm512_set1_ps(3.0f)), _mm512_setzero_ps()),
                                 _mm512_set1_ps(6.0f));
  return _mm512_mul_ps(_mm512_mul_ps(x, r), _mm512_set1_ps(1.0f / 6.0f));
}

// x[i] = f(x[i]) in place, f one of the functions above (of 16 float32 lanes)
template <class F>
void map_bf16(uint16_t* x, int64_t n, F f) {
  int64_t i = 0;
  for (; i + 16 <= n; i += 16) store_bf16(x + i, f(load_bf16(x + i, 0xffff)), 0xffff);
  if (i < n) {
    const __mmask16 m = lanes_below(n - i);
    store_bf16(x + i, f(load_bf16(x + i, m)), m);
  }
}

// kGroup rows at a time: one row's passes are a chain of dependent sums (two horizontal ones, a
// square root), so rows are interleaved for the out-of-order core to overlap them.
template <int kGroup>
void layer_norm_rows(const uint16_t* x, uint16_t* y, int64_t channels, const float* weight, const float* bias,
                     float eps) {
  const float inv_c = 1.0f / static_cast<float>(channels);
  __m512 sum[kGroup], var[kGroup], mean[kGroup], rstd[kGroup];
  for (int g = 0; g < kGroup; ++g) sum[g] = var[g] = _mm512_setzero_ps();
  for (int64_t c = 0; c < channels; c += 16) {
    const __mmask16 m = lanes_below(channels - c);
    for (int g = 0; g < kGroup; ++g) sum[g] = _mm512_add_ps(sum[g], load_bf16(x + g * channels + c, m));
  }
  for (int g = 0; g < kGroup; ++g) mean[g] = _mm512_set1_ps(_mm512_reduce_add_ps(sum[g]) * inv_c);
  for (int64_t c = 0; c < channels; c += 16) {
    const __mmask16 m = lanes_below(channels - c);
    for (int g = 0; g < kGroup; ++g) {
      const __m512 d = _mm512_maskz_sub_ps(m, load_bf16(x + g * channels + c, m), mean[g]);
      var[g] = _mm512_fmadd_ps(d, d, var[g]);
    }
  }
  for (int g = 0; g < kGroup; ++g)
    rstd[g] = _mm512_set1_ps(1.0f / std::sqrt(_mm512_reduce_add_ps(var[g]) * inv_c + eps));
  for (int64_t c = 0; c < channels; c += 16) {
    const __mmask16 m = lanes_below(channels - c);
    const __m512 w = _mm512_maskz_loadu_ps(m, weight + c), b = _mm512_maskz_loadu_ps(m, bias + c);
    for (int g = 0; g < kGroup; ++g) {
      const __m512 n = _mm512_mul_ps(_mm512_sub_ps(load_bf16(x + g * channels + c, m), mean[g]), rstd[g]);
      store_bf16(y + g * channels + c, _mm512_fmadd_ps(n, w, b), m);
    }
  }
}

// The model's narrowest rows (64 channels, most of the calls): kGroup rows of kChunks x 16
// channels held in registers, read once, no masks; the same sums in the same order as above.
template <int kChunks, int kGroup>
void layer_norm_rows_fixed(const uint16_t* x, uint16_t* y, const float* weight, const float* bias, float eps) {
  constexpr int64_t channels = 16 * kChunks;
  const float inv_c = 1.0f / static_cast<float>(channels);
  __m512 v[kGroup][kChunks];
  __m512 mean[kGroup], rstd[kGroup];
  for (int g = 0; g < kGroup; ++g) {
    __m512 sum = _mm512_setzero_ps();
    for (int k = 0; k < kChunks; ++k) {
      v[g][k] = load_bf16(x + g * channels + 16 * k, 0xffff);
      sum = _mm512_add_ps(sum, v[g][k]);
    }
    mean[g] = _mm512_set1_ps(_mm512_reduce_add_ps(sum) * inv_c);
  }
  for (int g = 0; g < kGroup; ++g) {
    __m512 var = _mm512_setzero_ps();
    for (int k = 0; k < kChunks; ++k) {
      v[g][k] = _mm512_sub_ps(v[g][k], mean[g]);
      var = _mm512_fmadd_ps(v[g][k], v[g][k], var);
    }
    rstd[g] = _mm512_set1_ps(1.0f / std::sqrt(_mm512_reduce_add_ps(var) * inv_c + eps));
  }
  for (int k = 0; k < kChunks; ++k) {
    const __m512 w = _mm512_loadu_ps(weight + 16 * k), b = _mm512_loadu_ps(bias + 16 * k);
    for (int g = 0; g < kGroup; ++g)
      store_bf16(y + g * channels + 16 * k, _mm512_fmadd_ps(_mm512_mul_ps(v[g][k], rstd[g]), w, b), 0xffff);
  }
}

// The sums of 16 vectors, one per lane (lane i: the sum of v[i]'s lanes), in 45 operations: pairs
// interleaved and added within 128-bit lanes, then the 128-bit lanes added across.
inline __m512 transposed_sums16(const __m512 (&v)[16]) {
  __m512 x[8], yv[4], z[2];
  for (int i = 0; i < 8; ++i)
    x[i] = _mm512_add_ps(_mm512_unpacklo_ps(v[2 * i], v[2 * i + 1]), _mm512_unpackhi_ps(v[2 * i], v[2 * i + 1]));
  for (int j = 0; j < 4; ++j)
    yv[j] = _mm512_add_ps(_mm512_shuffle_ps(x[2 * j], x[2 * j + 1], 0x44), _mm512_shuffle_ps(x[2 * j], x[2 * j + 1], 0xEE));
  for (int k = 0; k < 2; ++k)
    z[k] = _mm512_add_ps(_mm512_shuffle_f32x4(yv[2 * k], yv[2 * k + 1], 0x88),
                         _mm512_shuffle_f32x4(yv[2 * k], yv[2 * k + 1], 0xDD));
  return _mm512_add_ps(_mm512_shuffle_f32x4(z[0], z[1], 0x88), _mm512_shuffle_f32x4(z[0], z[1], 0xDD));
}

// 16 rows of C channels (a multiple of 16): each row's sums as one lane of a vector
// (transposed_sums16), so the 16 means and reciprocal deviations take one vector square root and
// division instead of 16 chains of horizontal sums, square root and division.
void layer_norm_rows16(const uint16_t* x, uint16_t* y, int64_t C, const float* weight, const float* bias, float eps) {
  __m512 part[16];
  for (int r = 0; r < 16; ++r) {
    const uint16_t* row = x + r * C;
    __m512 a = _mm512_setzero_ps(), b = _mm512_setzero_ps();  // two chains
    int64_t c = 0;
    for (; c + 32 <= C; c += 32) {
      a = _mm512_add_ps(a, load_bf16(row + c, 0xffff));
      b = _mm512_add_ps(b, load_bf16(row + c + 16, 0xffff));
    }
    if (c < C) a = _mm512_add_ps(a, load_bf16(row + c, 0xffff));
    part[r] = _mm512_add_ps(a, b);
  }
  const float inv_c = 1.0f / static_cast<float>(C);
  alignas(64) float mean[16], rstd[16];
  _mm512_store_ps(mean, _mm512_mul_ps(transposed_sums16(part), _mm512_set1_ps(inv_c)));
  for (int r = 0; r < 16; ++r) {
    const uint16_t* row = x + r * C;
    const __m512 m = _mm512_set1_ps(mean[r]);
    __m512 q = _mm512_setzero_ps();
    for (int64_t c = 0; c < C; c += 16) {
      const __m512 d = _mm512_sub_ps(load_bf16(row + c, 0xffff), m);
      q = _mm512_fmadd_ps(d, d, q);
    }
    part[r] = q;
  }
  const __m512 var = _mm512_add_ps(_mm512_mul_ps(transposed_sums16(part), _mm512_set1_ps(inv_c)), _mm512_set1_ps(eps));
  _mm512_store_ps(rstd, _mm512_div_ps(_mm512_set1_ps(1.0f), _mm512_sqrt_ps(var)));
  for (int64_t c = 0; c < C; c += 16) {
    const __m512 w = _mm512_loadu_ps(weight + c), b = _mm512_loadu_ps(bias + c);
    for (int r = 0; r < 16; ++r) {
      const __m512 v = load_bf16(x + r * C + c, 0xffff);
      const __m512 n = _mm512_mul_ps(_mm512_sub_ps(v, _mm512_set1_ps(mean[r])), _mm512_set1_ps(rstd[r]));
      store_bf16(y + r * C + c, _mm512_fmadd_ps(n, w, b), 0xffff);
    }
  }
}

void layer_norm(const uint16_t* x, uint16_t* y, int64_t rows, int64_t channels, const float* weight, const float* bias,
                float eps) {
  int64_t r = 0;
  if (channels % 16 == 0)
    for (; r + 16 <= rows; r += 16) layer_norm_rows16(x + r * channels, y + r * channels, channels, weight, bias, eps);
  if (channels == 64) {
    for (; r + 4 <= rows; r += 4) layer_norm_rows_fixed<4, 4>(x + r * 64, y + r * 64, weight, bias, eps);
  }
  for (; r + 4 <= rows; r += 4) layer_norm_rows<4>(x + r * channels, y + r * channels, channels, weight, bias, eps);
  for (; r < rows; ++r) layer_norm_rows<1>(x + r * channels, y + r * channels, channels, weight, bias, eps);
}

void gelu(uint16_t* x, int64_t n) {
  const GeluTable t = load_gelu_table();
  map_bf16(x, n, [&t](__m512 v) { return gelu_ps(v, t); });
}

void hardswish(uint16_t* x, int64_t n) {
  map_bf16(x, n, hardswish_ps);
}


// y as bfloat16, or with y8 given as int8: round(v / step), half to even, saturated (the next product's
// quantised input; y then unused).
inline void store_dw(uint16_t* y, int8_t* y8, int64_t at, __m512 v, __mmask16 m, __m512 inv_step) {
  if (y8) _mm_mask_storeu_epi8(y8 + at, m, _mm512_cvtsepi32_epi8(_mm512_cvtps_epi32(_mm512_mul_ps(v, inv_step))));
  else store_bf16(y + at, v, m);
}

// f of a row's W sums of 16 channels, stored as store_dw stores them, C apart from `at`.
template <class F>
inline void store_activated(F f, uint16_t* y, int8_t* y8, int64_t at, int64_t W, int64_t C, const float* sums,
                            __mmask16 m, __m512 inv_step) {
  for (int64_t xx = 0; xx < W; ++xx) store_dw(y, y8, at + xx * C, f(_mm512_load_ps(sums + 16 * xx)), m, inv_step);
}

// The PVTv2 MLP's depthwise 3x3 convolution (zero padding 1, stride 1) with its activation fused:
// x and y channels-last tokens [H, W, C] of one image, w [9][C] float32 (tap ky * 3 + kx), b [C]
// float32 or null; rows [row_begin, row_end) of y. act 0 none, 1 GELU, 2 Hardswish; sums: scratch of
// 32 * W floats, 64-byte aligned; with y8 the output goes there as int8 instead (store_dw). Two output
// rows at a time: a column of 4 x 3 input vectors (the four input rows they need) slides along the
// row, so each input value is read twice, not nine times (one row at a time read it three times, and
// its loads held it back: 10-15% slower on the models' shapes). Each output is summed in the same
// order as one row at a time would (three sums, one per input row, added at the end): the same bits.
void dwconv3x3(const uint16_t* x, uint16_t* y, int64_t H, int64_t W, int64_t C, const float* w, const float* b,
               int act, int64_t row_begin, int64_t row_end, const uint16_t* zero_row, float* sums, int8_t* y8,
               float step) {
  constexpr int kRows = 2;
  const __m512 inv_step = _mm512_set1_ps(y8 ? 1.0f / step : 0.0f);
  // rows above and below the image (and the second row's input past row_end) read zero_row (W * C
  // zeros), columns beyond it are zero vectors
  for (int64_t r = row_begin; r < row_end; r += kRows) {
    const int count = static_cast<int>(std::min<int64_t>(kRows, row_end - r));
    const uint16_t* rows[kRows + 2];
    for (int d = 0; d < kRows + 2; ++d) {
      const int64_t yy = r + d - 1;
      rows[d] = yy >= 0 && yy < H && d < count + 2 ? x + yy * W * C : zero_row;
    }
    for (int64_t c = 0; c < C; c += 16) {
      const __mmask16 m = lanes_below(C - c);
      __m512 k[9];
      for (int t = 0; t < 9; ++t) k[t] = _mm512_maskz_loadu_ps(m, w + t * C + c);
      const __m512 bias = b ? _mm512_maskz_loadu_ps(m, b + c) : _mm512_setzero_ps();
      __m512 left[kRows + 2], mid[kRows + 2], right[kRows + 2];
      for (int d = 0; d < kRows + 2; ++d) {
        left[d] = _mm512_setzero_ps();
        mid[d] = load_bf16(rows[d] + c, m);
      }
      const int64_t out = r * W * C + c;
      for (int64_t xx = 0; xx < W; ++xx) {
        if (xx + 1 < W) {
          for (int d = 0; d < kRows + 2; ++d) right[d] = load_bf16(rows[d] + (xx + 1) * C + c, m);
        } else {
          for (int d = 0; d < kRows + 2; ++d) right[d] = _mm512_setzero_ps();
        }
        for (int o = 0; o < kRows; ++o) {
          // three independent sums (one per input row), added at the end
          __m512 acc[3];
          for (int d = 0; d < 3; ++d) {
            acc[d] = _mm512_mul_ps(left[o + d], k[d * 3 + 0]);
            acc[d] = _mm512_fmadd_ps(mid[o + d], k[d * 3 + 1], acc[d]);
            acc[d] = _mm512_fmadd_ps(right[o + d], k[d * 3 + 2], acc[d]);
          }
          const __m512 v = _mm512_add_ps(_mm512_add_ps(acc[0], bias), _mm512_add_ps(acc[1], acc[2]));
          if (act != 0) _mm512_store_ps(sums + 16 * (o * W + xx), v);
          else if (o < count) store_dw(y, y8, out + o * W * C + xx * C, v, m, inv_step);
        }
        for (int d = 0; d < kRows + 2; ++d) {
          left[d] = mid[d];
          mid[d] = right[d];
        }
      }
      // the activation in a pass of its own over the rows' sums: inside the loop above its constants
      // and temporaries do not fit in the registers beside the taps and the window (spilled, the
      // GELU cost four times its cost alone)
      for (int o = 0; o < count; ++o) {
        const float* row_sums = sums + 16 * o * W;
        if (act == 1) {
          const GeluTable t = load_gelu_table();
          store_activated([&t](__m512 v) { return gelu_ps(v, t); }, y, y8, out + o * W * C, W, C, row_sums, m,
                          inv_step);
        } else if (act == 2) {
          store_activated(hardswish_ps, y, y8, out + o * W * C, W, C, row_sums, m, inv_step);
        }
      }
    }
  }
}
