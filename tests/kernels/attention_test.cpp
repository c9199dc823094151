// The fused attention kernels against the plain matmul + softmax formula.
#include "t4t/kernels/attention.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "t4t/core/error.h"

namespace t4t::kernels {
namespace {

struct Shape {
  int64_t batch, queries, keys, channels, heads;
};

std::string describe(const Shape& s) {
  return "B=" + std::to_string(s.batch) + " N=" + std::to_string(s.queries) +
         " M=" + std::to_string(s.keys) + " C=" + std::to_string(s.channels) +
         " heads=" + std::to_string(s.heads);
}

// The model's shapes (N reduced) and odd ones: N, M not multiples of the tile or vector width,
// head dims 20, 24, 32, 64, 80, 128, 256, M above the key block (online softmax over blocks).
const std::vector<Shape>& shapes() {
  static const std::vector<Shape> all = {
      {1, 200, 256, 64, 1},   // encoder stage 1: d = 64
      {2, 100, 256, 128, 2},  // encoder stage 2
      {1, 77, 256, 320, 5},   // encoder stage 3
      {1, 64, 256, 512, 8},   // encoder stage 4
      {1, 150, 1024, 64, 2},  // decoder head1: d = 32, four key blocks
      {1, 130, 64, 64, 2},    // decoder head3
      {1, 1, 1, 64, 2},       // one query, one key
      {1, 37, 19, 80, 1},     // d = 80
      {2, 49, 33, 64, 2},
      {1, 5, 300, 256, 2},    // d = 128, a partial key block
      {1, 13, 70, 256, 1},    // d = 256
      {1, 61, 517, 40, 2},    // d = 20: padded head dim, odd key blocks
      {3, 50, 45, 72, 3},     // d = 24
  };
  return all;
}

// the float32 kernels (avx512_bf16 is tested on its own, at its own tolerance)
std::vector<AttentionKernel> fused_kernels() {
  std::vector<AttentionKernel> out;
  for (AttentionKernel k : {AttentionKernel::Scalar, AttentionKernel::Avx2, AttentionKernel::Avx512})
    if (attention_kernel_available(k)) out.push_back(k);
  return out;
}

double max_abs_diff(const at::Tensor& a, const at::Tensor& b) {
  return (a.to(at::kFloat) - b.to(at::kFloat)).abs().max().item<double>();
}

// Sets an environment variable for the lifetime of the object.
class ScopedEnv {
 public:
  ScopedEnv(const char* key, const char* value) : key_(key) {
    if (const char* old = std::getenv(key)) old_ = old;
    ::setenv(key, value, 1);
  }
  ~ScopedEnv() {
    if (old_) ::setenv(key_.c_str(), old_->c_str(), 1);
    else ::unsetenv(key_.c_str());
  }

