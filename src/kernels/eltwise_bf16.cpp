// bfloat16 LayerNorm, GELU and Hardswish with AVX512 (the bfloat16 and int8 modes' passes between
// the products). oneDNN 2.6's bfloat16 layer normalisation and GELU ran no faster than its float32
// ones on the model's shapes (LayerNorm over 64 channels: per-row overhead; GELU: the same float32
// erf), ATen's bfloat16 Hardswish at half its float32 speed. Here each value is read as float32,
// computed in float32 and rounded once to bfloat16 (to nearest even; NaN stays NaN).
#include "kernels/eltwise_bf16.h"

#include "kernels/cpu.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <vector>

#include <immintrin.h>

// GCC 12's intrinsics headers trip -Wmaybe-uninitialized on their own undefined-vector idiom
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"

namespace t4t::kernels::detail {

// The normal distribution function Phi for the reduced-precision GELU (gelu_ps in the body): a cubic
// in t in [0, 1) for each of kGeluPieces equal pieces of [kGeluLow, kGeluHigh), as 4 x kGeluPieces
// coefficients (those of t^0 first), interpolating Phi at each piece's four Chebyshev nodes. Below
// kGeluLow GELU is taken as 0 (|GELU(-5.5)| = 1.1e-7), from kGeluHigh on as x (1 - Phi(4) = 3.2e-5).
constexpr int kGeluPieces = 32;
constexpr float kGeluLow = -5.5f, kGeluHigh = 4.0f;

namespace {
std::array<float, 4 * kGeluPieces> fit_gelu_phi() {
  std::array<float, 4 * kGeluPieces> table{};
  const double width = (static_cast<double>(kGeluHigh) - kGeluLow) / kGeluPieces;
  for (int i = 0; i < kGeluPieces; ++i) {
    // the cubic through (t_k, Phi(low + (i + t_k) width)) at the nodes t_k: Gauss-Jordan on the 4x4
    // Vandermonde system (double precision; well conditioned on [0, 1])
    double m[4][5];
    for (int k = 0; k < 4; ++k) {
      const double t = 0.5 - 0.5 * std::cos((2 * k + 1) * 3.14159265358979323846 / 8);
      const double x = kGeluLow + (i + t) * width;
      m[k][0] = 1.0;
      for (int d = 1; d < 4; ++d) m[k][d] = m[k][d - 1] * t;
      m[k][4] = 0.5 * std::erfc(-x / std::sqrt(2.0));
    }
    for (int c = 0; c < 4; ++c) {
      int pivot = c;
      for (int r = c + 1; r < 4; ++r)
        if (std::fabs(m[r][c]) > std::fabs(m[pivot][c])) pivot = r;
      for (int j = 0; j < 5; ++j) std::swap(m[c][j], m[pivot][j]);
      for (int r = 0; r < 4; ++r) {
        if (r == c) continue;
        const double f = m[r][c] / m[c][c];
        for (int j = 0; j < 5; ++j) m[r][j] -= f * m[c][j];
      }
    }
    for (int d = 0; d < 4; ++d) table[static_cast<size_t>(d * kGeluPieces + i)] = static_cast<float>(m[d][4] / m[d][d]);
  }
  return table;
}
}  // namespace

const float* gelu_phi_table() {
  static const std::array<float, 4 * kGeluPieces> table = fit_gelu_phi();
  return table.data();
}

// Compiled for AVX512; callers check cpu_has_avx512() (kernels/cpu.h) first, and the second copy
// runs only where the CPU has AVX512-BF16 too.
#pragma GCC push_options
#pragma GCC target("avx512f,avx512bw,avx512dq,avx512vl,fma")
namespace {
namespace plain {
#include "kernels/bf16_avx512_inl.h"
#include "kernels/eltwise_bf16_body_inl.h"
}  // namespace plain
}  // namespace
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx512f,avx512bw,avx512dq,avx512vl,avx512bf16,fma")
namespace {
namespace native {
#define T4T_BF16_NATIVE 1
#include "kernels/bf16_avx512_inl.h"
#include "kernels/eltwise_bf16_body_inl.h"
#undef T4T_BF16_NATIVE
}  // namespace native
}  // namespace
#pragma GCC pop_options

namespace {
std::atomic<bool> native_allowed{true};

bool native_bf16() {
  static const bool cpu = cpu_has_avx512() && __builtin_cpu_supports("avx512bf16");
  return cpu && native_allowed.load(std::memory_order_relaxed);
}
}  // namespace

void layer_norm_bf16_avx512(const uint16_t* x, uint16_t* y, int64_t rows, int64_t channels, const float* weight,
                            const float* bias, float eps) {
  if (native_bf16())
    native::layer_norm(x, y, rows, channels, weight, bias, eps);
  else
    plain::layer_norm(x, y, rows, channels, weight, bias, eps);
}

void gelu_bf16_avx512(uint16_t* x, int64_t n) {
  if (native_bf16())
    native::gelu(x, n);
  else
    plain::gelu(x, n);
}

void dwconv3x3_bf16_avx512(const uint16_t* x, uint16_t* y, int64_t H, int64_t W, int64_t C, const float* w,
                           const float* b, int act, int64_t row_begin, int64_t row_end, int8_t* y8, float step) {
  thread_local std::vector<uint16_t> zeros;
  if (static_cast<int64_t>(zeros.size()) < W * C) zeros.assign(static_cast<size_t>(W * C), 0);
  thread_local std::vector<float> sums;  // two rows' sums of 16 channels, 64-byte aligned
  if (static_cast<int64_t>(sums.size()) < 32 * W + 16) sums.assign(static_cast<size_t>(32 * W + 16), 0.0f);
  float* aligned = reinterpret_cast<float*>((reinterpret_cast<uintptr_t>(sums.data()) + 63) & ~uintptr_t{63});
  if (native_bf16())
    native::dwconv3x3(x, y, H, W, C, w, b, act, row_begin, row_end, zeros.data(), aligned, y8, step);
  else
    plain::dwconv3x3(x, y, H, W, C, w, b, act, row_begin, row_end, zeros.data(), aligned, y8, step);
}

void hardswish_bf16_avx512(uint16_t* x, int64_t n) {
  if (native_bf16())
    native::hardswish(x, n);
  else
    plain::hardswish(x, n);
}

}  // namespace t4t::kernels::detail

namespace t4t::kernels {
bool set_native_bf16_rounding(bool allowed) { return detail::native_allowed.exchange(allowed); }
}  // namespace t4t::kernels
