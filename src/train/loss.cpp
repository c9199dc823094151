#include "t4t/train/loss.h"

#include <torch/torch.h>

#include <algorithm>

namespace t4t {

namespace F = torch::nn::functional;

PixelLossSum cross_entropy_sum(const torch::Tensor& logits, const torch::Tensor& targets, const OhemOptions& ohem) {
  const torch::Tensor valid = targets >= 0;
  if (!ohem.enabled)
    return {F::cross_entropy(logits, targets, F::CrossEntropyFuncOptions().ignore_index(-1).reduction(torch::kSum)),
            valid.sum().to(torch::kFloat64)};
  // per pixel, 0 where ignored
  const torch::Tensor nll =
      F::cross_entropy(logits, targets, F::CrossEntropyFuncOptions().ignore_index(-1).reduction(torch::kNone));
  torch::Tensor keep = valid;
  {
    torch::NoGradGuard no_grad;
    const torch::Tensor p = (-nll.detach()).exp();  // each pixel's probability of its true class
    const torch::Tensor p_true = p.masked_select(valid);
    const int64_t n_valid = p_true.numel();
    const int64_t min_kept = ohem.min_kept > 0 ? ohem.min_kept : n_valid / 16;
    if (n_valid > 0 && min_kept <= n_valid) {
      double threshold = ohem.thresh;
      if (min_kept > 0)
        threshold = std::max(threshold, std::get<0>(p_true.kthvalue(min_kept)).item<double>());
      // the same floats as p_true, so the min_kept-th pixel itself always stays in
      keep = valid & (p <= threshold);
    }
  }
  return {nll.masked_select(keep).sum(), keep.sum().to(torch::kFloat64)};
}

torch::Tensor lovasz_softmax_loss(const torch::Tensor& logits, const torch::Tensor& targets) {
  const int64_t C = logits.size(1);
  torch::Tensor prob = logits.softmax(1).transpose(0, 1).reshape({C, -1});  // [C, pixels]
  torch::Tensor labels = targets.reshape({-1});
  const torch::Tensor valid = labels >= 0;
  if (!valid.all().item<bool>()) {
    const torch::Tensor kept = valid.nonzero().squeeze(1);
    prob = prob.index_select(1, kept);
    labels = labels.index_select(0, kept);
  }
  if (labels.numel() == 0) return logits.sum() * 0.0;
  const torch::Tensor fg = (labels.unsqueeze(0) == torch::arange(C, labels.options()).unsqueeze(1)).to(prob.scalar_type());
  const torch::Tensor present = fg.sum(1) > 0;
  // each class's errors from the largest down, and the Lovász extension's weights for that order: how
  // much the class's Jaccard loss grows as each next pixel is counted wrong
  auto [errors, order] = (fg - prob).abs().sort(1, /*descending=*/true);
  torch::Tensor weights;
  {
    torch::NoGradGuard no_grad;
    const torch::Tensor fg_sorted = fg.gather(1, order);
    const torch::Tensor total = fg_sorted.sum(1, /*keepdim=*/true);
    const torch::Tensor jaccard = 1 - (total - fg_sorted.cumsum(1)) / (total + (1 - fg_sorted).cumsum(1));
    weights = torch::cat({jaccard.narrow(1, 0, 1), jaccard.narrow(1, 1, jaccard.size(1) - 1) -
                                                       jaccard.narrow(1, 0, jaccard.size(1) - 1)},
                         1);
  }
  return (errors * weights).sum(1).masked_select(present).mean();
}

}  // namespace t4t
