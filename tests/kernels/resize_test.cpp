// Bilinear resizing equals F::interpolate for both corner conventions, up- and down-scaling,
// odd sizes and a single output row or column; other inputs take ATen's path.
#include <gtest/gtest.h>
#include <torch/torch.h>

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
