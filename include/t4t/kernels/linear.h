#pragma once
// Linear layers for inference on the CPU through oneDNN's matmul, with the activation and the
// residual add fused into the product's epilogue.
//
// libtorch runs nn::Linear on the system BLAS. The model's products have small inner or outer sizes
// (the stage-1 MLP is 16384 x 64 x 512 and back) where OpenBLAS reaches a third of the machine's
// rate and the GELU afterwards is a second pass over 32 MB; oneDNN's brgemm kernels (the same
// library libtorch already uses for convolutions) run them about twice as fast and apply the bias,
// the exact GELU or Hardswish and the residual sum while the result is still in registers.
//
// Every function here falls back to the plain ATen formula when the fast path does not apply:
// oneDNN not compiled in, not a CPU float32 or bfloat16 tensor, gradients needed, or T4T_LINEAR=aten.
// The float32 results equal the ATen ones up to float rounding (a different summation order);
// bfloat16 ones (the bfloat16 mode) multiply in bfloat16 and sum in float32.
#include <ATen/core/Tensor.h>

namespace t4t::kernels {

enum class Epilogue { None, Gelu, Hardswish };

// epilogue(x W^T + b): x [..., K], weight [N, K], bias [N] or undefined. A new tensor [..., N].
// In bfloat16 on a CPU with AVX-512 the GELU is not oneDNN's post-op but gelu() below over the
// product's bfloat16 result in place (the post-op cost as much as the product; the pass about 60% of it).
at::Tensor linear(const at::Tensor& x, const at::Tensor& weight, const at::Tensor& bias,
                  Epilogue epilogue = Epilogue::None);

// residual + (x W^T + b). With `reuse_residual` the sum is written into residual's own memory when
// the fast path applies (the caller owns it and needs the old values no more).
at::Tensor linear_residual(const at::Tensor& x, const at::Tensor& weight, const at::Tensor& bias,
                           const at::Tensor& residual, bool reuse_residual);

// LayerNorm over the last dim (weight and bias [C]) through oneDNN's layer normalisation, 1.5-3x
// faster than ATen's on the model's shapes; bfloat16 on an AVX512 CPU through t4t's own kernel
// (float32 math, one rounding), oneDNN's being no faster than its float32 one there; other inputs
// take at::layer_norm.
at::Tensor layer_norm(const at::Tensor& x, const at::Tensor& weight, const at::Tensor& bias, double eps);

// The exact (erf) GELU, in place where the fast path applies, else out of place; returns the result.
// bfloat16 on an AVX512 CPU: t4t's kernel (a rational erf of a few float32 ulps, rounded once).
at::Tensor gelu(at::Tensor x);
// Hardswish in place (bfloat16 on an AVX512 CPU through t4t's kernel, else ATen's); returns x.
at::Tensor hardswish_(at::Tensor x);

// act(depthwise 3x3 convolution, zero padding 1, stride 1) of channels-last tokens x [B, H * W, C]
// with weight [C, 1, 3, 3] and bias [C] or undefined: PVTv2's MLP. bfloat16 on an AVX512 CPU through
// t4t's kernel, the activation fused (float32 sums, one rounding); otherwise ATen's conv2d, then the
// activation. Returns new tokens [B, H * W, C] of x's type; with a quantize_step (> 0) int8 tokens
// round(value / step), half to even, saturated, from the unrounded values (the int8 mode: the next
// product's input, quantised in the same pass).
at::Tensor depthwise_conv3x3(const at::Tensor& x, const at::Tensor& weight, const at::Tensor& bias, int64_t H,
                             int64_t W, Epilogue act, float quantize_step = 0.0f);

// The bfloat16 LayerNorm, GELU and Hardswish round with the CPU's own conversion where it has
// AVX512-BF16 (subnormal results become zero); false makes them round in software, as on AVX512
// CPUs without it (the tests of that path). Returns the previous setting.
bool set_native_bf16_rounding(bool allowed);

// int8 products (the int8 mode). Weights are quantised symmetrically per output channel, the input
// per tensor with a scale calibrated beforehand (t4t calibrate-int8); the product runs in oneDNN's
// int8 matmul (VNNI: 4 multiply-adds of int8 pairs per 32-bit lane) and comes out in float32 with the
// scales, bias, activation and residual applied in its epilogue.
struct Int8Weight {
  at::Tensor q;      // [N, K] int8, weight[n, k] ~= q[n, k] * scale[n]
  at::Tensor scale;  // [N] float32: max |weight[n, :]| / 127 (1 for an all-zero row)
};
Int8Weight quantize_weight_int8(const at::Tensor& weight);
// round(x / scale) (half to even) saturated to [-128, 127], as int8; x float32 or bfloat16, any shape.
at::Tensor quantize_int8(const at::Tensor& x, float scale);
// epilogue(dequant(quantize_int8(x, input_scale)) dequant(w)^T + b) [+ residual]: x [..., K] float32
// or bfloat16, the result (and the residual) of x's type, summed in int32 and scaled in float32.
// With a residual the sum is written into its memory when `reuse_residual` (the caller's to give).
// Without oneDNN the same integer products are computed in float (slower, for tests and fallbacks).
at::Tensor linear_int8(const at::Tensor& x, const Int8Weight& w, float input_scale, const at::Tensor& bias,
                       Epilogue epilogue = Epilogue::None, const at::Tensor& residual = at::Tensor(),
                       bool reuse_residual = false);
// The same product of an input already quantised: xq int8 [..., K] (x ~= xq * input_scale), the
// result [..., N] (and the residual) of out_type (float32 or bfloat16).
at::Tensor linear_int8_quantized(const at::Tensor& xq, const Int8Weight& w, float input_scale, const at::Tensor& bias,
                                 at::ScalarType out_type, Epilogue epilogue = Epilogue::None,
                                 const at::Tensor& residual = at::Tensor(), bool reuse_residual = false);
// The patches of a square `kernel` convolution with this stride and zero padding over a channels-last
// grid x [B, H, W, C] (int8, bfloat16 or float32): [B, Ho * Wo, kernel * kernel * C] of x's type,
// each patch in (kh, kw, C) order; multiplied by the weight in that order, the convolution.
at::Tensor gather_patches(const at::Tensor& x, int64_t kernel, int64_t stride, int64_t padding);
// The non-overlapping patches (stride = kernel, no padding; rows and columns past the last whole
// patch dropped, as the convolution drops them) of an NCHW image x [B, C, H, W] (int8, bfloat16 or
// float32): [B, Ho * Wo, C * kernel * kernel] of x's type, each patch in the weight's own (C, kh, kw)
// order. pvt v1's first patch embedding (ATen's reshape copied its runs of `kernel` values at a fifth
// of this speed: 226 against 41 us at 256x256, one thread).
at::Tensor gather_patches_nchw(const at::Tensor& x, int64_t kernel);
// Whether this CPU runs int8 products natively (AVX512-VNNI) through oneDNN. T4T_NO_VNNI=1 in the
// environment makes it answer no, as on a CPU without them (the fallback's tests).
bool cpu_has_int8_products();

// Whether the fast path is compiled in and enabled (T4T_LINEAR unset or "onednn").
bool onednn_linear_enabled();

}  // namespace t4t::kernels
