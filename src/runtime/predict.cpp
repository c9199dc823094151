#include "t4t/runtime/predict.h"

#include <cmath>

#include "t4t/core/error.h"
#include "t4t/kernels/resize.h"
#include "t4t/runtime/inference.h"

namespace t4t {

using kernels::resize_bilinear;

torch::Tensor predict_logits(Trans4Trans& model, size_t head, const torch::Tensor& input, const PredictOptions& options) {
  check(head < model->heads.size(), "head " + std::to_string(head + 1) + " does not exist; the model has " +
                                        std::to_string(model->heads.size()));
  check(!options.scales.empty(), "at least one test scale is needed");
  const int64_t H = input.size(2), W = input.size(3);
  torch::Tensor sum;
  int count = 0;
  for (double s : options.scales) {
    check(s > 0 && s <= 8, "test scale " + std::to_string(s) + " is out of range (0, 8]");
    const int64_t h = std::max<int64_t>(kMinInputSide, std::llround(H * s / 32.0) * 32);
    const int64_t w = std::max<int64_t>(kMinInputSide, std::llround(W * s / 32.0) * 32);
    const torch::Tensor scaled = resize_bilinear(input, h, w, /*align_corners=*/false);
    for (int f = 0; f < (options.flip ? 2 : 1); ++f) {
      torch::Tensor x = f ? scaled.flip({3}) : scaled;
      if (x.scalar_type() != activation_dtype(options.dtype)) x = x.to(activation_dtype(options.dtype));
      const std::vector<torch::Tensor> features = model->encoder->forward(x);
      torch::Tensor logits = model->decode(head, features, h, w);
      if (logits.scalar_type() != torch::kFloat32) logits = logits.to(torch::kFloat32);
      if (f) logits = logits.flip({3});
      logits = resize_bilinear(logits, H, W, /*align_corners=*/true);
      sum = sum.defined() ? sum + logits : logits;
      ++count;
    }
  }
  return sum / count;
}

BatchPredictor make_batch_predictor(Trans4Trans model, size_t head, PredictOptions options, torch::Device device) {
  return [model, head, options, device](const Batch& batch, const std::vector<cv::Size>& sizes) mutable {
    check(!batch.pixels.empty(), "the evaluator needs batches of equal-sized images");
    torch::InferenceMode guard;
    const torch::Tensor input =
        torch::from_blob(const_cast<float*>(batch.pixels.data()), {batch.size(), 3, batch.height, batch.width}, torch::kFloat32)
            .to(device);
    const torch::Tensor logits = predict_logits(model, head, input, options);
    std::vector<cv::Mat> out;
    for (int i = 0; i < batch.size(); ++i) out.push_back(logits_to_ids(logits[i], sizes[i]));
    return out;
  };
}

}  // namespace t4t
