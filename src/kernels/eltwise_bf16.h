#pragma once
// Private interface of eltwise_bf16.cpp (AVX512 bfloat16 LayerNorm, GELU, Hardswish) for linear.cpp
// and the tests. Call only where cpu_has_avx512() (kernels/cpu.h).
#include <cstdint>

namespace t4t::kernels::detail {

// y[r] = (x[r] - mean) / sqrt(var + eps) * weight + bias over rows of `channels` values (float32 math)
void layer_norm_bf16_avx512(const uint16_t* x, uint16_t* y, int64_t rows, int64_t channels, const float* weight,
                            const float* bias, float eps);
// in place: GELU x Phi(x) (within 2^-11 relative + 1e-6 of the exact form before the rounding) and
// x relu6(x + 3) / 6
void gelu_bf16_avx512(uint16_t* x, int64_t n);
void hardswish_bf16_avx512(uint16_t* x, int64_t n);
// Phi's piecewise cubic of the GELU: 4 x 32 coefficients (eltwise_bf16.cpp)
const float* gelu_phi_table();
// depthwise 3x3 convolution (padding 1) + activation (0 none, 1 GELU, 2 Hardswish) of channels-last
// tokens [H, W, C] of one image, rows [row_begin, row_end) of the output; w [9][C], b [C] or null.
// With y8: the output as int8 round(v / step) (half to even, saturated) there instead of y.
void dwconv3x3_bf16_avx512(const uint16_t* x, uint16_t* y, int64_t H, int64_t W, int64_t C, const float* w,
                           const float* b, int act, int64_t row_begin, int64_t row_end, int8_t* y8 = nullptr,
                           float step = 0.0f);

}  // namespace t4t::kernels::detail
