#pragma once
// The transforms of the training protocol (paper section IV-A, SegmenTron's _sync_transform):
// resize (image bilinear, label nearest), random horizontal flip, and for the driving datasets a
// random scale of the short side in [0.5, 2.0] x base size, padding (label with ignore) and a random
// crop. Random choices come from a std::mt19937 per sample seeded from (epoch seed, sample index), so
// a run is reproducible whatever the number of loader threads or machines.
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <random>

#include "t4t/data/corrupt.h"
#include "t4t/data/dataset.h"

namespace t4t {

// Per-channel normalisation in RGB order on [0, 1] pixel values: (x / 255 - mean) / std.
struct Normalization {
  std::array<float, 3> mean{0.485f, 0.456f, 0.406f};  // ImageNet, as the reference configs use
  std::array<float, 3> std{0.229f, 0.224f, 0.225f};
};

struct TrainTransformOptions {
  cv::Size size{512, 512};  // the training (crop) size, width x height
  bool flip = true;         // random horizontal flip, p = 0.5 (AUG.MIRROR)
  // false: resize to `size` (Trans10K-v2, Stanford2D3D). true: random scale of the short side in
  // [min_scale, max_scale] x base_size, pad to `size` (image 0, label ignore), random crop of `size`
  // (the driving datasets; AUG.CROP).
  bool scale_crop = false;
  int base_size = 512;      // TRAIN.BASE_SIZE
  double min_scale = 0.5, max_scale = 2.0;
  // Photometric and corruption augmentation after the geometry (off by default; see corrupt.h). Its
  // draws come after the others, so a run without it is the same as before it existed.
  PhotometricAugmentation photometric;
};

// The generator of sample `index` in the epoch whose seed is `epoch_seed` (see epoch_seed()).
std::mt19937 sample_rng(uint64_t epoch_seed, uint64_t index);
// The seed of epoch `epoch` of a run seeded with `run_seed`.
uint64_t epoch_seed(uint64_t run_seed, int64_t epoch);

// Resizes image (bilinear) and label (nearest) to `size`; an empty label stays empty.
void resize_pair(cv::Mat& image, cv::Mat& label, cv::Size size);
// Mirrors both left-right.
void hflip_pair(cv::Mat& image, cv::Mat& label);
// The driving datasets' augmentation: short side -> uniform integer in [min, max] x base_size,
// aspect kept; pad right/bottom to at least `crop` (image 0, label ignore); random crop of `crop`.
void random_scale_pad_crop(cv::Mat& image, cv::Mat& label, int base_size, cv::Size crop, double min_scale,
                           double max_scale, std::mt19937& rng);

// The training transform in the order of SegmenTron's _sync_transform: random mirror, then
// scale-pad-crop (options.scale_crop) or resize to options.size, then the photometric augmentation.
Sample train_transform(Sample sample, const TrainTransformOptions& options, std::mt19937& rng);
// The reference evaluation protocol: image and label resized to `size` (label nearest). An empty
// size keeps the sample as it is (scoring at the original resolution).
Sample eval_transform(Sample sample, cv::Size size);

// Writes a CV_8UC3 BGR image as 3 planes (R, G, B) of normalised floats into `out`
// (3 * rows * cols floats), the layout of a CHW tensor.
void to_normalized_chw(const cv::Mat& bgr, const Normalization& norm, float* out);
// Writes a CV_32S label map as int64 ids (-1 = ignore) into `out` (rows * cols values).
void to_int64(const cv::Mat& label, int64_t* out);

}  // namespace t4t