 private:
  std::string key_;
  std::optional<std::string> old_;
};

TEST(Attention, EveryFusedKernelMatchesTheReference) {
  torch::manual_seed(5);
  for (const Shape& s : shapes()) {
    const at::Tensor q = torch::randn({s.batch, s.queries, s.channels});
    const at::Tensor kv = torch::randn({s.batch, s.keys, 2 * s.channels});
    const double scale = 1.0 / std::sqrt(static_cast<double>(s.channels / s.heads));
    const at::Tensor expected = attention_reference(q, kv, s.heads, scale);
    ASSERT_EQ(expected.sizes(), q.sizes());
    for (AttentionKernel k : fused_kernels()) {
      const at::Tensor got = attention_with(k, q, kv, s.heads, scale);
      ASSERT_EQ(got.sizes(), q.sizes()) << name(k) << " " << describe(s);
      EXPECT_LT(max_abs_diff(got, expected), 1e-5) << name(k) << " " << describe(s);
    }
  }
}

TEST(Attention, PeakedScoresStayAccurate) {
  // large scores: the running max must keep the exponentials in range
  torch::manual_seed(6);
  // (scores up to ~30: here float32 rounding alone moves the float32 reference by ~1e-5, so the
  // kernels are held to the float64 result)
  const at::Tensor q = torch::randn({1, 70, 64}) * 6.0;
  const at::Tensor kv = torch::randn({1, 600, 128});
  const at::Tensor expected =
      attention_reference(q.to(at::kDouble), kv.to(at::kDouble), 2, 0.25);
  for (AttentionKernel k : fused_kernels())
    EXPECT_LT(max_abs_diff(attention_with(k, q, kv, 2, 0.25), expected), 1e-5) << name(k);
}

TEST(Attention, NonContiguousInputs) {
  torch::manual_seed(7);
  const int64_t b = 2, n = 53, m = 70, c = 64, heads = 2;
  // q with a row stride of 3C (a slice of a fused projection), kv a channel slice
  const at::Tensor q_wide = torch::randn({b, n, 3 * c});
  const at::Tensor q_slice = q_wide.slice(2, c, 2 * c);
  const at::Tensor kv_wide = torch::randn({b, m, 3 * c});
  const at::Tensor kv_slice = kv_wide.slice(2, c / 2, c / 2 + 2 * c);
  // transposed storage (channel stride != 1) and a batch stride with a step
  const at::Tensor q_t = torch::randn({b, c, n}).transpose(1, 2);
  const at::Tensor kv_step = torch::randn({2 * b, m, 2 * c}).slice(0, 0, 2 * b, 2);
  ASSERT_FALSE(q_slice.is_contiguous());
  ASSERT_FALSE(kv_slice.is_contiguous());
  ASSERT_NE(q_t.stride(2), 1);
  ASSERT_FALSE(kv_step.is_contiguous());
  const std::vector<std::pair<at::Tensor, at::Tensor>> cases = {
      {q_slice, kv_slice}, {q_t, kv_step}, {q_slice, kv_step}, {q_t, kv_slice}};
  for (const auto& [q, kv] : cases) {
    const at::Tensor expected =
        attention_reference(q.contiguous(), kv.contiguous(), heads, 0.17);
    EXPECT_LT(max_abs_diff(attention_reference(q, kv, heads, 0.17), expected), 1e-6);
    for (AttentionKernel k : fused_kernels())
      EXPECT_LT(max_abs_diff(attention_with(k, q, kv, heads, 0.17), expected), 1e-5) << name(k);
  }
}

TEST(Attention, ThreadCountDoesNotChangeTheResult) {
  torch::manual_seed(8);
  const at::Tensor q = torch::randn({1, 301, 64});
  const at::Tensor kv = torch::randn({1, 300, 128});
  const int threads = at::get_num_threads();
  at::set_num_threads(1);
  const at::Tensor one = attention(q, kv, 2, 0.2);
  at::set_num_threads(2);
  const at::Tensor two = attention(q, kv, 2, 0.2);
  at::set_num_threads(threads);
  EXPECT_TRUE(at::equal(one, two));
}

TEST(Attention, DefaultPicksTheBestKernelOfThisCpu) {
  ScopedEnv env("T4T_ATTENTION_KERNEL", "");
  EXPECT_EQ(selected_attention_kernel(), best_attention_kernel());
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
      __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl"))
    EXPECT_EQ(best_attention_kernel(), AttentionKernel::Avx512);
  else if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))
    EXPECT_EQ(best_attention_kernel(), AttentionKernel::Avx2);
  torch::manual_seed(9);
  const at::Tensor q = torch::randn({1, 40, 64});
  const at::Tensor kv = torch::randn({1, 30, 128});
  torch::NoGradGuard no_grad;
  EXPECT_LT(max_abs_diff(attention(q, kv, 2, 0.2), attention_reference(q, kv, 2, 0.2)), 1e-5);
}

