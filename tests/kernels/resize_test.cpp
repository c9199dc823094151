// Bilinear resizing equals F::interpolate for both corner conventions, up- and down-scaling,
// odd sizes and a single output row or column; other inputs take ATen's path.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <limits>

#include "t4t/core/error.h"
#include "t4t/kernels/resize.h"

using namespace t4t;

namespace {
torch::Tensor aten_resize(const torch::Tensor& x, int64_t h, int64_t w, bool align_corners) {
  namespace F = torch::nn::functional;
  return F::interpolate(x, F::InterpolateFuncOptions().size(std::vector<int64_t>{h, w}).mode(torch::kBilinear).align_corners(align_corners));
}
}  // namespace

TEST(KernelsResize, EqualsInterpolateForEverySizeAndCornerRule) {
  torch::manual_seed(1);
  torch::NoGradGuard ng;
  struct Case { int64_t n, c, h, w, oh, ow; };
  for (const Case& k : {Case{1, 13, 64, 64, 256, 256}, Case{2, 3, 37, 23, 100, 61}, Case{1, 5, 50, 40, 17, 9},
                        Case{1, 2, 8, 8, 1, 5}, Case{1, 1, 1, 1, 4, 3}, Case{1, 4, 9, 7, 9, 20}}) {
    const torch::Tensor x = torch::randn({k.n, k.c, k.h, k.w});
    for (bool align : {true, false}) {
      const torch::Tensor ours = kernels::resize_bilinear(x, k.oh, k.ow, align);
      const torch::Tensor theirs = aten_resize(x, k.oh, k.ow, align);
      ASSERT_EQ(ours.sizes(), theirs.sizes());
      EXPECT_LE((ours - theirs).abs().max().item<double>(), 1e-5)
          << k.h << "x" << k.w << " -> " << k.oh << "x" << k.ow << " align_corners " << align;
      // into float32 (the bfloat16 mode's logits): the float resize of the same values, bit for bit
      const torch::Tensor as_float = kernels::resize_bilinear_float(x, k.oh, k.ow, align);
      ASSERT_EQ(as_float.scalar_type(), torch::kFloat);
      EXPECT_TRUE(torch::equal(as_float, kernels::resize_bilinear(x.to(torch::kFloat), k.oh, k.ow, align)));
    }
  }
  // already the size asked: a float32 copy (not x itself, which is bfloat16)
  const torch::Tensor same = torch::randn({1, 2, 8, 8}).to(torch::kBFloat16);
  const torch::Tensor same_float = kernels::resize_bilinear_float(same, 8, 8, true);
  EXPECT_EQ(same_float.scalar_type(), torch::kFloat);
  EXPECT_TRUE(torch::equal(same_float, same.to(torch::kFloat)));
}

// bfloat16 maps (the bfloat16 mode's decoder) are resized here too, not by ATen's bfloat16 kernel
// (25 of a 71 ms frame, and less exact): read as bfloat16, summed in float, rounded once. So the result
// is the float32 resize of the same values rounded to bfloat16, within one rounding step.
TEST(KernelsResize, Bfloat16IsTheFloatResizeRoundedOnce) {
  torch::manual_seed(5);
  torch::NoGradGuard ng;
  struct Case { int64_t n, c, h, w, oh, ow; };
  for (const Case& k : {Case{1, 13, 64, 64, 256, 256}, Case{2, 3, 37, 23, 100, 61}, Case{1, 5, 50, 40, 17, 9},
                        Case{1, 64, 16, 16, 64, 64}}) {
    const torch::Tensor x = torch::randn({k.n, k.c, k.h, k.w}).to(torch::kBFloat16);
    for (bool align : {true, false}) {
      const torch::Tensor ours = kernels::resize_bilinear(x, k.oh, k.ow, align);
      ASSERT_EQ(ours.scalar_type(), torch::kBFloat16);
      const torch::Tensor exact = aten_resize(x.to(torch::kFloat), k.oh, k.ow, align);
      // one bfloat16 rounding of a value v is at most 2^-8 |v|
      const torch::Tensor error = (ours.to(torch::kFloat) - exact).abs();
      EXPECT_TRUE((error <= exact.abs() * (1.0 / 256) + 1e-5).all().item<bool>())
          << k.h << "x" << k.w << " -> " << k.oh << "x" << k.ow << " align_corners " << align
          << ": worst error " << error.max().item<double>() << " at "
          << exact.flatten()[(error - exact.abs() / 256).argmax()].item<double>() << " -> "
          << ours.to(torch::kFloat).flatten()[(error - exact.abs() / 256).argmax()].item<double>();
      // ATen's own bfloat16 kernel sums in bfloat16 and lands farther from the exact values
      EXPECT_LE(error.max().item<double>(),
                (aten_resize(x, k.oh, k.ow, align).to(torch::kFloat) - exact).abs().max().item<double>())
          << k.h << "x" << k.w << " -> " << k.oh << "x" << k.ow << " align_corners " << align;
    }
  }
}

