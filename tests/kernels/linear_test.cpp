// The inference linear layers (oneDNN with fused epilogues) against the plain ATen formulas.
#include "t4t/kernels/attention.h"
#include "t4t/kernels/linear.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <array>
#include <cmath>
#include <thread>
#include <vector>

namespace t4t::kernels {
namespace {

struct LinearShape {
  std::vector<int64_t> x;  // input shape, last dim = K
  int64_t n;
};

// The model's products (tokens reduced) and odd sizes that fit no vector width.
const std::vector<LinearShape>& linear_shapes() {
  static const std::vector<LinearShape> all = {
      {{1, 300, 64}, 512},  {{1, 300, 512}, 64}, {{2, 77, 128}, 128}, {{1, 50, 320}, 1280},
      {{1, 33, 1280}, 320}, {{1, 7, 13}, 5},     {{1, 1, 1}, 1},      {{3, 17}, 29},
  };
  return all;
}

double max_diff(const torch::Tensor& a, const torch::Tensor& b) { return (a - b).abs().max().item<double>(); }

TEST(KernelsLinear, EqualsAtenWithEveryEpilogue) {
  torch::manual_seed(3);
  torch::NoGradGuard no_grad;
  for (const auto& s : linear_shapes()) {
    const int64_t k = s.x.back();
    const torch::Tensor x = torch::randn(s.x), w = torch::randn({s.n, k}) / std::sqrt(double(k)), b = torch::randn({s.n});
    const torch::Tensor plain = torch::linear(x, w, b);
    for (bool with_bias : {true, false}) {
      const torch::Tensor bias = with_bias ? b : torch::Tensor();
      const torch::Tensor ref = with_bias ? plain : torch::linear(x, w);
      const torch::Tensor y = linear(x, w, bias);
      ASSERT_EQ(y.sizes(), ref.sizes());
      EXPECT_LT(max_diff(y, ref), 1e-5) << "K=" << k << " N=" << s.n << " bias " << with_bias;
      EXPECT_LT(max_diff(linear(x, w, bias, Epilogue::Gelu), torch::gelu(ref)), 1e-5) << "K=" << k;
      EXPECT_LT(max_diff(linear(x, w, bias, Epilogue::Hardswish), torch::hardswish(ref)), 1e-5) << "K=" << k;
    }
  }
}

// The weights are packed into the products' own layout once per weight and kept: a weight changed
// in place, a second weight, another number of rows (another primitive, maybe another layout) and an
// inference tensor (a weight derived under InferenceMode, which has no version) all give their own
// product, in float32 and bfloat16.
TEST(KernelsLinear, PackedWeightsFollowTheirWeight) {
  torch::manual_seed(9);
  torch::NoGradGuard no_grad;
  for (const auto type : {torch::kFloat, torch::kBFloat16}) {
    const double tol = type == torch::kFloat ? 1e-4 : 0.1;
    torch::Tensor w = (torch::randn({96, 64}) / 8).to(type);
    const torch::Tensor b = torch::randn({96}).to(type);
    for (int64_t rows : {300, 7, 300}) {
      const torch::Tensor x = torch::randn({1, rows, 64}).to(type);
      EXPECT_LT(max_diff(linear(x, w, b).to(torch::kFloat), torch::linear(x, w, b).to(torch::kFloat)), tol) << rows;
    }
    const torch::Tensor x = torch::randn({1, 300, 64}).to(type);
    w.mul_(-2.0);  // in place: a new version
    EXPECT_LT(max_diff(linear(x, w, b).to(torch::kFloat), torch::linear(x, w, b).to(torch::kFloat)), 2 * tol);
    const torch::Tensor w2 = (torch::randn({96, 64}) / 8).to(type);
    EXPECT_LT(max_diff(linear(x, w2, b).to(torch::kFloat), torch::linear(x, w2, b).to(torch::kFloat)), tol);
    torch::Tensor derived;
    {
      torch::InferenceMode guard;
      derived = w2 * 0.5;
      ASSERT_TRUE(derived.is_inference());
      EXPECT_LT(max_diff(linear(x, derived, b).to(torch::kFloat), torch::linear(x, derived, b).to(torch::kFloat)), tol);
    }
  }
}

TEST(KernelsLinear, ResidualIsAddedAndReusedOnlyWhenAsked) {
  torch::manual_seed(4);
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::randn({2, 40, 64}), w = torch::randn({96, 64}) / 8, b = torch::randn({96});
  const torch::Tensor residual = torch::randn({2, 40, 96});
  const torch::Tensor before = residual.clone();
  const torch::Tensor ref = residual + torch::linear(x, w, b);

  const torch::Tensor kept = linear_residual(x, w, b, residual, /*reuse=*/false);
  EXPECT_LT(max_diff(kept, ref), 1e-5);
  EXPECT_TRUE(torch::equal(residual, before)) << "the residual changed although reuse was off";
  EXPECT_NE(kept.data_ptr(), residual.data_ptr());

  torch::Tensor owned = residual.clone();
  const torch::Tensor reused = linear_residual(x, w, b, owned, /*reuse=*/true);
  EXPECT_LT(max_diff(reused, ref), 1e-5);
  if (onednn_linear_enabled()) EXPECT_EQ(reused.data_ptr(), owned.data_ptr());

  // no bias, and an input that is not contiguous (a transposed view)
  const torch::Tensor xt = torch::randn({64, 40}).t();
  EXPECT_LT(max_diff(linear_residual(xt, w, torch::Tensor(), before.select(0, 0), false),
                     before.select(0, 0) + torch::linear(xt, w)),
            1e-5);
}

TEST(KernelsLinear, GeluInPlaceEqualsAten) {
  torch::NoGradGuard no_grad;
  torch::Tensor x = torch::linspace(-12, 12, 100003);
  const torch::Tensor ref = torch::gelu(x);
  const torch::Tensor y = t4t::kernels::gelu(x);
  EXPECT_LT(max_diff(y, ref), 1e-6);
  if (onednn_linear_enabled()) EXPECT_EQ(y.data_ptr(), x.data_ptr());
  // a view that is not contiguous: out of place, still right
  torch::Tensor m = torch::randn({30, 20});
  const torch::Tensor mt = m.t();
  EXPECT_LT(max_diff(t4t::kernels::gelu(mt), torch::gelu(m).t()), 1e-6);
  // bfloat16 (the mode's pvtv2 MLPs): in place too, within one bfloat16 rounding of the exact GELU
  torch::Tensor xb = x.to(torch::kBFloat16);
  const torch::Tensor exact = torch::gelu(xb.to(torch::kFloat));
  const torch::Tensor yb = t4t::kernels::gelu(xb);
  ASSERT_EQ(yb.scalar_type(), torch::kBFloat16);
  if (onednn_linear_enabled()) EXPECT_EQ(yb.data_ptr(), xb.data_ptr());
  EXPECT_TRUE(((yb.to(torch::kFloat) - exact).abs() <= exact.abs() / 128 + 1e-6).all().item<bool>())
      << "worst " << max_diff(yb.to(torch::kFloat), exact);
}

// bfloat16 with GELU (the bfloat16 mode's pvt v1 MLPs): the product rounded to bfloat16, then the GELU
// pass over it in place (t4t's, where the CPU has AVX-512): equal to the two calls bit for bit, and
// within one bfloat16 rounding of the exact GELU of the rounded product.
TEST(KernelsLinear, Bfloat16GeluIsThePassOverTheRoundedProduct) {
  if (!onednn_linear_enabled()) GTEST_SKIP() << "T4T_LINEAR=aten: ATen's bfloat16 kernels";
  torch::NoGradGuard no_grad;
  torch::manual_seed(12);
  auto bf = [](const torch::Tensor& t) { return t.to(torch::kBFloat16); };
  for (const auto& [m, k, n] : std::vector<std::tuple<int64_t, int64_t, int64_t>>{{300, 64, 512}, {7, 33, 19}, {1, 128, 1024}}) {
    const torch::Tensor x = bf(torch::randn({1, m, k})), w = bf(torch::randn({n, k}) / std::sqrt(double(k))), b = bf(torch::randn({n}));
    const torch::Tensor y = linear(x, w, b, Epilogue::Gelu), product = linear(x, w, b);
    ASSERT_EQ(y.scalar_type(), torch::kBFloat16);
    // (without AVX-512 oneDNN's post-op computes it from the float32 sums: not the same bits)
    if (t4t::kernels::attention_kernel_available(t4t::kernels::AttentionKernel::Avx512))
      EXPECT_TRUE(torch::equal(y, t4t::kernels::gelu(product.clone()))) << m << "x" << k << "x" << n;
    const torch::Tensor exact = torch::gelu(product.to(torch::kFloat));
    EXPECT_TRUE(((y.to(torch::kFloat) - exact).abs() <= exact.abs() / 256 + 1e-5).all().item<bool>())
        << m << "x" << k << "x" << n << ": worst " << max_diff(y.to(torch::kFloat), exact);
  }
}

TEST(KernelsLinear, GradientsTakeTheAtenPath) {
  // with autograd the result must carry a gradient function and the gradients must be right
  const torch::Tensor w = torch::randn({8, 6}).requires_grad_(true), b = torch::randn({8}).requires_grad_(true);
  const torch::Tensor x = torch::randn({5, 6});
  const torch::Tensor y = linear(x, w, b, Epilogue::Gelu);
  ASSERT_TRUE(y.requires_grad());
  y.sum().backward();
  const torch::Tensor w2 = w.detach().clone().requires_grad_(true), b2 = b.detach().clone().requires_grad_(true);
  torch::gelu(torch::linear(x, w2, b2)).sum().backward();
  EXPECT_LT(max_diff(w.grad(), w2.grad()), 1e-6);
  EXPECT_LT(max_diff(b.grad(), b2.grad()), 1e-6);
}

TEST(KernelsLinear, OtherDtypesTakeTheAtenPath) {
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::randn({4, 16}, torch::kDouble), w = torch::randn({3, 16}, torch::kDouble);
  const torch::Tensor y = linear(x, w, torch::Tensor(), Epilogue::Gelu);
  EXPECT_EQ(y.scalar_type(), torch::kDouble);
  EXPECT_LT(max_diff(y, torch::gelu(torch::linear(x, w))), 1e-12);
}

TEST(KernelsLinear, Bfloat16ProductsAndNormsAreCloseToFloat32) {
  // the bfloat16 mode: inputs, weights and results in bfloat16, sums in float32
  torch::NoGradGuard no_grad;
  torch::manual_seed(9);
  const torch::Tensor x = torch::randn({1, 300, 64}), w = torch::randn({128, 64}) * 0.1, b = torch::randn({128});
  auto bf = [](const torch::Tensor& t) { return t.to(torch::kBFloat16); };
  for (Epilogue e : {Epilogue::None, Epilogue::Gelu, Epilogue::Hardswish}) {
    const torch::Tensor y = linear(bf(x), bf(w), bf(b), e);
    ASSERT_EQ(y.scalar_type(), torch::kBFloat16);
    const torch::Tensor expected = linear(bf(x).to(torch::kFloat), bf(w).to(torch::kFloat), bf(b).to(torch::kFloat), e);
    EXPECT_LT(max_diff(y.to(torch::kFloat), expected), 0.05) << "epilogue " << static_cast<int>(e);
  }
  const torch::Tensor r = torch::randn({1, 300, 128});
  const torch::Tensor sum = linear_residual(bf(x), bf(w), bf(b), bf(r), false);
  EXPECT_LT(max_diff(sum.to(torch::kFloat), r + torch::linear(x, w, b)), 0.1);
  const torch::Tensor g = torch::randn({64}), s = torch::randn({64});
  const torch::Tensor n = layer_norm(bf(x), bf(g), bf(s), 1e-6);
  ASSERT_EQ(n.scalar_type(), torch::kBFloat16);
  EXPECT_LT(max_diff(n.to(torch::kFloat), torch::layer_norm(x, {64}, g, s, 1e-6)), 0.1);
}

TEST(KernelsLinear, LayerNormEqualsAten) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(8);
  for (const auto& shape : std::vector<std::vector<int64_t>>{{1, 4096, 64}, {2, 77, 320}, {5, 3}, {1, 1, 512}}) {
    const int64_t c = shape.back();
    const torch::Tensor x = torch::randn(shape) * 3 + 1, w = torch::randn({c}), b = torch::randn({c});
    for (double eps : {1e-5, 1e-6})
      EXPECT_LT(max_diff(layer_norm(x, w, b, eps), torch::layer_norm(x, {c}, w, b, eps)), 1e-5) << c << " eps " << eps;
  }
  // not contiguous, other dtype, gradients: the ATen path, same results
  const torch::Tensor m = torch::randn({16, 24}), w = torch::randn({16}), b = torch::randn({16});
  EXPECT_LT(max_diff(layer_norm(m.t(), w, b, 1e-5), torch::layer_norm(m.t(), {16}, w, b, 1e-5)), 1e-5);
  const torch::Tensor d = m.to(torch::kDouble);
  EXPECT_EQ(layer_norm(d, w.to(torch::kDouble).slice(0, 0, 16).repeat({2}).slice(0, 0, 24), torch::zeros({24}, torch::kDouble), 1e-5).scalar_type(), torch::kDouble);
  torch::AutoGradMode grad(true);
  const torch::Tensor wg = torch::randn({24}).requires_grad_(true);
  layer_norm(m, wg, torch::zeros({24}), 1e-5).sum().backward();
  EXPECT_TRUE(wg.grad().defined());
}

// bfloat16 LayerNorm, GELU and Hardswish (t4t's AVX512 kernels where the CPU has AVX512, else
// oneDNN): the float32 formula on the same bfloat16 values, rounded once, so within one bfloat16
// rounding (2^-8 relative) of it, for every channel count (tails of 1-15 channels, rows taken four
// at a time and one at a time), and NaN stays NaN. (ATen's own bfloat16 LayerNorm, under
// T4T_LINEAR=aten, rounds more than once and is not held to this.)
TEST(KernelsLinear, Bfloat16NormsAndActivationsAreTheFloatOnesRoundedOnce) {
  if (!onednn_linear_enabled()) GTEST_SKIP() << "T4T_LINEAR=aten: ATen's bfloat16 kernels";
  // both roundings: the CPU's conversion (where it has AVX512-BF16) and the software one
  for (const bool native : {true, false}) {
    SCOPED_TRACE(native ? "native bfloat16 conversion where the CPU has it" : "software rounding");
    const bool before = set_native_bf16_rounding(native);
    torch::NoGradGuard no_grad;
    torch::manual_seed(21);
    auto bf = [](const torch::Tensor& t) { return t.to(torch::kBFloat16); };
    // (plus 1e-5 where the scale and the shift nearly cancel: float32's own rounding of the mean ~40)
    auto within_one_rounding = [](const torch::Tensor& got, const torch::Tensor& exact) {
      return ((got.to(torch::kFloat) - exact).abs() <= exact.abs() / 256 + 1e-5).all().item<bool>();
    };
    for (const auto& shape : std::vector<std::vector<int64_t>>{
             {1, 4096, 64}, {1, 7, 64}, {2, 9, 128}, {2, 77, 320}, {5, 3}, {1, 1, 512}, {7, 20}, {1, 9, 33}, {3, 1},
             {1, 6, 1280}}) {
      const int64_t c = shape.back();
      // an offset far above the spread: the variance must not come from E[x^2] - E[x]^2
      const torch::Tensor x = bf(torch::randn(shape) * 3 + 40), w = bf(torch::randn({c})), b = bf(torch::randn({c}));
      const torch::Tensor exact =
          torch::layer_norm(x.to(torch::kFloat), {c}, w.to(torch::kFloat), b.to(torch::kFloat), 1e-5);
      const torch::Tensor got = layer_norm(x, w, b, 1e-5);
      ASSERT_EQ(got.scalar_type(), torch::kBFloat16);
      ASSERT_EQ(got.sizes(), x.sizes());
      EXPECT_TRUE(within_one_rounding(got, exact))
          << c << " channels: worst " << max_diff(got.to(torch::kFloat), exact);
    }
    // a NaN spoils its row only (also in a block of 16 rows normalised together)
    for (const int64_t c : {int64_t{40}, int64_t{64}}) {
      torch::Tensor x = bf(torch::randn({32, c}));
      x[2][7] = std::nan("");
      const torch::Tensor got = layer_norm(x, bf(torch::ones({c})), bf(torch::zeros({c})), 1e-5).to(torch::kFloat);
      EXPECT_TRUE(torch::isnan(got[2]).all().item<bool>()) << c;
      EXPECT_EQ(torch::isfinite(got).all(1).sum().item<int64_t>(), 31) << c;
    }
    // the activations: every finite bfloat16 in [-12, 12], odd lengths (a masked tail), and NaN
    for (int64_t n : {int64_t{100003}, int64_t{5}, int64_t{16}}) {
      const torch::Tensor x = bf(torch::linspace(-12, 12, n));
      torch::Tensor g = x.clone(), h = x.clone();
      const torch::Tensor exact_gelu = torch::gelu(x.to(torch::kFloat));
      const torch::Tensor exact_hardswish = torch::hardswish(x.to(torch::kFloat));
      EXPECT_TRUE(within_one_rounding(t4t::kernels::gelu(g), exact_gelu)) << n;
      EXPECT_TRUE(within_one_rounding(t4t::kernels::hardswish_(h), exact_hardswish)) << n;
      EXPECT_TRUE(within_one_rounding(h, exact_hardswish)) << "hardswish_ is in place";
    }
    // every finite bfloat16 (all bit patterns but NaN and the infinities): the GELU within one rounding
    // of the exact one (in double), with an absolute slack of only 1e-6 (the negative tail, where
    // 1 + erf cancels: -2.9e-4 at x = -4, -1.4e-6 at -5)
    {
      const torch::Tensor all = torch::arange(65536, torch::kInt32).to(torch::kInt16).view(torch::kBFloat16);
      const torch::Tensor x = all.masked_select(torch::isfinite(all.to(torch::kFloat)));
      const torch::Tensor exact = torch::gelu(x.to(torch::kDouble));
      const torch::Tensor err = (t4t::kernels::gelu(x.clone()).to(torch::kDouble) - exact).abs();
      EXPECT_TRUE((err <= exact.abs() / 256 + 1e-6).all().item<bool>())
          << "worst " << (err - exact.abs() / 256).max().item<double>() << " over " << x.numel() << " values";
    }
    torch::Tensor special = bf(torch::tensor({std::nanf(""), 0.0f, -0.0f, 1e30f, -1e30f}));
    const torch::Tensor gs = t4t::kernels::gelu(special.clone()).to(torch::kFloat);
    EXPECT_TRUE(std::isnan(gs[0].item<float>()));
    EXPECT_EQ(gs[1].item<float>(), 0.0f);
    EXPECT_EQ(gs[3].item<float>(), torch::gelu(special.to(torch::kFloat))[3].item<float>());
    EXPECT_EQ(gs[4].item<float>(), 0.0f);
    EXPECT_TRUE(std::isnan(t4t::kernels::hardswish_(special.clone()).to(torch::kFloat)[0].item<float>()));
    set_native_bf16_rounding(before);
  }
}

TEST(KernelsLinear, ConcurrentCallsOfOneShapeFromTwoThreadsAreRight) {
  // the heads are decoded side by side: one cached primitive then runs from two threads at once
  torch::NoGradGuard no_grad;
  torch::manual_seed(7);
  const torch::Tensor x = torch::randn({1, 2048, 128}), w = torch::randn({64, 128}), b = torch::randn({64});
  const torch::Tensor expected = torch::linear(x, w, b);
  double worst[2] = {0, 0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < 20; ++i) worst[t] = std::max(worst[t], max_diff(linear(x, w, b), expected));
    });
  for (auto& t : threads) t.join();
  EXPECT_LT(worst[0], 1e-4);
  EXPECT_LT(worst[1], 1e-4);
}

