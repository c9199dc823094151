// The input conditioning (t4t/data/condition.h): a clean picture passes unchanged; salt and pepper,
// sensor noise and a washed-out contrast are measured and undone; the options are checked; no image
// size or type makes it crash. And the evaluation applies it after the corruption.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "t4t/core/error.h"
#include "t4t/core/image_io.h"
#include "t4t/data/condition.h"
#include "t4t/data/corrupt.h"
#include "t4t/eval/evaluate.h"
#include "t4t/sim/dataset.h"
#include "test_util.h"

using namespace t4t;
using ::testing::HasSubstr;

namespace {

// A clean picture: smooth gradients, flat blocks with sharp edges, a black and a white patch.
cv::Mat picture(int h = 128, int w = 160) {
  cv::Mat img(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uint8_t>(50 + x * 150 / w), static_cast<uint8_t>(60 + y * 120 / h),
                                          static_cast<uint8_t>(90 + (x + y) * 60 / (w + h)));
  cv::rectangle(img, cv::Rect(10, 10, 40, 40), cv::Scalar(200, 40, 40), cv::FILLED);
  cv::rectangle(img, cv::Rect(70, 50, 50, 40), cv::Scalar(30, 180, 220), cv::FILLED);
  cv::rectangle(img, cv::Rect(20, 80, 24, 24), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::rectangle(img, cv::Rect(120, 10, 24, 24), cv::Scalar(255, 255, 255), cv::FILLED);
  return img;
}

cv::Mat with_gaussian_noise(const cv::Mat& img, double sigma, uint64_t seed = 3) {
  cv::Mat f, n(img.size(), CV_32FC3), out;
  img.convertTo(f, CV_32FC3);
  cv::RNG rng(seed);
  rng.fill(n, cv::RNG::NORMAL, 0, sigma);
  cv::Mat(f + n).convertTo(out, CV_8UC3);
  return out;
}

double psnr(const cv::Mat& a, const cv::Mat& b) { return cv::PSNR(a, b); }

double luminance_range(const cv::Mat& bgr) {
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  double lo, hi;
  cv::minMaxLoc(g, &lo, &hi);
  return hi - lo;
}

TEST(Condition, ACleanPicturePassesUnchanged) {
  const cv::Mat img = picture();
  ConditionReport r;
  const cv::Mat out = condition_image(img, {}, &r);
  EXPECT_FALSE(r.changed()) << r.describe();
  EXPECT_EQ(cv::norm(out, img, cv::NORM_INF), 0);
  EXPECT_LT(r.noise_sigma, 2.0);
  // the black and white patches are extreme but not isolated (only their corners differ from their
  // median), far under the share that is acted on
  EXPECT_LT(r.impulse_share, ConditionOptions{}.impulse_min_share / 4);
  EXPECT_EQ(r.impulse_replaced, 0);
  EXPECT_GT(r.range, 100);
  EXPECT_THAT(r.describe(), HasSubstr("unchanged"));
  // the output is a copy: the input is never written
  EXPECT_NE(out.data, img.data);
}

TEST(Condition, TheNoiseEstimateFollowsTheNoiseAndTheSmoothingRemovesMostOfIt) {
  const cv::Mat img = picture(192, 256);
  double last_gain = 0;
  for (double sigma : {10.0, 20.0, 35.0}) {
    const cv::Mat noisy = with_gaussian_noise(img, sigma);
    ConditionReport r;
    const cv::Mat out = condition_image(noisy, {}, &r);
    // clipping at 0 and 255 (the black and white patches) takes a little off the estimate
    EXPECT_NEAR(r.noise_sigma, sigma, 0.15 * sigma) << "sigma " << sigma;
    EXPECT_GT(r.blur_sigma, 0) << "sigma " << sigma;
    EXPECT_LE(r.blur_sigma, ConditionOptions{}.max_blur);
    const double gain = psnr(out, img) - psnr(noisy, img);
    EXPECT_GT(gain, sigma < 15 ? 3.0 : 5.0) << "sigma " << sigma << ": " << r.describe();
    EXPECT_GT(gain, last_gain - 1.0);  // more noise, at least as much gained
    last_gain = gain;
  }
  // below the threshold nothing is smoothed
  ConditionReport r;
  condition_image(with_gaussian_noise(img, 2.0), {}, &r);
  EXPECT_EQ(r.blur_sigma, 0) << r.describe();
}

TEST(Condition, NonLocalMeansIsTheOtherMethod) {
  const cv::Mat img = picture(96, 128), noisy = with_gaussian_noise(img, 25);
  ConditionOptions o;
  o.denoise_method = "nlm";
  ConditionReport r;
  const cv::Mat out = condition_image(noisy, o, &r);
  EXPECT_TRUE(r.nlm);
  EXPECT_EQ(r.blur_sigma, 0);
  EXPECT_GT(psnr(out, img), psnr(noisy, img) + 5.0);
  EXPECT_THAT(r.describe(), HasSubstr("non-local means"));
}

TEST(Condition, SaltAndPepperIsReplacedByTheMedianAndNothingElseIs) {
  const cv::Mat img = picture();
  cv::Mat noisy = img.clone();
  cv::RNG rng(7);
  int planted = 0;
  for (int i = 0; i < noisy.rows * noisy.cols * 3 / 20; ++i) {  // 5% of the values
    const int y = rng.uniform(0, noisy.rows), x = rng.uniform(0, noisy.cols), c = rng.uniform(0, 3);
    uint8_t& v = noisy.at<cv::Vec3b>(y, x)[c];
    const uint8_t salt = rng.uniform(0, 2) ? 255 : 0;
    if (std::abs(int(v) - int(salt)) > 64) ++planted;
    v = salt;
  }
  ConditionReport r;
  const cv::Mat out = condition_image(noisy, {}, &r);
  const double planted_share = static_cast<double>(planted) / static_cast<double>(img.total() * 3);
  EXPECT_NEAR(r.impulse_share, planted_share, 0.01);
  EXPECT_NEAR(r.impulse_replaced, r.impulse_share, 1e-12);
  EXPECT_GT(psnr(out, img), 30.0) << r.describe();
  EXPECT_LT(psnr(noisy, img), 20.0);

  // the suite's impulse noise at severity 3 too
  std::mt19937 g(1);
  const cv::Mat suite = corrupt(img, {CorruptionKind::impulse_noise, 3}, g);
  EXPECT_GT(psnr(condition_image(suite), img), psnr(suite, img) + 10.0);

  // off: measured, not done
  ConditionOptions off;
  off.impulse = false;
  condition_image(noisy, off, &r);
  EXPECT_GT(r.impulse_share, 0.01);
  EXPECT_EQ(r.impulse_replaced, 0);
}

TEST(Condition, AWashedOutPictureIsStretchedBackToTheMinimumRange) {
  const cv::Mat img = picture();
  cv::Mat flat;
  img.convertTo(flat, CV_8UC3, 0.1, 0.9 * 128);  // contrast x0.1 around mid-grey
  ConditionReport r;
  // off by default: measured, not done
  EXPECT_EQ(cv::norm(condition_image(flat, {}, &r), flat, cv::NORM_INF), 0);
  EXPECT_LT(r.range, ConditionOptions{}.min_range);
  EXPECT_EQ(r.gain, 1);
  ConditionOptions o;
  o.levels = true;
  const cv::Mat out = condition_image(flat, o, &r);
  EXPECT_LT(r.range, o.min_range);
  EXPECT_GT(r.gain, 1.5);
  EXPECT_NEAR(r.gain, o.min_range / r.range, 1e-9);
  EXPECT_GT(luminance_range(out), luminance_range(flat) * 1.5);
  EXPECT_NEAR(cv::mean(out)[1], cv::mean(flat)[1], 12.0);  // around the same middle
  // limited by max_gain
  cv::Mat flatter;
  img.convertTo(flatter, CV_8UC3, 0.02, 0.98 * 128);
  condition_image(flatter, o, &r);
  EXPECT_DOUBLE_EQ(r.gain, o.max_gain);
  // a dark, washed-out frame is lifted without clipping its bright end off
  cv::Mat dark;
  img.convertTo(dark, CV_8UC3, 0.15, 5);
  const cv::Mat lifted = condition_image(dark, o, &r);
  EXPECT_GT(r.gain, 1);
  double lo, hi;
  cv::minMaxLoc(lifted.reshape(1), &lo, &hi);
  EXPECT_LT(hi, 255);
}

TEST(Condition, WhiteBalanceIsOptInAndLeavesTheAllowedCast) {
  const cv::Mat img = picture();
  std::vector<cv::Mat> ch;
  cv::split(img, ch);
  ch[0].convertTo(ch[0], CV_8U, 0.55);  // blue down: warm tungsten light
  cv::Mat warm;
  cv::merge(ch, warm);
  ConditionReport r;
  condition_image(warm, {}, &r);
  EXPECT_GT(r.cast, 1.5);
  EXPECT_FALSE(r.balanced);  // off by default
  ConditionOptions o;
  o.white_balance = true;
  const cv::Mat out = condition_image(warm, o, &r);
  EXPECT_TRUE(r.balanced);
  const cv::Scalar m = cv::mean(out);
  const double cast = std::max({m[0], m[1], m[2]}) / std::min({m[0], m[1], m[2]});
  EXPECT_NEAR(cast, o.max_cast, 0.05);
}

TEST(Condition, BadOptionsAreErrorsNamingTheOption) {
  auto error_of = [](const ConditionOptions& o) {
    try {
      check_condition_options(o);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  ConditionOptions o;
  EXPECT_EQ(error_of(o), "");
  o.noise_threshold = -1;
  EXPECT_THAT(error_of(o), HasSubstr("noise_threshold is -1"));
  o = {};
  o.max_gain = std::nan("");
  EXPECT_THAT(error_of(o), HasSubstr("max_gain"));
  o = {};
  o.min_range = 0;
  EXPECT_THAT(error_of(o), HasSubstr("min_range"));
  o = {};
  o.denoise_method = "wavelet";
  EXPECT_THAT(error_of(o), HasSubstr("'wavelet', expected gaussian or nlm"));
  EXPECT_THROW(condition_image(picture(), o), Error);
}

TEST(Condition, AnyImageSizeAndTheWrongTypeNeverCrash) {
  for (const cv::Size s : {cv::Size(1, 1), cv::Size(2, 2), cv::Size(3, 1), cv::Size(1, 7), cv::Size(3, 3), cv::Size(5, 2)}) {
    cv::Mat img(s, CV_8UC3);
    cv::randu(img, 0, 256);
    ConditionReport r;
    const cv::Mat out = condition_image(img, {}, &r);
    EXPECT_EQ(out.size(), s);
    EXPECT_EQ(out.type(), CV_8UC3);
    ConditionOptions nlm;
    nlm.denoise_method = "nlm";
    EXPECT_EQ(condition_image(img, nlm).size(), s);
  }
  EXPECT_TRUE(condition_image(cv::Mat(0, 0, CV_8UC3)).empty());
  EXPECT_THROW(condition_image(cv::Mat(8, 8, CV_8UC1, cv::Scalar(3))), Error);
  EXPECT_THROW(condition_image(cv::Mat(8, 8, CV_32FC3, cv::Scalar(0.5))), Error);
  // a non-contiguous view (a crop) is read correctly
  const cv::Mat big = picture();
  const cv::Mat crop = big(cv::Rect(5, 5, 60, 50));
  EXPECT_EQ(cv::norm(condition_image(crop), crop, cv::NORM_INF), 0);
}

TEST(Condition, TheEvaluationConditionsAfterTheCorruption) {
  Sample s;
  s.image = picture();
  s.label = cv::Mat(s.image.size(), CV_32SC1, cv::Scalar(1));
  s.index = 4;
  const Corruption c{CorruptionKind::impulse_noise, 2};
  std::mt19937 unused(0);
  const Sample corrupted = make_eval_sample_transform(cv::Size(), false, c, 9)(s, unused);
  const Sample conditioned = make_eval_sample_transform(cv::Size(), false, c, 9, ConditionOptions{})(s, unused);
  EXPECT_EQ(cv::norm(conditioned.image, condition_image(corrupted.image), cv::NORM_INF), 0);
  EXPECT_GT(psnr(conditioned.image, s.image), psnr(corrupted.image, s.image) + 10);
  // without a corruption a clean image is left as it is
  const Sample clean = make_eval_sample_transform(cv::Size(), false, std::nullopt, 0, ConditionOptions{})(s, unused);
  EXPECT_EQ(cv::norm(clean.image, s.image, cv::NORM_INF), 0);
}

}  // namespace

namespace {
// The generated world's own views (close-ups, room views, general views; JPEG and PNG as written):
// the defaults leave every one of them as it is, so turning the conditioning on changes nothing on
// clean input (the README's 18 test splits score the same with it; scripts/robust_condition.sh).
TEST(Condition, TheDefaultsLeaveCleanRendersUnchanged) {
  TempDir dir;
  int views = 0, changed = 0;
  for (const auto& [format, room] : {std::pair<std::string, double>{"trans10k", 0.0}, {"trans10k", 1.0}, {"stanford2d3d", 0.0}}) {
    sim::DatasetOptions o;
    o.format = format;
    o.out = dir.path() / (format + std::to_string(static_cast<int>(room)));
    o.test = 16;
    o.room_views = room;
    o.seed = 4242;
    o.threads = 2;
    sim::write_dataset(o);
    for (const auto& e : fs::recursive_directory_iterator(o.out)) {
      const std::string p = e.path().string();
      if (p.find("mask") != std::string::npos || p.find("semantic") != std::string::npos) continue;
      if (e.path().extension() != ".jpg" && e.path().extension() != ".png") continue;
      const cv::Mat img = read_image(e.path());
      ConditionReport r;
      const cv::Mat out = condition_image(img, {}, &r);
      ++views;
      if (cv::norm(out, img, cv::NORM_INF) != 0) {
        ++changed;
        ADD_FAILURE() << p << ": " << r.describe();
      }
    }
  }
  EXPECT_EQ(views, 48);
  EXPECT_EQ(changed, 0);
}
}  // namespace
