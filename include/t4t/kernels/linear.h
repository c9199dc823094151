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
at::Tensor linear(const at::Tensor& x, const at::Tensor& weight, const at::Tensor& bias,
                  Epilogue epilogue = Epilogue::None);

// residual + (x W^T + b). With `reuse_residual` the sum is written into residual's own memory when
// the fast path applies (the caller owns it and needs the old values no more).
at::Tensor linear_residual(const at::Tensor& x, const at::Tensor& weight, const at::Tensor& bias,
                           const at::Tensor& residual, bool reuse_residual);

// LayerNorm over the last dim (weight and bias [C]) through oneDNN's layer normalisation, 1.5-3x
// faster than ATen's on the model's shapes; other inputs take at::layer_norm.
at::Tensor layer_norm(const at::Tensor& x, const at::Tensor& weight, const at::Tensor& bias, double eps);

// The exact (erf) GELU, in place where the fast path applies, else out of place; returns the result.
at::Tensor gelu(at::Tensor x);

// Whether the fast path is compiled in and enabled (T4T_LINEAR unset or "onednn").
bool onednn_linear_enabled();

}  // namespace t4t::kernels
