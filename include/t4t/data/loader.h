#pragma once
// A multi-threaded batch loader: N worker threads decode and transform samples into a bounded
// prefetch queue while the trainer computes. Torch-free: a Batch carries the cv::Mat samples and,
// when all samples have the same size, contiguous normalised NCHW floats and NHW int64 targets that
// torch::from_blob can wrap without a copy.
//
// Order: with shuffle, epoch e visits a permutation of the dataset drawn from (seed, e), the same on
// every rank. Sharding for distributed training: rank r of W takes positions r, r+W, r+2W, ... of that
// order, so rank r's batch b together with the other ranks' batch b is exactly batch b of a single
// process with W times the batch size. With even_shards the order is cut to a multiple of W so every
// rank has the same number of samples (and batches). Augmentation randomness is seeded per sample
// from (epoch seed, dataset index): independent of thread count, rank and world size.
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <thread>
#include <vector>

#include "t4t/data/dataset.h"
#include "t4t/data/transforms.h"

namespace t4t {

struct Batch {
  std::vector<cv::Mat> images;  // CV_8UC3 BGR after the transform
  std::vector<cv::Mat> labels;  // CV_32S ids, -1 = ignore (empty for unlabelled samples)
  std::vector<std::string> names;
  std::vector<int64_t> indices;  // dataset indices
  // Filled when every image of the batch has the same size (and labels when every sample has one):
  std::vector<float> pixels;     // N x 3 x H x W, RGB, normalised
  std::vector<int64_t> targets;  // N x H x W, -1 = ignore
  int height = 0, width = 0;
  int64_t number = 0;  // position of the batch in this rank's epoch
  int size() const { return static_cast<int>(images.size()); }
};

// Turns a decoded sample into a training/evaluation sample; `rng` is the sample's own generator.
using SampleTransform = std::function<Sample(Sample, std::mt19937& rng)>;

// A SampleTransform for the training protocol, and one for the reference evaluation protocol.
SampleTransform make_train_transform(const TrainTransformOptions& options);
SampleTransform make_eval_transform(cv::Size size);

struct LoaderOptions {
  int batch_size = 4;
  int num_workers = 2;        // 0 = decode in the calling thread
  int prefetch_batches = 4;   // at most this many finished batches wait in memory
  bool shuffle = true;
  bool drop_last = true;      // drop a last batch smaller than batch_size
  bool even_shards = true;    // cut the order so every rank gets the same number of samples
  uint64_t seed = 1024;       // the reference's SEED
  int rank = 0, world_size = 1;
  bool make_buffers = true;   // fill Batch::pixels/targets
  Normalization normalization;
};

class DataLoader {
 public:
  DataLoader(std::shared_ptr<const SegmentationDataset> dataset, SampleTransform transform, LoaderOptions options);
  ~DataLoader();
  DataLoader(const DataLoader&) = delete;
  DataLoader& operator=(const DataLoader&) = delete;

  // The dataset indices this rank visits in epoch `epoch`, in order.
  std::vector<int64_t> epoch_indices(int64_t epoch) const;
  // Number of batches per epoch on every rank.
  int64_t batches_per_epoch() const;
  // Samples this rank visits per epoch (after sharding, before drop_last).
  int64_t samples_per_epoch() const;

  // Starts producing epoch `epoch` (stops any epoch in progress). Call next() until it returns nothing.
  void start_epoch(int64_t epoch);
  // The next batch of the epoch in order, or std::nullopt at its end. A worker's error (a corrupt
  // image, a bad label) is rethrown here as the t4t::Error that names the file.
  std::optional<Batch> next();
  // Stops the workers of the current epoch (also done by the destructor and start_epoch).
  void stop();

  const SegmentationDataset& dataset() const { return *dataset_; }
  const LoaderOptions& options() const { return options_; }

 private:
  Batch make_batch(int64_t batch_number) const;
  void worker_loop();

  std::shared_ptr<const SegmentationDataset> dataset_;
  SampleTransform transform_;
  LoaderOptions options_;

  // the current epoch
  std::vector<int64_t> order_;
  uint64_t epoch_seed_ = 0;
  int64_t num_batches_ = 0;
  int64_t next_to_make_ = 0;     // next batch a worker takes
  int64_t next_to_return_ = 0;   // next batch next() returns
  bool stopping_ = false;
  std::map<int64_t, Batch> ready_;
  std::map<int64_t, std::exception_ptr> errors_;
  std::mutex mutex_;
  std::condition_variable ready_cv_, space_cv_;
  std::vector<std::thread> workers_;
};

}  // namespace t4t
