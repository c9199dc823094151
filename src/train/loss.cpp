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

}  // namespace t4t
