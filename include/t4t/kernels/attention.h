#pragma once
// Spatial-reduction attention core of the PVT/Trans4Trans blocks, with a fused CPU kernel.
//
// Layout (as the model stores it, heads interleaved in the channel dim):
//   q:  [B, N, C]   queries of all heads; head h = channels h*d .. h*d+d-1, d = C / heads
//   kv: [B, M, 2C]  first C channels: the keys of all heads in the same order; next C: the values
//   result [B, N, C] = concat_h softmax(q_h k_h^T * scale) v_h
//
// The fused kernel never stores the N x M score matrix: it takes tiles of queries against blocks
// of keys with a running (online) softmax, vectorised (AVX-512, AVX2 or plain C++, chosen by the
// CPU's features at run time) and threaded over (batch, head, query tile) with at::parallel_for.
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <string>

namespace t4t::kernels {

enum class AttentionKernel {
  Reference,  // at::matmul + softmax: any device, any dtype, autograd
  Scalar,     // fused, plain C++ (any CPU)
  Avx2,       // fused, AVX2 + FMA
  Avx512,     // fused, AVX-512 (F, BW, DQ, VL)
  Avx512Bf16, // fused, bfloat16 products with float32 sums (AVX512-BF16): ~1e-2 from float32
  Avx512Vnni, // fused, int8 products with int32 sums (AVX512-VNNI and AVX512-BF16), for the int8 mode
};

// Picks the best path: the fused kernel when both tensors are on the CPU, float32 or bfloat16,
// and no gradient is needed (grad mode off or no input requires grad); the reference path
// otherwise (training, other devices). float32 tensors get the best float32 kernel
// (best_attention_kernel()); bfloat16 tensors get avx512_bf16 where the CPU has it, else the
// float32 kernel on the upcast tensors, rounded once at the end.
// The env var T4T_ATTENTION_KERNEL=reference|scalar|avx2|avx512|avx512_bf16|avx512_vnni forces a path:
// "reference" always, a fused one whenever the fused path applies (so avx512_bf16 also runs
// float32 models with bfloat16 products). Throws t4t::Error for bad shapes, or when the forced
// kernel is not supported by this CPU.
at::Tensor attention(const at::Tensor& q, const at::Tensor& kv, int64_t heads, double scale);

// The int8 mode's attention: the avx512_vnni kernel where the CPU has AVX512-VNNI and AVX512-BF16,
// the fused path applies and no kernel is forced; `attention` otherwise. Its products run in int8
// with scales taken at run time, nothing calibrated: the queries per row, the keys per key, the
// values per channel (max |x| / 127) and the softmax's probabilities per row and block of 512 keys
// (their largest / 255, unsigned), the softmax in float32. About 1e-2 from float32, like bfloat16.
at::Tensor attention_int8(const at::Tensor& q, const at::Tensor& kv, int64_t heads, double scale);

// Plain matmul + softmax (the scale is folded into q): any device and dtype, autograd-friendly.
at::Tensor attention_reference(const at::Tensor& q, const at::Tensor& kv, int64_t heads,
                               double scale);

// Runs one given path (for tests and benchmarks). The fused kernels need CPU tensors of float32
// or bfloat16 (the result has the inputs' dtype) and ignore autograd (no grad_fn). Throws t4t::Error when the
// kernel is not available on this CPU or the inputs do not fit it.
at::Tensor attention_with(AttentionKernel kernel, const at::Tensor& q, const at::Tensor& kv,
                          int64_t heads, double scale);

// The kernel `attention` uses on this CPU for float32 (or, with dtype bfloat16, for bfloat16)
// CPU tensors without autograd; honours T4T_ATTENTION_KERNEL.
AttentionKernel selected_attention_kernel(at::ScalarType dtype = at::kFloat);
// The best float32 kernel this CPU supports, ignoring the env var.
AttentionKernel best_attention_kernel();
// Whether this CPU can run the kernel (Reference and Scalar: always).
bool attention_kernel_available(AttentionKernel kernel);

// "reference", "scalar", "avx2", "avx512", "avx512_bf16", "avx512_vnni".
const char* name(AttentionKernel kernel);
// Inverse of name(); throws t4t::Error naming the accepted values.
AttentionKernel parse_attention_kernel(const std::string& text);

}  // namespace t4t::kernels