TEST(Attention, EnvVarForcesThePath) {
  torch::manual_seed(10);
  const at::Tensor q = torch::randn({1, 50, 64});
  const at::Tensor kv = torch::randn({1, 40, 128});
  const at::Tensor expected = attention_reference(q, kv, 2, 0.2);
  for (AttentionKernel k : {AttentionKernel::Reference, AttentionKernel::Scalar,
                            AttentionKernel::Avx2, AttentionKernel::Avx512,
                            AttentionKernel::Avx512Bf16, AttentionKernel::Avx512Vnni}) {
    ScopedEnv env("T4T_ATTENTION_KERNEL", name(k));
    if (!attention_kernel_available(k)) {
      // forcing a kernel this CPU lacks is a clear error, not a crash
      EXPECT_THROW(selected_attention_kernel(), Error);
      EXPECT_THROW(attention(q, kv, 2, 0.2), Error);
      EXPECT_THROW(attention_with(k, q, kv, 2, 0.2), Error);
      continue;
    }
    EXPECT_EQ(selected_attention_kernel(), k);
    EXPECT_EQ(selected_attention_kernel(at::kBFloat16), k);
    const double tolerance = k == AttentionKernel::Avx512Bf16   ? 3e-2
                             : k == AttentionKernel::Avx512Vnni ? 4e-2
                                                                : 1e-5;
    EXPECT_LT(max_abs_diff(attention(q, kv, 2, 0.2), expected), tolerance) << name(k);
  }
  {
    ScopedEnv env("T4T_ATTENTION_KERNEL", "fastest");
    try {
      selected_attention_kernel();
      ADD_FAILURE() << "expected t4t::Error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("fastest"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("avx512"), std::string::npos) << e.what();
    }
  }
}

TEST(Attention, ParseAndName) {
  for (AttentionKernel k : {AttentionKernel::Reference, AttentionKernel::Scalar,
                            AttentionKernel::Avx2, AttentionKernel::Avx512,
                            AttentionKernel::Avx512Bf16, AttentionKernel::Avx512Vnni})
    EXPECT_EQ(parse_attention_kernel(name(k)), k);
  EXPECT_THROW(parse_attention_kernel("AVX512"), Error);
  EXPECT_TRUE(attention_kernel_available(AttentionKernel::Reference));
  EXPECT_TRUE(attention_kernel_available(AttentionKernel::Scalar));
}

TEST(Attention, GradModeUsesTheReferencePathAndGradientsFlow) {
  ScopedEnv env("T4T_ATTENTION_KERNEL", "");
  torch::manual_seed(11);
  const at::Tensor q0 = torch::randn({2, 30, 64});
  const at::Tensor kv0 = torch::randn({2, 20, 128});
  const at::Tensor weight = torch::randn({2, 30, 64});

  const at::Tensor q = q0.clone().requires_grad_(true);
  const at::Tensor kv = kv0.clone().requires_grad_(true);
  const at::Tensor out = attention(q, kv, 2, 0.3);
  ASSERT_TRUE(out.requires_grad());
  (out * weight).sum().backward();
  ASSERT_TRUE(q.grad().defined());
  ASSERT_TRUE(kv.grad().defined());

  const at::Tensor q_ref = q0.clone().requires_grad_(true);
  const at::Tensor kv_ref = kv0.clone().requires_grad_(true);
  (attention_reference(q_ref, kv_ref, 2, 0.3) * weight).sum().backward();
  EXPECT_LT(max_abs_diff(q.grad(), q_ref.grad()), 1e-6);
  EXPECT_LT(max_abs_diff(kv.grad(), kv_ref.grad()), 1e-6);
  EXPECT_GT(kv.grad().abs().sum().item<double>(), 0.0);

  // the same inputs under NoGradGuard take the fused kernel (no graph)
  torch::NoGradGuard no_grad;
  const at::Tensor fused = attention(q, kv, 2, 0.3);
  EXPECT_FALSE(fused.requires_grad());
  EXPECT_LT(max_abs_diff(fused, out.detach()), 1e-5);
}