// The int8 product against the same quantised numbers multiplied in double: the kernel must compute
// exactly the integer sums (any shape, both epilogues, bias, residual), and the quantisation must be
// the documented one.
TEST(KernelsLinearInt8, QuantisesAsDocumentedAndMultipliesExactly) {
  using t4t::kernels::Epilogue;
  torch::NoGradGuard no_grad;
  torch::manual_seed(3);
  // per output channel: max |w| / 127, the largest maps to +-127, an all-zero row gets scale 1
  torch::Tensor wt = torch::randn({5, 7});
  wt[2].zero_();
  const auto qw = t4t::kernels::quantize_weight_int8(wt);
  ASSERT_EQ(qw.q.scalar_type(), torch::kChar);
  EXPECT_FLOAT_EQ(qw.scale[2].item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(qw.scale[0].item<float>(), wt[0].abs().max().item<float>() / 127);
  EXPECT_EQ(qw.q.abs().amax(1)[0].item<int>(), 127);
  EXPECT_LT(max_diff(qw.q.to(torch::kFloat) * qw.scale.unsqueeze(1), wt), qw.scale.max().item<float>() / 2 + 1e-6);
  // the input: round half to even, saturated at [-128, 127]
  const torch::Tensor xs = torch::tensor({0.5f, 1.5f, -2.5f, 1000.0f, -1000.0f, 0.26f});
  const torch::Tensor xq = t4t::kernels::quantize_int8(xs, 0.5f);
  EXPECT_TRUE(torch::equal(xq.to(torch::kInt), torch::tensor({1, 3, -5, 127, -128, 1}, torch::kInt))) << xq;
  // from bfloat16 (the int8 mode's activations): the same rule on the bfloat16 values, any length
  EXPECT_TRUE(torch::equal(t4t::kernels::quantize_int8(xs.to(torch::kBFloat16), 0.5f).to(torch::kInt),
                           torch::tensor({1, 3, -5, 127, -128, 1}, torch::kInt)));
  const torch::Tensor xl = (torch::randn({3, 100003}) * 40).to(torch::kBFloat16);
  EXPECT_TRUE(torch::equal(t4t::kernels::quantize_int8(xl, 0.37f),
                           xl.to(torch::kFloat).mul(1.0f / 0.37f).round().clamp(-128, 127).to(torch::kChar)));
  EXPECT_THROW(t4t::kernels::quantize_int8(xs, 0.0f), std::invalid_argument);
  EXPECT_THROW(t4t::kernels::quantize_int8(xs, std::nanf("")), std::invalid_argument);

  for (const auto& [m, k, n] : std::vector<std::array<int64_t, 3>>{{1, 8, 4}, {37, 64, 24}, {300, 130, 70}, {16, 512, 64}}) {
    const torch::Tensor x = torch::randn({1, m, k}) * 2;
    const torch::Tensor w = torch::randn({n, k}) * 0.1;
    const torch::Tensor b = torch::randn({n});
    const auto q = t4t::kernels::quantize_weight_int8(w);
    const float s = x.abs().max().item<float>() / 127;
    // what the product must be: the integer sums, exact in double, times the two scales
    const torch::Tensor sums = torch::matmul(t4t::kernels::quantize_int8(x, s).to(torch::kDouble), q.q.to(torch::kDouble).t());
    const torch::Tensor exact = (sums * (q.scale.to(torch::kDouble) * s) + b.to(torch::kDouble)).to(torch::kFloat);
    const torch::Tensor y = t4t::kernels::linear_int8(x, q, s, b);
    ASSERT_EQ(y.sizes(), torch::IntArrayRef({1, m, n}));
    EXPECT_LT(max_diff(y, exact), 1e-4 * (1 + exact.abs().max().item<float>())) << m << "x" << k << "x" << n;
    // the bias as the kernel adds it is cached per bias and scales: another input scale (a new
    // calibration), the weight's scales or the bias changed in place give the new product
    for (const float s2 : {s * 1.5f, s}) {
      const torch::Tensor sums2 =
          torch::matmul(t4t::kernels::quantize_int8(x, s2).to(torch::kDouble), q.q.to(torch::kDouble).t());
      EXPECT_LT(max_diff(t4t::kernels::linear_int8(x, q, s2, b),
                         (sums2 * (q.scale.to(torch::kDouble) * s2) + b.to(torch::kDouble)).to(torch::kFloat)),
                1e-4 * (1 + exact.abs().max().item<float>()))
          << "input scale " << s2;
    }
    {
      torch::Tensor b2 = b.clone();
      const torch::Tensor first = t4t::kernels::linear_int8(x, q, s, b2);
      b2.add_(1.0f);
      EXPECT_LT(max_diff(t4t::kernels::linear_int8(x, q, s, b2), first + 1.0f), 1e-3) << "bias changed in place";
    }
    // and it is close to the float product (quantisation error only)
    const torch::Tensor fp = torch::linear(x, w, b);
    EXPECT_LT(max_diff(y, fp), 0.05 * fp.abs().max().item<float>()) << m << "x" << k << "x" << n;
    EXPECT_LT(max_diff(t4t::kernels::linear_int8(x, q, s, b, Epilogue::Gelu), torch::gelu(exact)), 1e-3);
    EXPECT_LT(max_diff(t4t::kernels::linear_int8(x, q, s, torch::Tensor(), Epilogue::Hardswish),
                       torch::hardswish((sums * (q.scale.to(torch::kDouble) * s)).to(torch::kFloat))), 1e-3);
    // residual: into its own memory when given to reuse
    torch::Tensor r = torch::randn({1, m, n});
    const torch::Tensor expected = r + exact;
    const torch::Tensor kept = t4t::kernels::linear_int8(x, q, s, b, Epilogue::None, r, /*reuse_residual=*/false);
    EXPECT_LT(max_diff(kept, expected), 1e-3);
    EXPECT_LT(max_diff(r, expected - exact), 1e-6) << "the residual was overwritten without leave";
    const torch::Tensor reused = t4t::kernels::linear_int8(x, q, s, b, Epilogue::None, r, /*reuse_residual=*/true);
    EXPECT_LT(max_diff(reused, expected), 1e-3);
    if (onednn_linear_enabled()) EXPECT_EQ(reused.data_ptr(), r.data_ptr());
    // bfloat16 in and out (the int8 mode's activations): the same sums, rounded once to bfloat16
    const torch::Tensor xb = x.to(torch::kBFloat16), rb = torch::randn({1, m, n}).to(torch::kBFloat16);
    const torch::Tensor sums_b =
        torch::matmul(t4t::kernels::quantize_int8(xb, s).to(torch::kDouble), q.q.to(torch::kDouble).t());
    const torch::Tensor exact_b = sums_b * (q.scale.to(torch::kDouble) * s) + b.to(torch::kDouble) + rb.to(torch::kDouble);
    const torch::Tensor yb = t4t::kernels::linear_int8(xb, q, s, b.to(torch::kBFloat16), Epilogue::None, rb, true);
    ASSERT_EQ(yb.scalar_type(), torch::kBFloat16);
    EXPECT_TRUE(((yb.to(torch::kDouble) - exact_b).abs() <= exact_b.abs() / 128 + 0.02).all().item<bool>())
        << m << "x" << k << "x" << n << " worst " << max_diff(yb.to(torch::kDouble), exact_b);
  }
  EXPECT_THROW(t4t::kernels::linear_int8(torch::randn({3, 6}), qw, 0.1f, torch::Tensor()), std::invalid_argument);
  EXPECT_THROW(t4t::kernels::linear_int8(torch::randn({3, 7}).to(torch::kDouble), qw, 0.1f, torch::Tensor()),
               std::invalid_argument);
}

// pvt v1's first patch embedding: the image's non-overlapping patches in the weight's (C, kh, kw)
// order, the rows and columns past the last whole patch dropped (as the convolution drops them).
TEST(KernelsLinear, ImagePatchesInTheWeightsOrder) {
  torch::manual_seed(6);
  for (const auto& [b, c, h, w, k] : std::vector<std::array<int64_t, 5>>{
           {1, 3, 16, 16, 4}, {2, 3, 18, 13, 4}, {1, 1, 5, 7, 2}, {2, 5, 9, 9, 3}, {1, 3, 4, 4, 4}, {1, 2, 3, 5, 1}}) {
    const torch::Tensor image = torch::randn({b, c, h, w});
    const int64_t ho = h / k, wo = w / k;
    const torch::Tensor expected = image.narrow(2, 0, ho * k)
                                       .narrow(3, 0, wo * k)
                                       .reshape({b, c, ho, k, wo, k})
                                       .permute({0, 2, 4, 1, 3, 5})
                                       .reshape({b, ho * wo, c * k * k});
    for (const auto type : {torch::kFloat, torch::kBFloat16, torch::kChar}) {
      const torch::Tensor x = type == torch::kChar ? (image * 40).clamp(-128, 127).to(type) : image.to(type);
      const torch::Tensor got = t4t::kernels::gather_patches_nchw(x, k);
      EXPECT_EQ(got.scalar_type(), type);
      const torch::Tensor want = type == torch::kChar ? (expected * 40).clamp(-128, 127).to(type) : expected.to(type);
      EXPECT_TRUE(torch::equal(got, want)) << b << "x" << c << "x" << h << "x" << w << " k" << k << " " << c10::toString(type);
    }
    // a channels-last image gives the same patches
    EXPECT_TRUE(torch::equal(t4t::kernels::gather_patches_nchw(image.contiguous(at::MemoryFormat::ChannelsLast), k), expected));
  }
  EXPECT_THROW(t4t::kernels::gather_patches_nchw(torch::zeros({1, 3, 8, 8}, torch::kDouble), 4), std::invalid_argument);
  EXPECT_THROW(t4t::kernels::gather_patches_nchw(torch::zeros({3, 8, 8}), 4), std::invalid_argument);
  EXPECT_THROW(t4t::kernels::gather_patches_nchw(torch::zeros({1, 3, 8, 8}), 0), std::invalid_argument);
  EXPECT_THROW(t4t::kernels::gather_patches_nchw(torch::zeros({1, 3, 8, 3}), 4), std::invalid_argument);
}

// The overlapping patch embeddings: a grid's patches gathered with zero padding (ATen's unfold in
// the channels-last order), in int8 then multiplied as they are (no second quantisation): the
// convolution of the dequantised grid.
TEST(KernelsLinearInt8, PatchesOfAQuantisedGridMakeTheConvolution) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(4);
  // (the last four non-overlapping, as the spatial reductions: runs of kernel * C values; some with
  // rows and columns dropped)
  for (const auto& [h, w, c, k, stride, pad] : std::vector<std::array<int64_t, 6>>{
           {16, 16, 8, 3, 2, 1}, {15, 9, 5, 3, 2, 1}, {7, 7, 3, 7, 4, 3}, {5, 4, 1, 3, 1, 1}, {8, 6, 16, 2, 2, 0},
           {9, 7, 4, 2, 2, 0}, {16, 16, 8, 4, 4, 0}, {11, 13, 3, 4, 4, 0}}) {
    const torch::Tensor grid = torch::randint(-128, 128, {2, h, w, c}).to(torch::kChar);
    const torch::Tensor patches = gather_patches(grid, k, stride, pad);
    const int64_t ho = (h + 2 * pad - k) / stride + 1, wo = (w + 2 * pad - k) / stride + 1;
    ASSERT_EQ(patches.sizes(), torch::IntArrayRef({2, ho * wo, k * k * c}));
    // ATen's unfold of the zero-padded NCHW grid, reordered from (C, kh, kw) to (kh, kw, C)
    const torch::Tensor nchw = grid.permute({0, 3, 1, 2}).to(torch::kFloat);
    const torch::Tensor cols = torch::nn::functional::unfold(
        nchw, torch::nn::functional::UnfoldFuncOptions({k, k}).stride(stride).padding(pad));  // [B, C*k*k, L]
    const torch::Tensor expected = cols.view({2, c, k * k, ho * wo}).permute({0, 3, 2, 1}).reshape({2, ho * wo, k * k * c});
    EXPECT_TRUE(torch::equal(patches.to(torch::kFloat), expected)) << h << "x" << w << "x" << c << " k" << k;
    // float32 and bfloat16 grids the same way (the other modes' patch embeddings)
    for (const auto type : {torch::kFloat, torch::kBFloat16}) {
      const torch::Tensor g = gather_patches(grid.to(type), k, stride, pad);
      EXPECT_EQ(g.scalar_type(), type);
      EXPECT_TRUE(torch::equal(g.to(torch::kFloat), expected)) << c10::toString(type) << " " << h << "x" << w;
    }
    // multiplied as quantised: the product of the dequantised patches with the quantised weight
    const torch::Tensor weight = torch::randn({6, c, k, k}) * 0.1;
    const auto q = quantize_weight_int8(weight.permute({0, 2, 3, 1}).reshape({6, -1}));
    const torch::Tensor bias = torch::randn({6});
    const float scale = 0.02f;
    for (const auto type : {torch::kFloat, torch::kBFloat16}) {
      const torch::Tensor y = linear_int8_quantized(patches, q, scale, bias, type);
      ASSERT_EQ(y.scalar_type(), type);
      const torch::Tensor conv = torch::conv2d(nchw * scale, q.q.to(torch::kFloat).view({6, k, k, c}).permute({0, 3, 1, 2}) *
                                                                q.scale.view({6, 1, 1, 1}),
                                               bias, stride, pad);
      const torch::Tensor conv_tokens = conv.flatten(2).transpose(1, 2);
      EXPECT_LT(max_diff(y.to(torch::kFloat), conv_tokens), (type == torch::kFloat ? 1e-4 : 1e-2) * (1 + conv.abs().max().item<float>()))
          << h << "x" << w << "x" << c << " k" << k;
      // the same as quantising the dequantised values again (linear_int8)
      if (type == torch::kFloat)
        EXPECT_TRUE(torch::equal(y, linear_int8(patches.to(torch::kFloat) * scale, q, scale, bias)));
    }
  }
  const auto q = quantize_weight_int8(torch::randn({4, 27}));
  EXPECT_THROW(gather_patches(torch::zeros({1, 4, 4, 3}, torch::kDouble), 3, 2, 1), std::invalid_argument);
  EXPECT_THROW(gather_patches(torch::zeros({4, 4, 3}, torch::kChar), 3, 2, 1), std::invalid_argument);
  EXPECT_THROW(gather_patches(torch::zeros({1, 4, 4, 3}, torch::kChar), 0, 2, 1), std::invalid_argument);
  EXPECT_THROW(gather_patches(torch::zeros({1, 2, 2, 3}, torch::kChar), 7, 4, 1), std::invalid_argument);
  EXPECT_THROW(linear_int8_quantized(torch::zeros({5, 27}), q, 0.1f, torch::Tensor(), torch::kFloat), std::invalid_argument);
  EXPECT_THROW(linear_int8_quantized(torch::zeros({5, 26}, torch::kChar), q, 0.1f, torch::Tensor(), torch::kFloat),
               std::invalid_argument);
  EXPECT_THROW(linear_int8_quantized(torch::zeros({5, 27}, torch::kChar), q, 0.1f, torch::Tensor(), torch::kDouble),
               std::invalid_argument);
  EXPECT_THROW(linear_int8_quantized(torch::zeros({5, 27}, torch::kChar), q, 0.0f, torch::Tensor(), torch::kFloat),
               std::invalid_argument);
}

