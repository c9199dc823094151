#pragma once
// The training loss of one head: per-pixel cross-entropy with the ignore id (-1), optionally with
// online hard example mining (OHEM, SegmenTron's SOLVER.OHEM): only the pixels whose probability of
// their true class is at most a threshold count, and at least the `min_kept` hardest of them.
// It returns the sum over the counted pixels and their number rather than the mean, so that the
// trainer can divide by the count of all processes (see head_loss in trainer.cpp).
#include <cstdint>

#include <torch/types.h>

namespace t4t {

struct OhemOptions {
  bool enabled = false;  // SOLVER.OHEM
  double thresh = 0.7;   // SOLVER.OHEM_THRESH: pixels with p(true class) <= thresh are hard
  int64_t min_kept = 0;  // SOLVER.OHEM_MIN_KEPT: keep at least this many hardest pixels per batch;
                         // 0: a sixteenth of the batch's labelled pixels
};

struct PixelLossSum {
  torch::Tensor sum;    // scalar: cross-entropy summed over the counted pixels (differentiable)
  torch::Tensor count;  // scalar float64: how many pixels were counted
};

// logits [B, C, H, W], targets [B, H, W] int64 with -1 = ignore. Without OHEM every labelled pixel
// counts. With it, as SegmenTron's OhemCrossEntropy2d (without its Cityscapes class weights): the
// threshold is max(thresh, the min_kept-th smallest true-class probability); when min_kept exceeds
// the labelled pixels, all of them count.
PixelLossSum cross_entropy_sum(const torch::Tensor& logits, const torch::Tensor& targets, const OhemOptions& ohem);

// Lovász-softmax (Berman et al. 2018; SegmenTron's SOLVER.LOSS_NAME "lovasz", per batch, classes present):
// a convex surrogate of 1 - IoU of each class over the batch's labelled pixels, averaged over the classes
// that occur in `targets`. It optimises mIoU itself, so classes of few pixels weigh as much as the
// background. On one-hot probabilities it equals 1 - the batch's mean IoU over those classes.
// logits [B, C, H, W] (softmax is taken here), targets [B, H, W] int64 with -1 = ignore; 0 without labels.
torch::Tensor lovasz_softmax_loss(const torch::Tensor& logits, const torch::Tensor& targets);

}  // namespace t4t
