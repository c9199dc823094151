#include "t4t/data/loader.h"

#include <algorithm>

#include "t4t/core/error.h"

namespace t4t {

SampleTransform make_train_transform(const TrainTransformOptions& options) {
  return [options](Sample s, std::mt19937& rng) { return train_transform(std::move(s), options, rng); };
}

SampleTransform make_eval_transform(cv::Size size) {
  return [size](Sample s, std::mt19937&) { return eval_transform(std::move(s), size); };
}

DataLoader::DataLoader(std::shared_ptr<const SegmentationDataset> dataset, SampleTransform transform,
                       LoaderOptions options)
    : dataset_(std::move(dataset)), transform_(std::move(transform)), options_(options) {
  check(dataset_ != nullptr, "DataLoader: no dataset");
  check(options_.batch_size > 0, "batch size must be positive, got " + std::to_string(options_.batch_size));
  check(options_.num_workers >= 0, "number of loader workers must be >= 0");
  check(options_.world_size > 0 && options_.rank >= 0 && options_.rank < options_.world_size,
        "rank " + std::to_string(options_.rank) + " is outside world size " + std::to_string(options_.world_size));
  options_.prefetch_batches = std::max(1, options_.prefetch_batches);
  check(dataset_->size() >= static_cast<size_t>(options_.world_size),
        dataset_->name() + ": " + std::to_string(dataset_->size()) + " samples cannot be shared by " +
            std::to_string(options_.world_size) + " processes");
  check(batches_per_epoch() > 0, dataset_->name() + ": " + std::to_string(samples_per_epoch()) +
                                     " samples per process make no batch of " + std::to_string(options_.batch_size) +
                                     " (drop_last)");
}

DataLoader::~DataLoader() { stop(); }

int64_t DataLoader::samples_per_epoch() const {
  const int64_t n = static_cast<int64_t>(dataset_->size()), w = options_.world_size, r = options_.rank;
  if (options_.even_shards) return n / w;
  return (n - r + w - 1) / w;  // positions r, r+w, ... below n
}

int64_t DataLoader::batches_per_epoch() const {
  const int64_t per = samples_per_epoch(), b = options_.batch_size;
  return options_.drop_last ? per / b : (per + b - 1) / b;
}

std::vector<int64_t> DataLoader::epoch_indices(int64_t epoch) const {
  const int64_t n = static_cast<int64_t>(dataset_->size());
  std::vector<int64_t> order(n);
  for (int64_t i = 0; i < n; ++i) order[i] = i;
  if (options_.shuffle) {
    // Fisher-Yates with explicit draws: the same permutation on every platform and standard library
    std::mt19937_64 rng(epoch_seed(options_.seed, epoch));
    for (int64_t i = n - 1; i > 0; --i) std::swap(order[i], order[rng() % static_cast<uint64_t>(i + 1)]);
  }
  std::vector<int64_t> mine;
  const int64_t per = samples_per_epoch();
  for (int64_t k = 0; k < per; ++k) mine.push_back(order[options_.rank + k * options_.world_size]);
  return mine;
}

void DataLoader::start_epoch(int64_t epoch) {
  stop();
  order_ = epoch_indices(epoch);
  epoch_seed_ = epoch_seed(options_.seed, epoch);
  num_batches_ = batches_per_epoch();
  next_to_make_ = next_to_return_ = 0;
  for (int i = 0; i < options_.num_workers; ++i) workers_.emplace_back([this] { worker_loop(); });
}

void DataLoader::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  space_cv_.notify_all();
  for (auto& t : workers_) t.join();
  workers_.clear();
  std::lock_guard<std::mutex> lock(mutex_);
  stopping_ = false;
  ready_.clear();
  errors_.clear();
}

Batch DataLoader::make_batch(int64_t batch_number) const {
  Batch batch;
  batch.number = batch_number;
  const int64_t begin = batch_number * options_.batch_size;
  const int64_t end = std::min<int64_t>(begin + options_.batch_size, static_cast<int64_t>(order_.size()));
  for (int64_t pos = begin; pos < end; ++pos) {
    const int64_t index = order_[pos];
    std::mt19937 rng = sample_rng(epoch_seed_, static_cast<uint64_t>(index));
    Sample s = transform_ ? transform_(dataset_->get(static_cast<size_t>(index)), rng)
                          : dataset_->get(static_cast<size_t>(index));
    batch.images.push_back(std::move(s.image));
    batch.labels.push_back(std::move(s.label));
    batch.names.push_back(std::move(s.name));
    batch.indices.push_back(index);
  }
  if (!options_.make_buffers || batch.images.empty()) return batch;
  const cv::Size size = batch.images.front().size();
  bool same = true, labelled = true;
  for (size_t i = 0; i < batch.images.size(); ++i) {
    same = same && batch.images[i].size() == size;
    labelled = labelled && !batch.labels[i].empty() && batch.labels[i].size() == size;
  }
  if (!same) return batch;
  batch.height = size.height;
  batch.width = size.width;
  const size_t plane = static_cast<size_t>(size.area());
  batch.pixels.resize(batch.images.size() * 3 * plane);
  for (size_t i = 0; i < batch.images.size(); ++i)
    to_normalized_chw(batch.images[i], options_.normalization, batch.pixels.data() + i * 3 * plane);
  if (labelled) {
    batch.targets.resize(batch.images.size() * plane);
    for (size_t i = 0; i < batch.labels.size(); ++i) to_int64(batch.labels[i], batch.targets.data() + i * plane);
  }
  return batch;
}

void DataLoader::worker_loop() {
  for (;;) {
    int64_t b;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      space_cv_.wait(lock, [&] {
        return stopping_ || next_to_make_ >= num_batches_ ||
               next_to_make_ < next_to_return_ + options_.prefetch_batches;
      });
      if (stopping_ || next_to_make_ >= num_batches_) return;
      b = next_to_make_++;
    }
    std::optional<Batch> batch;
    std::exception_ptr error;
    try {
      batch = make_batch(b);
    } catch (...) {
      error = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (error)
        errors_[b] = std::move(error);  // the worker keeps no reference to the exception
      else
        ready_[b] = std::move(*batch);
    }
    ready_cv_.notify_all();
  }
}

std::optional<Batch> DataLoader::next() {
  if (next_to_return_ >= num_batches_) return std::nullopt;
  const int64_t b = next_to_return_;
  if (workers_.empty()) {  // synchronous mode
    ++next_to_return_;
    return make_batch(b);
  }
  std::unique_lock<std::mutex> lock(mutex_);
  ready_cv_.wait(lock, [&] { return ready_.count(b) || errors_.count(b); });
  ++next_to_return_;
  std::exception_ptr error;
  std::optional<Batch> batch;
  if (auto e = errors_.find(b); e != errors_.end()) {
    error = e->second;
    errors_.erase(e);
  } else {
    auto it = ready_.find(b);
    batch = std::move(it->second);
    ready_.erase(it);
  }
  lock.unlock();
  space_cv_.notify_all();
  if (error) std::rethrow_exception(error);
  return batch;
}

}  // namespace t4t