// A reduced-precision kernel on every shape of shapes() (random values, the models' 1/sqrt(d) scale):
// float32 out of float32 in, q's shape, within max_error of the exact formula and mean_error on average.
void expect_close_on_every_shape(AttentionKernel kernel, double max_error, double mean_error) {
  for (const Shape& s : shapes()) {
    const at::Tensor q = torch::randn({s.batch, s.queries, s.channels});
    const at::Tensor kv = torch::randn({s.batch, s.keys, 2 * s.channels});
    const double scale = 1.0 / std::sqrt(static_cast<double>(s.channels / s.heads));
    const at::Tensor expected = attention_reference(q, kv, s.heads, scale);
    const at::Tensor got = attention_with(kernel, q, kv, s.heads, scale);
    ASSERT_EQ(got.scalar_type(), at::kFloat) << name(kernel);
    ASSERT_EQ(got.sizes(), q.sizes()) << name(kernel);
    EXPECT_LT(max_abs_diff(got, expected), max_error) << name(kernel) << " " << describe(s);
    EXPECT_LT((got - expected).abs().mean().item<double>(), mean_error) << name(kernel) << " " << describe(s);
  }
}

TEST(Attention, BFloat16KernelIsCloseToFloat32) {
  if (!attention_kernel_available(AttentionKernel::Avx512Bf16)) GTEST_SKIP() << "no AVX512-BF16";
  torch::manual_seed(14);
  // bfloat16 has 8 bits of mantissa (2^-8 = 4e-3 relative): here ~3e-3 at most, ~3e-4 on
  // average, less than eager bfloat16 attention
  expect_close_on_every_shape(AttentionKernel::Avx512Bf16, 2e-2, 3e-3);
  // bfloat16 tensors pick this kernel by default
  ScopedEnv env("T4T_ATTENTION_KERNEL", "");
  EXPECT_EQ(selected_attention_kernel(at::kBFloat16), AttentionKernel::Avx512Bf16);
  EXPECT_EQ(selected_attention_kernel(at::kFloat), best_attention_kernel());
}

// The bfloat16 kernel offsets each query's scores by the bound |q| max|k| instead of their running
// maximum; where that bound is far above the true scores (here head 0's keys are long along
// channels its queries do not use: the bound is ~200 in log2 units above every score, the
// probabilities would all flush to 0) the rows are computed again with the running maximum. Head
// 1 is ordinary and keeps the bound.
struct FarBound {
  at::Tensor q, kv;
};
// 2 heads of 32 channels; head 0's keys 200 times longer along the 16 channels its queries are 0 on
FarBound far_bound_inputs(int64_t keys) {
  FarBound f{torch::randn({2, 100, 64}), torch::randn({2, keys, 128})};
  f.q.slice(2, 16, 32).zero_();
  f.kv.slice(2, 16, 32).mul_(200.0);
  return f;
}

TEST(Attention, BFloat16KernelWhereTheNormBoundIsFarAboveTheScores) {
  if (!attention_kernel_available(AttentionKernel::Avx512Bf16)) GTEST_SKIP() << "no AVX512-BF16";
  torch::manual_seed(15);
  for (int64_t keys : {40, 600}) {
    const auto [q, kv] = far_bound_inputs(keys);
    const double scale = 1.0 / std::sqrt(32.0);
    const at::Tensor expected = attention_reference(q, kv, 2, scale);
    const at::Tensor got = attention_with(AttentionKernel::Avx512Bf16, q, kv, 2, scale);
    ASSERT_TRUE(torch::isfinite(got).all().item<bool>()) << keys << " keys";
    EXPECT_LT(max_abs_diff(got, expected), 2e-2) << keys << " keys";
    EXPECT_LT((got - expected).abs().mean().item<double>(), 3e-3) << keys << " keys";
  }
}

