#include "t4t/data/scan.h"

#include <algorithm>

#include "t4t/core/error.h"
#include "t4t/core/progress.h"
#include "t4t/data/loader.h"

namespace t4t {

DatasetStats scan_dataset(std::shared_ptr<const SegmentationDataset> dataset, int num_workers, bool progress,
                          size_t max_errors) {
  check(dataset != nullptr, "scan_dataset: no dataset");
  DatasetStats stats;
  stats.class_pixels.assign(static_cast<size_t>(dataset->num_classes()), 0);
  LoaderOptions lo;
  lo.batch_size = 1;
  lo.num_workers = num_workers;
  lo.shuffle = false;
  lo.drop_last = false;
  lo.make_buffers = false;
  DataLoader loader(dataset, nullptr, lo);
  std::unique_ptr<ProgressBar> bar;
  if (progress) bar = std::make_unique<ProgressBar>("scan " + dataset->name(), static_cast<int64_t>(dataset->size()), "img");
  loader.start_epoch(0);
  for (;;) {
    std::optional<Batch> batch;
    try {
      batch = loader.next();
    } catch (const std::exception& e) {
      stats.errors.push_back(e.what());
      if (bar) bar->advance(1, std::to_string(stats.errors.size()) + " errors");
      if (stats.errors.size() >= max_errors) break;
      continue;
    }
    if (!batch) break;
    const cv::Mat& image = batch->images[0];
    const cv::Mat& label = batch->labels[0];
    if (stats.samples == 0) stats.min_size = stats.max_size = image.size();
    stats.min_size = {std::min(stats.min_size.width, image.cols), std::min(stats.min_size.height, image.rows)};
    stats.max_size = {std::max(stats.max_size.width, image.cols), std::max(stats.max_size.height, image.rows)};
    ++stats.samples;
    for (int y = 0; y < label.rows; ++y) {
      const int32_t* p = label.ptr<int32_t>(y);
      for (int x = 0; x < label.cols; ++x) {
        if (p[x] < 0)
          ++stats.ignored_pixels;
        else
          ++stats.class_pixels[static_cast<size_t>(p[x])];
      }
    }
    if (bar) bar->advance(1, stats.errors.empty() ? "" : std::to_string(stats.errors.size()) + " errors");
  }
  loader.stop();
  if (bar) bar->finish();
  return stats;
}

}  // namespace t4t
