#include "t4t/eval/evaluate.h"

#include <opencv2/imgproc.hpp>

#include "t4t/core/error.h"
#include "t4t/core/image_io.h"
#include "t4t/core/progress.h"

namespace t4t {

SampleTransform make_eval_sample_transform(cv::Size size, bool original_resolution, std::optional<Corruption> corruption,
                                           uint64_t corruption_seed, std::optional<ConditionOptions> condition) {
  return [size, original_resolution, corruption, corruption_seed, condition](Sample s, std::mt19937&) {
    if (size.width > 0 && size.height > 0) {
      if (original_resolution) {
        if (s.image.size() != size) cv::resize(s.image, s.image, size, 0, 0, cv::INTER_LINEAR);
      } else {
        s = eval_transform(std::move(s), size);
      }
    }
    if (corruption) {
      std::mt19937 rng = corruption_rng(corruption_seed, *corruption, s.index);
      s.image = corrupt(s.image, *corruption, rng);
    }
    if (condition) s.image = condition_image(s.image, *condition);
    return s;
  };
}

std::string protocol_name(const EvalOptions& o) {
  const std::string size = o.size.width > 0 ? std::to_string(o.size.width) + "x" + std::to_string(o.size.height) : "its own size";
  if (o.original_resolution) return "original label resolution (image at " + size + ")";
  return "reference protocol: image and label resized to " + size;
}

void write_prediction_png(const fs::path& dir, const std::string& image_name, const cv::Mat& ids,
                          const std::vector<cv::Vec3b>& palette_rgb) {
  cv::Mat bytes;
  ids.convertTo(bytes, CV_8U);
  write_palette_png(dir / (fs::path(image_name).stem().string() + ".png"), bytes, palette_rgb);
}

ConfusionMatrix evaluate(std::shared_ptr<const SegmentationDataset> dataset, const BatchPredictor& predict,
                         const EvalOptions& options) {
  check(dataset != nullptr && predict != nullptr, "evaluate: no dataset or predictor");
  LoaderOptions lo;
  lo.batch_size = options.batch_size;
  lo.num_workers = options.num_workers;
  lo.shuffle = false;
  lo.drop_last = false;
  lo.even_shards = false;  // no sample twice: every labelled pixel counts exactly once over all ranks
  lo.rank = options.rank;
  lo.world_size = options.world_size;
  lo.normalization = options.normalization;
  // the evaluation size only matters when the images differ in size; batches need one size
  check(options.batch_size == 1 || options.size.width > 0,
        "evaluation with batches larger than 1 needs an evaluation size (images differ in size)");
  DataLoader loader(dataset,
                    make_eval_sample_transform(options.size, options.original_resolution, options.corruption,
                                               options.corruption_seed, options.condition),
                    lo);
  if (!options.save_predictions_dir.empty()) ensure_directory(options.save_predictions_dir);
  ConfusionMatrix matrix(dataset->num_classes());
  std::unique_ptr<ProgressBar> bar;
  if (options.progress)
    bar = std::make_unique<ProgressBar>("eval " + dataset->name() + (options.corruption ? " " + options.corruption->name() : ""),
                                        loader.samples_per_epoch(), "img");
  loader.start_epoch(0);
  while (auto batch = loader.next()) {
    std::vector<cv::Size> sizes;
    for (const auto& l : batch->labels) sizes.push_back(l.empty() ? batch->images[sizes.size()].size() : l.size());
    const std::vector<cv::Mat> predictions = predict(*batch, sizes);
    check(predictions.size() == sizes.size(), "evaluate: the predictor returned " + std::to_string(predictions.size()) +
                                                  " maps for a batch of " + std::to_string(sizes.size()));
    for (size_t i = 0; i < predictions.size(); ++i) {
      const std::string& file = dataset->pairs()[static_cast<size_t>(batch->indices[i])].image.string();
      check(predictions[i].size() == sizes[i], "evaluate: prediction for '" + file + "' has the wrong size");
      if (!batch->labels[i].empty()) matrix.add(predictions[i], batch->labels[i], file);
      if (!options.save_predictions_dir.empty())
        write_prediction_png(options.save_predictions_dir, batch->names[i], predictions[i], dataset->classes().palette_rgb);
    }
    if (bar) {
      char post[64];
      std::snprintf(post, sizeof post, "mIoU %.2f%%", 100.0 * matrix.mean_iou());
      bar->advance(batch->size(), post);
    }
  }
  if (bar) bar->finish();
  return matrix;
}

}  // namespace t4t