// PVTv2's MLP middle in reduced precision: the depthwise 3x3 convolution and its activation in one
// pass (float32 sums, one rounding) equal ATen's conv2d then the activation on the same bfloat16
// values within one rounding; every edge (1x1 images, one row, one column), channel tails, a batch,
// with and without a bias, both roundings; other types take ATen's path.
TEST(KernelsLinear, DepthwiseConvolutionWithItsActivationIsTheFloatOneRoundedOnce) {
  if (!onednn_linear_enabled()) GTEST_SKIP() << "T4T_LINEAR=aten: ATen's kernels";
  using t4t::kernels::Epilogue;
  torch::NoGradGuard no_grad;
  torch::manual_seed(8);
  auto bf = [](const torch::Tensor& t) { return t.to(torch::kBFloat16); };
  for (const bool native : {true, false}) {
    SCOPED_TRACE(native ? "native bfloat16 conversion where the CPU has it" : "software rounding");
    const bool before = set_native_bf16_rounding(native);
    for (const auto& [b, h, w, c] : std::vector<std::array<int64_t, 4>>{
             {1, 1, 1, 16}, {1, 1, 7, 24}, {1, 5, 1, 32}, {2, 5, 17, 40}, {1, 16, 16, 256}, {1, 3, 4, 5}}) {
      const torch::Tensor x = bf(torch::randn({b, h * w, c}) * 2);
      const torch::Tensor wt = bf(torch::randn({c, 1, 3, 3}) * 0.4), bias = bf(torch::randn({c}));
      for (const Epilogue act : {Epilogue::Gelu, Epilogue::Hardswish, Epilogue::None})
        for (const bool with_bias : {true, false}) {
          const torch::Tensor bb = with_bias ? bias : torch::Tensor();
          const torch::Tensor grid = x.to(torch::kFloat).reshape({b, h, w, c}).permute({0, 3, 1, 2});
          torch::Tensor exact =
              torch::conv2d(grid, wt.to(torch::kFloat), with_bias ? bias.to(torch::kFloat) : torch::Tensor(), 1, 1, 1, c)
                  .permute({0, 2, 3, 1})
                  .reshape({b, h * w, c});
          if (act == Epilogue::Gelu) exact = torch::gelu(exact);
          if (act == Epilogue::Hardswish) exact = torch::hardswish(exact);
          const torch::Tensor got = t4t::kernels::depthwise_conv3x3(x, wt, bb, h, w, act);
          ASSERT_EQ(got.scalar_type(), torch::kBFloat16);
          ASSERT_EQ(got.sizes(), x.sizes());
          const torch::Tensor err = (got.to(torch::kFloat) - exact).abs();
          EXPECT_TRUE((err <= exact.abs() / 256 + 1e-4).all().item<bool>())
              << b << "x" << h << "x" << w << "x" << c << " act " << static_cast<int>(act) << " bias " << with_bias
              << ": worst " << err.max().item<float>();
          // quantised in the same pass (the int8 mode's fc2 input): round(exact / step) up to the
          // float sums' own rounding (one step at a tie), saturated at [-128, 127]
          const float step = exact.abs().max().item<float>() / 100;  // the largest values saturate
          const torch::Tensor q = t4t::kernels::depthwise_conv3x3(x, wt, bb, h, w, act, step);
          ASSERT_EQ(q.scalar_type(), torch::kChar);
          const torch::Tensor want = (exact / step).round().clamp(-128, 127);
          EXPECT_LE((q.to(torch::kFloat) - want).abs().max().item<float>(), 1.0f);
          EXPECT_GT(torch::eq(q.to(torch::kFloat), want).to(torch::kFloat).mean().item<float>(), 0.99f);
        }
    }
    set_native_bf16_rounding(before);
  }
  // float32 (the reference path): ATen's conv2d and activation
  const torch::Tensor x = torch::randn({1, 12, 8}), wt = torch::randn({8, 1, 3, 3}), bias = torch::randn({8});
  const torch::Tensor exact =
      torch::gelu(torch::conv2d(x.reshape({1, 3, 4, 8}).permute({0, 3, 1, 2}), wt, bias, 1, 1, 1, 8))
          .permute({0, 2, 3, 1})
          .reshape({1, 12, 8});
  EXPECT_LT(max_diff(t4t::kernels::depthwise_conv3x3(x, wt, bias, 3, 4, Epilogue::Gelu), exact), 1e-5);
  EXPECT_THROW(t4t::kernels::depthwise_conv3x3(x, wt, bias, 4, 4, Epilogue::Gelu), std::invalid_argument);
  EXPECT_THROW(t4t::kernels::depthwise_conv3x3(x, wt, bias, 3, 4, Epilogue::Gelu, -1.0f), std::invalid_argument);
  EXPECT_THROW(t4t::kernels::depthwise_conv3x3(x, wt, bias, 3, 4, Epilogue::Gelu, std::nanf("")), std::invalid_argument);
  // the reference path quantises too
  EXPECT_TRUE(torch::equal(t4t::kernels::depthwise_conv3x3(x, wt, bias, 3, 4, Epilogue::Gelu, 0.05f),
                           (exact / 0.05f).round().clamp(-128, 127).to(torch::kChar)));
  EXPECT_THROW(t4t::kernels::depthwise_conv3x3(x, torch::randn({8, 1, 5, 5}), bias, 3, 4, Epilogue::Gelu),
               std::invalid_argument);
}

}  // namespace
}  // namespace t4t::kernels
