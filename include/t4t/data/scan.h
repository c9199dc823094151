#pragma once
// Reads every pair of a dataset once (in parallel, with a progress bar): finds corrupt images and
// bad labels before a long training run starts, and counts the pixels per class.
#include <cstdint>
#include <string>
#include <vector>

#include "t4t/data/dataset.h"

namespace t4t {

struct DatasetStats {
  int64_t samples = 0;
  std::vector<int64_t> class_pixels;  // per class id
  int64_t ignored_pixels = 0;
  cv::Size min_size, max_size;        // of the images
  std::vector<std::string> errors;    // one message per unreadable sample (names the file)
};

// Scans all samples with `num_workers` threads. Errors are collected (up to `max_errors`, then the
// scan stops) rather than thrown, so one run reports every bad file.
DatasetStats scan_dataset(std::shared_ptr<const SegmentationDataset> dataset, int num_workers = 2,
                          bool progress = true, size_t max_errors = 20);

}  // namespace t4t
