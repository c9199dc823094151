#include <gtest/gtest.h>

#include <set>

#include "t4t/data/transforms.h"

namespace t4t {
namespace {

cv::Mat ramp_label(cv::Size size, int classes) {
  cv::Mat l(size, CV_32SC1);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) l.at<int32_t>(y, x) = (x * classes) / size.width;
  return l;
}

std::set<int> values(const cv::Mat& l) {
  std::set<int> v;
  for (int y = 0; y < l.rows; ++y)
    for (int x = 0; x < l.cols; ++x) v.insert(l.at<int32_t>(y, x));
  return v;
}

TEST(TransformsTest, ResizeUsesNearestForLabels) {
  cv::Mat image(40, 60, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::Mat label = ramp_label({60, 40}, 5);
  label.at<int32_t>(0, 0) = -1;
  resize_pair(image, label, {33, 17});
  EXPECT_EQ(image.size(), cv::Size(33, 17));
  EXPECT_EQ(label.size(), cv::Size(33, 17));
  EXPECT_EQ(label.type(), CV_32SC1);
  for (int v : values(label)) EXPECT_TRUE(v >= -1 && v < 5) << v;  // no blended ids
  EXPECT_EQ(label.at<int32_t>(0, 0), -1);
  EXPECT_EQ(label.at<int32_t>(10, 32), 4);
}

TEST(TransformsTest, FlipMirrorsImageAndLabelTogether) {
  cv::Mat image(2, 3, CV_8UC3, cv::Scalar::all(0));
  image.at<cv::Vec3b>(0, 0) = cv::Vec3b(255, 255, 255);
  cv::Mat label = ramp_label({3, 2}, 3);
  hflip_pair(image, label);
  EXPECT_EQ(image.at<cv::Vec3b>(0, 2), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(label.at<int32_t>(0, 0), 2);
  EXPECT_EQ(label.at<int32_t>(0, 2), 0);
}

TEST(TransformsTest, ScalePadCropGivesTheCropSizeAndPadsLabelsWithIgnore) {
  std::mt19937 rng(3);
  bool saw_padding = false;
  for (int trial = 0; trial < 20; ++trial) {
    cv::Mat image(50, 100, CV_8UC3, cv::Scalar(1, 2, 3));
    cv::Mat label(50, 100, CV_32SC1, cv::Scalar(7));
    // base 40: short side in [20, 80]; crop 64x64 needs padding whenever the short side < 64
    random_scale_pad_crop(image, label, 40, {64, 64}, 0.5, 2.0, rng);
    ASSERT_EQ(image.size(), cv::Size(64, 64));
    ASSERT_EQ(label.size(), cv::Size(64, 64));
    const auto v = values(label);
    for (int x : v) EXPECT_TRUE(x == 7 || x == -1);
    if (v.count(-1)) {
      saw_padding = true;
      EXPECT_EQ(label.at<int32_t>(63, 63), -1);  // padding is at the bottom/right
      EXPECT_EQ(image.at<cv::Vec3b>(63, 63), cv::Vec3b(0, 0, 0));
    }
  }
  EXPECT_TRUE(saw_padding);
}

TEST(TransformsTest, TrainTransformIsDeterministicPerSampleSeed) {
  TrainTransformOptions opt;
  opt.size = {32, 24};
  opt.scale_crop = true;
  opt.base_size = 24;
  Sample s;
  s.image = cv::Mat(30, 40, CV_8UC3);
  cv::randu(s.image, 0, 255);
  s.label = ramp_label({40, 30}, 4);
  const uint64_t seed = epoch_seed(1024, 3);
  auto a_rng = sample_rng(seed, 5), b_rng = sample_rng(seed, 5);
  const Sample a = train_transform(s, opt, a_rng), b = train_transform(s, opt, b_rng);
  EXPECT_EQ(a.image.size(), cv::Size(32, 24));
  EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(a.label, b.label, cv::NORM_INF), 0);
  // other samples and other epochs draw other numbers
  EXPECT_NE(sample_rng(seed, 5)(), sample_rng(seed, 6)());
  EXPECT_NE(sample_rng(epoch_seed(1024, 3), 5)(), sample_rng(epoch_seed(1024, 4), 5)());
  // flips happen about half of the time
  TrainTransformOptions resize_only;
  resize_only.size = {40, 30};
  int flipped = 0;
  for (int i = 0; i < 200; ++i) {
    auto rng = sample_rng(seed, i);
    flipped += train_transform(s, resize_only, rng).label.at<int32_t>(0, 0) == 3;
  }
  EXPECT_GT(flipped, 70);
  EXPECT_LT(flipped, 130);
}

TEST(TransformsTest, EvalTransformResizesBothOrKeeps) {
  Sample s;
  s.image = cv::Mat(30, 40, CV_8UC3, cv::Scalar::all(9));
  s.label = ramp_label({40, 30}, 4);
  EXPECT_EQ(eval_transform(s, {16, 16}).label.size(), cv::Size(16, 16));
  EXPECT_EQ(eval_transform(s, {}).label.size(), cv::Size(40, 30));
}

TEST(TransformsTest, NormalisesToRgbPlanes) {
  cv::Mat bgr(1, 2, CV_8UC3);
  bgr.at<cv::Vec3b>(0, 0) = cv::Vec3b(0, 128, 255);  // B G R
  bgr.at<cv::Vec3b>(0, 1) = cv::Vec3b(255, 0, 0);
  Normalization n;
  float out[6];
  to_normalized_chw(bgr, n, out);
  EXPECT_NEAR(out[0], (1.0f - 0.485f) / 0.229f, 1e-5);        // R of pixel 0
  EXPECT_NEAR(out[1], (0.0f - 0.485f) / 0.229f, 1e-5);        // R of pixel 1
  EXPECT_NEAR(out[2], (128 / 255.0f - 0.456f) / 0.224f, 1e-5);  // G
  EXPECT_NEAR(out[4], (0.0f - 0.406f) / 0.225f, 1e-5);        // B of pixel 0
  EXPECT_NEAR(out[5], (1.0f - 0.406f) / 0.225f, 1e-5);        // B of pixel 1
  cv::Mat label = ramp_label({2, 1}, 2);
  label.at<int32_t>(0, 0) = -1;
  int64_t ids[2];
  to_int64(label, ids);
  EXPECT_EQ(ids[0], -1);
  EXPECT_EQ(ids[1], 1);
}

}  // namespace
}  // namespace t4t