TEST(KernelsResize, OtherInputsTakeTheAtenPathAndBadSizesAreErrors) {
  torch::manual_seed(2);
  const torch::Tensor x = torch::randn({1, 3, 10, 12});
  EXPECT_TRUE(kernels::resize_bilinear(x, 10, 12, true).is_same(x)) << "the right size already: no copy";
  const torch::Tensor strided = x.transpose(2, 3);  // not contiguous
  EXPECT_LE((kernels::resize_bilinear(strided, 20, 5, false) - aten_resize(strided, 20, 5, false)).abs().max().item<double>(), 1e-6);
  const torch::Tensor d = x.to(torch::kDouble);
  EXPECT_EQ(kernels::resize_bilinear(d, 20, 24, true).scalar_type(), torch::kDouble);
  torch::Tensor g = x.clone().requires_grad_(true);
  kernels::resize_bilinear(g, 20, 24, true).sum().backward();
  EXPECT_TRUE(g.grad().defined()) << "gradients flow through the ATen path";
  EXPECT_THROW(kernels::resize_bilinear(x, 0, 4, true), Error);
  EXPECT_THROW(kernels::resize_bilinear(x.view({3, 10, 12}), 4, 4, true), Error);
}

namespace {
torch::Tensor two_steps(const torch::Tensor& x, int64_t h, int64_t w, bool align_corners) {
  const torch::Tensor x4 = x.dim() == 3 ? x.unsqueeze(0) : x;
  return kernels::resize_bilinear(x4, h, w, align_corners).argmax(1).squeeze(0).to(torch::kUInt8);
}
}  // namespace

TEST(KernelsResize, FusedArgmaxEqualsResizeThenArgmaxBitForBit) {
  torch::manual_seed(3);
  torch::NoGradGuard ng;
  struct Case { int64_t c, h, w, oh, ow; };
  for (const Case& k : {Case{12, 32, 32, 240, 320}, Case{13, 17, 23, 61, 100}, Case{2, 8, 8, 9, 40},
                        Case{1, 5, 6, 20, 20}, Case{256, 4, 4, 16, 16}, Case{3, 10, 10, 6, 30}}) {
    // coarse values: many exact ties between classes, where the first one must win as in torch
    const torch::Tensor coarse = torch::randint(-2, 3, {k.c, k.h, k.w}).to(torch::kFloat32);
    const torch::Tensor fine = torch::randn({1, k.c, k.h, k.w});
    for (const torch::Tensor& x : {coarse, fine})
      for (bool align : {true, false}) {
        const torch::Tensor ours = kernels::resize_bilinear_argmax(x, k.oh, k.ow, align);
        ASSERT_EQ(ours.scalar_type(), torch::kUInt8);
        ASSERT_EQ(ours.sizes(), (std::vector<int64_t>{k.oh, k.ow}));
        EXPECT_TRUE(torch::equal(ours, two_steps(x, k.oh, k.ow, align)))
            << k.c << " classes " << k.h << "x" << k.w << " -> " << k.oh << "x" << k.ow << " align_corners " << align;
      }
  }
}

