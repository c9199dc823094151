#pragma once
// The torch-free evaluation loop: load a split with the evaluation transform, ask a predictor (the
// model, with its multi-scale/flip testing, supplied by the caller) for class-id maps, accumulate the
// confusion matrix, optionally write the predictions as palette PNGs, with a progress bar.
//
// Protocols (the tool must say which it used, see protocol_name()):
//  - reference (default): image AND label resized to `size` (label nearest) and scored there;
//  - original resolution: the image is resized to `size` for the model, the label keeps its own size,
//    and the predictor returns maps of the label's size (logits upsampled to it).
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "t4t/data/condition.h"
#include "t4t/data/corrupt.h"
#include "t4t/data/loader.h"
#include "t4t/eval/metrics.h"

namespace t4t {

struct EvalOptions {
  cv::Size size{512, 512};           // the evaluation size (empty: each image's own size)
  bool original_resolution = false;  // score at the label's resolution
  int batch_size = 1;
  int num_workers = 2;
  int rank = 0, world_size = 1;      // each process scores a disjoint part; merge the matrices after
  fs::path save_predictions_dir;     // empty: do not write predictions
  bool progress = true;
  Normalization normalization;
  // The robustness benchmark: every image corrupted after the evaluation resize (at the model's input),
  // by the generator corruption_rng(corruption_seed, corruption, dataset index).
  std::optional<Corruption> corruption;
  uint64_t corruption_seed = 0;
  // Input conditioning (t4t/data/condition.h) of every image, after the corruption: the camera
  // front end the assistance pipeline puts before the model.
  std::optional<ConditionOptions> condition;
};

// Returns one class-id map (CV_8U or CV_32S, ids 0..N-1) per sample of `batch`, of output_sizes[i].
// batch.pixels holds the normalised NCHW input (all images of a batch have the same size).
using BatchPredictor = std::function<std::vector<cv::Mat>(const Batch& batch, const std::vector<cv::Size>& output_sizes)>;

// Scores `dataset` and returns this process's confusion matrix.
ConfusionMatrix evaluate(std::shared_ptr<const SegmentationDataset> dataset, const BatchPredictor& predict,
                         const EvalOptions& options);

// "reference protocol: image and label resized to 512x512" or "original label resolution (image at 512x512)".
std::string protocol_name(const EvalOptions& options);

// The evaluation SampleTransform: both resized (reference) or the image only (original resolution),
// then the image corrupted when `corruption` is given (see EvalOptions).
SampleTransform make_eval_sample_transform(cv::Size size, bool original_resolution,
                                           std::optional<Corruption> corruption = std::nullopt,
                                           uint64_t corruption_seed = 0,
                                           std::optional<ConditionOptions> condition = std::nullopt);

// Writes a class-id map as a palette PNG named after the image (NAME.png) in `dir`.
void write_prediction_png(const fs::path& dir, const std::string& image_name, const cv::Mat& ids,
                          const std::vector<cv::Vec3b>& palette_rgb);

}  // namespace t4t