TEST(Attention, BFloat16TensorsGiveBFloat16) {
  torch::manual_seed(12);
  const at::Tensor q = torch::randn({1, 90, 64}).to(at::kBFloat16);
  const at::Tensor kv = torch::randn({1, 70, 128}).to(at::kBFloat16);
  const at::Tensor expected = attention_reference(q.to(at::kFloat), kv.to(at::kFloat), 2, 0.2);
  torch::NoGradGuard no_grad;
  const at::Tensor got = attention(q, kv, 2, 0.2);
  EXPECT_EQ(got.scalar_type(), at::kBFloat16);
  EXPECT_LT(max_abs_diff(got, expected), 3e-2);
  // the float32 kernels compute in float32 and round once: 2^-8 relative
  for (AttentionKernel k : fused_kernels()) {
    const at::Tensor out = attention_with(k, q, kv, 2, 0.2);
    EXPECT_EQ(out.scalar_type(), at::kBFloat16);
    EXPECT_LT(max_abs_diff(out, expected), 1e-2) << name(k);
  }
  if (attention_kernel_available(AttentionKernel::Avx512Bf16)) {
    // it reads bfloat16 tensors (here strided slices) directly: the same as from float32 copies
    const at::Tensor q_wide = torch::randn({2, 41, 192}).to(at::kBFloat16);
    const at::Tensor kv_wide = torch::randn({2, 37, 192}).to(at::kBFloat16);
    const at::Tensor qs = q_wide.slice(2, 64, 128), kvs = kv_wide.slice(2, 32, 160);
    const at::Tensor native = attention_with(AttentionKernel::Avx512Bf16, qs, kvs, 2, 0.2);
    EXPECT_EQ(native.scalar_type(), at::kBFloat16);
    const at::Tensor via_float = attention_with(AttentionKernel::Avx512Bf16, qs.to(at::kFloat),
                                                kvs.to(at::kFloat), 2, 0.2);
    EXPECT_TRUE(at::equal(native, via_float.to(at::kBFloat16)));
  }
}

TEST(Attention, OtherDtypesUseTheReference) {
  torch::manual_seed(13);
  const at::Tensor q = torch::randn({1, 20, 32}, at::kDouble);
  const at::Tensor kv = torch::randn({1, 10, 64}, at::kDouble);
  torch::NoGradGuard no_grad;
  const at::Tensor got = attention(q, kv, 2, 0.2);
  EXPECT_EQ(got.scalar_type(), at::kDouble);
  EXPECT_LT(max_abs_diff(got, attention_reference(q, kv, 2, 0.2)), 1e-12);
  EXPECT_THROW(attention_with(AttentionKernel::Scalar, q, kv, 2, 0.2), Error);
}

TEST(Attention, EmptyQueries) {
  const at::Tensor q = torch::zeros({1, 0, 64});
  const at::Tensor kv = torch::randn({1, 10, 128});
  for (AttentionKernel k : fused_kernels())
    EXPECT_EQ(attention_with(k, q, kv, 2, 0.2).sizes(), q.sizes());
}