TEST(KernelsResize, FusedArgmaxFollowsTorchOnNaNAndOtherInputs) {
  torch::manual_seed(4);
  torch::NoGradGuard ng;
  torch::Tensor x = torch::randn({4, 6, 6});
  x[2][3][3] = std::numeric_limits<float>::quiet_NaN();  // its neighbourhood becomes NaN for class 2
  x[3][3][3] = std::numeric_limits<float>::quiet_NaN();  // and for class 3: the first NaN wins
  const torch::Tensor ours = kernels::resize_bilinear_argmax(x, 24, 24, true);
  EXPECT_TRUE(torch::equal(ours, two_steps(x, 24, 24, true)));
  EXPECT_EQ(ours[12][12].item<int>(), 2);
  // the same size, a strong downscale, double and non-contiguous logits go the two-step way
  const torch::Tensor y = torch::randn({1, 5, 40, 30});
  EXPECT_TRUE(torch::equal(kernels::resize_bilinear_argmax(y, 40, 30, true), two_steps(y, 40, 30, true)));
  EXPECT_TRUE(torch::equal(kernels::resize_bilinear_argmax(y, 9, 7, false), two_steps(y, 9, 7, false)));
  EXPECT_TRUE(torch::equal(kernels::resize_bilinear_argmax(y.to(torch::kDouble), 50, 60, true),
                           two_steps(y.to(torch::kDouble), 50, 60, true)));
  const torch::Tensor t = y.transpose(2, 3);
  EXPECT_TRUE(torch::equal(kernels::resize_bilinear_argmax(t, 45, 50, true), two_steps(t, 45, 50, true)));
  EXPECT_THROW(kernels::resize_bilinear_argmax(torch::randn({2, 3, 4, 4}), 8, 8, true), Error);
  EXPECT_THROW(kernels::resize_bilinear_argmax(torch::randn({257, 2, 2}), 4, 4, true), Error);
  EXPECT_THROW(kernels::resize_bilinear_argmax(torch::randn({3, 4, 4}), 8, 0, true), Error);
  EXPECT_THROW(kernels::resize_bilinear_argmax(torch::randn({4, 4}), 8, 8, true), Error);
}

// The upscaling's AVX-512 passes (where the CPU has AVX-512) and the plain loops give the same bits:
// resized planes (float32, bfloat16 into float32) and fused arg-max, for widths with and without a
// 16-column tail, source rows shorter and longer than a 32-column window, both corner rules, NaN.
TEST(KernelsResize, VectorisedAndPlainPassesAreEqualBitForBit) {
  torch::manual_seed(6);
  torch::NoGradGuard ng;
  struct Case { int64_t c, h, w, oh, ow; };
  for (const Case& k : {Case{13, 64, 64, 256, 256}, Case{12, 32, 40, 240, 320}, Case{3, 37, 23, 100, 61},
                        Case{2, 8, 8, 9, 40}, Case{4, 5, 3, 20, 17}, Case{1, 1, 1, 4, 3}, Case{5, 50, 40, 60, 35},
                        Case{2, 9, 200, 20, 230}}) {
    torch::Tensor x = torch::randn({1, k.c, k.h, k.w});
    x[0][k.c - 1][k.h / 2][k.w / 2] = std::numeric_limits<float>::quiet_NaN();
    const torch::Tensor coarse = torch::randint(-2, 3, {1, k.c, k.h, k.w}).to(torch::kFloat32);
    for (bool align : {true, false}) {
      std::vector<torch::Tensor> results[2];
      for (int vectorised = 0; vectorised < 2; ++vectorised) {
        const bool before = kernels::detail::set_vectorised_resize(vectorised == 1);
        results[vectorised] = {kernels::resize_bilinear(x, k.oh, k.ow, align),
                               kernels::resize_bilinear_float(x.to(torch::kBFloat16), k.oh, k.ow, align),
                               kernels::resize_bilinear_argmax(x, k.oh, k.ow, align),
                               kernels::resize_bilinear_argmax(coarse, k.oh, k.ow, align)};
        kernels::detail::set_vectorised_resize(before);
      }
      for (size_t i = 0; i < results[0].size(); ++i)
        EXPECT_TRUE(torch::equal(results[0][i].nan_to_num(7), results[1][i].nan_to_num(7)))
            << "result " << i << ": " << k.c << " planes " << k.h << "x" << k.w << " -> " << k.oh << "x" << k.ow
            << " align_corners " << align;
      // and the plain fused arg-max is still the two steps
      const bool before = kernels::detail::set_vectorised_resize(false);
      EXPECT_TRUE(torch::equal(results[0][3], two_steps(coarse, k.oh, k.ow, align)));
      kernels::detail::set_vectorised_resize(before);
    }
  }
}
