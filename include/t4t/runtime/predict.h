#pragma once
// Test-time prediction with a model head: single scale, multi-scale and flipped testing (logits
// averaged over the scales and the mirrored image), and the evaluator's batch predictor.
#include <torch/torch.h>

#include <vector>

#include "t4t/eval/evaluate.h"
#include "t4t/model/trans4trans.h"

namespace t4t {

struct PredictOptions {
  std::vector<double> scales{1.0};  // each scale's input is rounded to a multiple of 32
  bool flip = false;                // also the mirrored image
  // the model's precision: inputs are converted to it, logits back to float32 (--dtype bfloat16)
  torch::ScalarType dtype = torch::kFloat32;
};

// input [B, 3, H, W] normalised -> head's logits [B, C, H, W], averaged over scales and flips.
torch::Tensor predict_logits(Trans4Trans& model, size_t head, const torch::Tensor& input, const PredictOptions& options);

// The evaluator's predictor over one head of a model (in eval mode, no gradients).
BatchPredictor make_batch_predictor(Trans4Trans model, size_t head, PredictOptions options,
                                    torch::Device device = torch::kCPU);

}  // namespace t4t