TEST(Attention, BadShapesAreClearErrors) {
  const at::Tensor q = torch::randn({1, 20, 64});
  const at::Tensor kv = torch::randn({1, 10, 128});
  auto expect_error = [](const std::function<void()>& call, const std::string& needle) {
    try {
      call();
      ADD_FAILURE() << "expected t4t::Error mentioning '" << needle << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  for (AttentionKernel k : {AttentionKernel::Reference, AttentionKernel::Scalar}) {
    expect_error([&] { attention_with(k, q[0], kv, 2, 0.2); }, "q must be [B, N, C]");
    expect_error([&] { attention_with(k, q, kv[0], 2, 0.2); }, "kv must be [B, M, 2C]");
    expect_error([&] { attention_with(k, q, kv, 3, 0.2); }, "multiple of heads");
    expect_error([&] { attention_with(k, q, kv, 0, 0.2); }, "heads must be positive");
    expect_error([&] { attention_with(k, q, torch::randn({1, 10, 64}), 2, 0.2); }, "2C = 128");
    expect_error([&] { attention_with(k, q, torch::randn({2, 10, 128}), 2, 0.2); },
                 "same batch size");
    expect_error([&] { attention_with(k, q, torch::randn({1, 0, 128}), 2, 0.2); }, "no tokens");
    expect_error([&] { attention_with(k, q, kv.to(at::kDouble), 2, 0.2); }, "same dtype");
    expect_error([&] { attention_with(k, q.to(at::kInt), kv.to(at::kInt), 2, 0.2); },
                 "floating point");
  }
  expect_error([&] { attention(q, kv, 3, 0.2); }, "multiple of heads");
}

// The int8 mode's kernel: int8 products with scales taken at run time (queries per row, keys per
// key, values per channel, the probabilities per row and key block), the softmax in float32.
TEST(Attention, Int8KernelIsCloseToFloat32) {
  if (!attention_kernel_available(AttentionKernel::Avx512Vnni)) GTEST_SKIP() << "no AVX512-VNNI";
  torch::manual_seed(16);
  // here at most 2.3e-2, 0.6e-3 to 2.3e-3 on average: about four times bfloat16's error (more
  // where the softmax is more peaked than the models' 1/sqrt(d) gives: eight times at 0.3 here)
  expect_close_on_every_shape(AttentionKernel::Avx512Vnni, 4e-2, 4e-3);
  // a negative scale (the bound holds either way), and one thread against two: the same result
  const at::Tensor q = torch::randn({1, 300, 64}), kv = torch::randn({1, 700, 128});
  const double scale = -1.0 / std::sqrt(32.0);
  EXPECT_LT(max_abs_diff(attention_with(AttentionKernel::Avx512Vnni, q, kv, 2, scale),
                         attention_reference(q, kv, 2, scale)),
            4e-2);
  const int threads = at::get_num_threads();
  at::set_num_threads(1);
  const at::Tensor one = attention_with(AttentionKernel::Avx512Vnni, q, kv, 2, 0.2);
  at::set_num_threads(2);
  const at::Tensor two = attention_with(AttentionKernel::Avx512Vnni, q, kv, 2, 0.2);
  at::set_num_threads(threads);
  EXPECT_TRUE(at::equal(one, two));
}

// Where the bound is far above the scores (head 0 as in the bfloat16 test above) the int8 kernel's
// probabilities underflow: those tasks are computed by the bfloat16 kernel, exactly as it computes
// them; head 1's keep int8.
TEST(Attention, Int8KernelWhereTheNormBoundIsFarAboveTheScores) {
  if (!attention_kernel_available(AttentionKernel::Avx512Vnni)) GTEST_SKIP() << "no AVX512-VNNI";
  torch::manual_seed(17);
  for (int64_t keys : {40, 600}) {
    const auto [q, kv] = far_bound_inputs(keys);
    const double scale = 1.0 / std::sqrt(32.0);
    const at::Tensor expected = attention_reference(q, kv, 2, scale);
    const at::Tensor got = attention_with(AttentionKernel::Avx512Vnni, q, kv, 2, scale);
    const at::Tensor bf16 = attention_with(AttentionKernel::Avx512Bf16, q, kv, 2, scale);
    ASSERT_TRUE(torch::isfinite(got).all().item<bool>()) << keys << " keys";
    EXPECT_LT(max_abs_diff(got, expected), 4e-2) << keys << " keys";
    EXPECT_TRUE(at::equal(got.slice(2, 0, 32), bf16.slice(2, 0, 32))) << keys << " keys";
    EXPECT_FALSE(at::equal(got.slice(2, 32, 64), bf16.slice(2, 32, 64))) << keys << " keys";
  }
}

// A value that is not finite sends the problem to the bfloat16 kernel (which propagates it as the
// float32 formula does) instead of a quantisation of infinity.
TEST(Attention, Int8KernelWithValuesThatAreNotFinite) {
  if (!attention_kernel_available(AttentionKernel::Avx512Vnni)) GTEST_SKIP() << "no AVX512-VNNI";
  torch::manual_seed(18);
  for (const double bad : {std::nan(""), static_cast<double>(INFINITY)}) {
    const at::Tensor q = torch::randn({1, 60, 64});
    at::Tensor kv = torch::randn({1, 50, 128});
    kv[0][7][70] = bad;  // a value of head 0
    const at::Tensor got = attention_with(AttentionKernel::Avx512Vnni, q, kv, 2, 0.2).slice(2, 0, 32);
    const at::Tensor bf16 = attention_with(AttentionKernel::Avx512Bf16, q, kv, 2, 0.2).slice(2, 0, 32);
    // head 0 as the bfloat16 kernel computes it: value channel 6 not finite for every query
    EXPECT_FALSE(torch::isfinite(got.select(2, 6)).any().item<bool>()) << bad;
    EXPECT_TRUE(at::equal(torch::isnan(got), torch::isnan(bf16))) << bad;
    EXPECT_TRUE(at::equal(torch::nan_to_num(got, 0.0, 1.0, -1.0), torch::nan_to_num(bf16, 0.0, 1.0, -1.0))) << bad;
  }
  at::Tensor q = torch::randn({1, 60, 64});
  q[0][3][5] = std::nan("");  // a query: its tile goes to the bfloat16 kernel, the rest stays int8
  const at::Tensor kv = torch::randn({1, 50, 128});
  const at::Tensor got = attention_with(AttentionKernel::Avx512Vnni, q, kv, 2, 0.2);
  EXPECT_TRUE(torch::isnan(got[0][3].slice(0, 0, 32)).all().item<bool>());
  EXPECT_EQ(torch::isnan(got).sum().item<int64_t>(), 32);
}

TEST(Attention, Int8KernelReadsAndWritesBFloat16) {
  if (!attention_kernel_available(AttentionKernel::Avx512Vnni)) GTEST_SKIP() << "no AVX512-VNNI";
  torch::manual_seed(19);
  const at::Tensor q_wide = torch::randn({2, 41, 192}).to(at::kBFloat16);
  const at::Tensor kv_wide = torch::randn({2, 37, 192}).to(at::kBFloat16);
  const at::Tensor qs = q_wide.slice(2, 64, 128), kvs = kv_wide.slice(2, 32, 160);
  const at::Tensor native = attention_with(AttentionKernel::Avx512Vnni, qs, kvs, 2, 0.2);
  EXPECT_EQ(native.scalar_type(), at::kBFloat16);
  const at::Tensor via_float =
      attention_with(AttentionKernel::Avx512Vnni, qs.to(at::kFloat), kvs.to(at::kFloat), 2, 0.2);
  EXPECT_TRUE(at::equal(native, via_float.to(at::kBFloat16)));
  EXPECT_LT(max_abs_diff(native, attention_reference(qs.to(at::kFloat), kvs.to(at::kFloat), 2, 0.2)), 4e-2);
}

// attention_int8 (the int8 mode's entry): this kernel where the CPU has it, a forced kernel where
// T4T_ATTENTION_KERNEL names one, the reference where a gradient is needed.
TEST(Attention, Int8EntryPicksTheKernel) {
  torch::manual_seed(20);
  const at::Tensor q = torch::randn({1, 70, 64}), kv = torch::randn({1, 90, 128});
  {
    ScopedEnv env("T4T_ATTENTION_KERNEL", "");
    torch::NoGradGuard no_grad;
    const at::Tensor got = attention_int8(q, kv, 2, 0.2);
    if (attention_kernel_available(AttentionKernel::Avx512Vnni))
      EXPECT_TRUE(at::equal(got, attention_with(AttentionKernel::Avx512Vnni, q, kv, 2, 0.2)));
    else  // without AVX512-VNNI: the kernel the other modes use
      EXPECT_TRUE(at::equal(got, attention(q, kv, 2, 0.2)));
  }
  {
    // the branch of a CPU without it: what `attention` would run
    ScopedEnv env("T4T_ATTENTION_KERNEL", name(best_attention_kernel()));
    torch::NoGradGuard no_grad;
    EXPECT_TRUE(at::equal(attention_int8(q, kv, 2, 0.2), attention_with(best_attention_kernel(), q, kv, 2, 0.2)));
  }
  ScopedEnv env("T4T_ATTENTION_KERNEL", "");
  const at::Tensor qg = q.clone().requires_grad_(true);
  const at::Tensor out = attention_int8(qg, kv, 2, 0.2);
  EXPECT_TRUE(out.requires_grad());
  EXPECT_LT(max_abs_diff(out.detach(), attention_reference(q, kv, 2, 0.2)), 1e-6);
}

}  // namespace
}  // namespace t4t::kernels
