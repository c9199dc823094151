#pragma once
// Private interface between the attention dispatcher (attention.cpp) and the per-ISA kernels.
// The kernel files include no ATen header, so that nothing they instantiate is compiled for an
// instruction set the running CPU may lack (see attention_kernel_inl.h).
#include <cstdint>
#include <functional>

namespace t4t::kernels::detail {

// One float32 attention problem over raw memory. The channel stride is 1 for all three tensors.
struct AttentionProblem {
  const float* q = nullptr;  // [B, N, C]
  int64_t q_batch_stride = 0, q_row_stride = 0;
  const float* kv = nullptr;  // [B, M, 2C]
  int64_t kv_batch_stride = 0, kv_row_stride = 0;
  float* out = nullptr;  // [B, N, C]
  int64_t out_batch_stride = 0, out_row_stride = 0;
  // attention_avx512_bf16 and _vnni only: bfloat16 tensors instead of q, kv, out (same strides)
  const uint16_t* q_bf16 = nullptr;
  const uint16_t* kv_bf16 = nullptr;
  uint16_t* out_bf16 = nullptr;
  int64_t batch = 0, queries = 0, keys = 0, heads = 0, head_dim = 0;
  float scale = 1.0f;
};

// Runs fn over [0, n) split into contiguous chunks on the ATen thread pool.
void parallel_tasks(int64_t n, const std::function<void(int64_t begin, int64_t end)>& fn);

void attention_scalar_f32(const AttentionProblem& problem);
void attention_avx2_f32(const AttentionProblem& problem);
void attention_avx512_f32(const AttentionProblem& problem);
// float32 (or, with the *_bf16 pointers set, bfloat16) in and out, bfloat16 products
void attention_avx512_bf16(const AttentionProblem& problem);
// the same types, int8 products (AVX512-VNNI; AVX512-BF16 for the tasks it hands back)
void attention_avx512_vnni(const AttentionProblem& problem);

}  // namespace t4t::kernels::detail
