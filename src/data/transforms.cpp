#include "t4t/data/transforms.h"

#include <opencv2/imgproc.hpp>

#include "t4t/core/error.h"
#include "t4t/data/classes.h"

namespace t4t {

namespace {
// splitmix64: spreads nearby integers (epoch, index) into unrelated seeds
uint64_t mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
}  // namespace

uint64_t epoch_seed(uint64_t run_seed, int64_t epoch) { return mix(mix(run_seed) ^ static_cast<uint64_t>(epoch)); }

std::mt19937 sample_rng(uint64_t epoch_seed, uint64_t index) {
  const uint64_t s = mix(epoch_seed ^ mix(index + 1));
  std::seed_seq seq{static_cast<uint32_t>(s), static_cast<uint32_t>(s >> 32)};
  return std::mt19937(seq);
}

void resize_pair(cv::Mat& image, cv::Mat& label, cv::Size size) {
  check(size.width > 0 && size.height > 0, "resize: size must be positive");
  if (image.size() != size) cv::resize(image, image, size, 0, 0, cv::INTER_LINEAR);
  if (!label.empty() && label.size() != size) cv::resize(label, label, size, 0, 0, cv::INTER_NEAREST);
}

void hflip_pair(cv::Mat& image, cv::Mat& label) {
  cv::flip(image, image, 1);
  if (!label.empty()) cv::flip(label, label, 1);
}

void random_scale_pad_crop(cv::Mat& image, cv::Mat& label, int base_size, cv::Size crop, double min_scale,
                           double max_scale, std::mt19937& rng) {
  check(base_size > 0 && crop.width > 0 && crop.height > 0 && min_scale > 0 && max_scale >= min_scale,
        "random_scale_pad_crop: invalid sizes or scales");
  // short side: a uniform integer in [min, max] x base (random.randint in the reference)
  std::uniform_int_distribution<int> short_dist(static_cast<int>(base_size * min_scale),
                                                static_cast<int>(base_size * max_scale));
  const int short_size = short_dist(rng);
  const int w = image.cols, h = image.rows;
  cv::Size scaled = h > w ? cv::Size(short_size, static_cast<int>(1.0 * h * short_size / w))
                          : cv::Size(static_cast<int>(1.0 * w * short_size / h), short_size);
  resize_pair(image, label, scaled);
  // pad right/bottom: image with 0, label with ignore
  const int pad_w = std::max(0, crop.width - image.cols), pad_h = std::max(0, crop.height - image.rows);
  if (pad_w > 0 || pad_h > 0) {
    cv::copyMakeBorder(image, image, 0, pad_h, 0, pad_w, cv::BORDER_CONSTANT, cv::Scalar::all(0));
    if (!label.empty())
      cv::copyMakeBorder(label, label, 0, pad_h, 0, pad_w, cv::BORDER_CONSTANT, cv::Scalar::all(kIgnoreId));
  }
  std::uniform_int_distribution<int> x_dist(0, image.cols - crop.width), y_dist(0, image.rows - crop.height);
  const int x = x_dist(rng), y = y_dist(rng);
  const cv::Rect roi(x, y, crop.width, crop.height);
  image = image(roi).clone();
  if (!label.empty()) label = label(roi).clone();
}

Sample train_transform(Sample sample, const TrainTransformOptions& options, std::mt19937& rng) {
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  const bool flip = coin(rng) < 0.5;  // drawn always, so the other draws do not depend on the flip setting
  if (options.flip && flip) hflip_pair(sample.image, sample.label);
  if (options.scale_crop)
    random_scale_pad_crop(sample.image, sample.label, options.base_size, options.size, options.min_scale,
                          options.max_scale, rng);
  else
    resize_pair(sample.image, sample.label, options.size);
  photometric_augment(sample.image, options.photometric, rng);
  return sample;
}

Sample eval_transform(Sample sample, cv::Size size) {
  if (size.width > 0 && size.height > 0) resize_pair(sample.image, sample.label, size);
  return sample;
}

void to_normalized_chw(const cv::Mat& bgr, const Normalization& norm, float* out) {
  check(bgr.type() == CV_8UC3, "to_normalized_chw: expected a CV_8UC3 BGR image");
  const size_t plane = static_cast<size_t>(bgr.rows) * bgr.cols;
  float scale[3], offset[3];
  for (int c = 0; c < 3; ++c) {
    scale[c] = 1.0f / (255.0f * norm.std[c]);
    offset[c] = -norm.mean[c] / norm.std[c];
  }
  float* r = out;
  float* g = out + plane;
  float* b = out + 2 * plane;
  size_t k = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* p = bgr.ptr<uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x, ++k, p += 3) {
      b[k] = p[0] * scale[2] + offset[2];
      g[k] = p[1] * scale[1] + offset[1];
      r[k] = p[2] * scale[0] + offset[0];
    }
  }
}

void to_int64(const cv::Mat& label, int64_t* out) {
  check(label.type() == CV_32SC1, "to_int64: expected a CV_32S label map");
  size_t k = 0;
  for (int y = 0; y < label.rows; ++y) {
    const int32_t* p = label.ptr<int32_t>(y);
    for (int x = 0; x < label.cols; ++x) out[k++] = p[x];
  }
}

}  // namespace t4t
