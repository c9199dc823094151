// The corruption suite (t4t/data/corrupt.h): each corruption changes the image as it should, grows with
// its severity, and is deterministic by its generator; the spec parser; the training augmentation.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "t4t/core/error.h"
#include "t4t/core/config.h"
#include "t4t/data/condition.h"
#include "t4t/data/corrupt.h"
#include "t4t/data/from_config.h"
#include "t4t/data/transforms.h"

using namespace t4t;

namespace {
// A test picture with flat areas, edges and colour: coloured blocks on a grey gradient.
cv::Mat picture(int h = 96, int w = 128) {
  cv::Mat img(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.at<cv::Vec3b>(y, x) = cv::Vec3b(60 + x, 60 + x, 60 + x);
  cv::rectangle(img, cv::Rect(10, 10, 30, 30), cv::Scalar(200, 40, 40), cv::FILLED);
  cv::rectangle(img, cv::Rect(60, 40, 40, 30), cv::Scalar(30, 180, 220), cv::FILLED);
  cv::circle(img, cv::Point(90, 20), 10, cv::Scalar(20, 20, 20), cv::FILLED);
  return img;
}

cv::Mat run(const cv::Mat& img, CorruptionKind k, int sev, uint64_t seed = 1) {
  std::mt19937 rng(static_cast<uint32_t>(seed));
  return corrupt(img, {k, sev}, rng);
}

double mean_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  return cv::mean(d.reshape(1))[0];
}

// std of (corrupted - clean) over a flat mid-grey image: the added noise
double noise_std(CorruptionKind k, int sev) {
  cv::Mat flat(64, 64, CV_8UC3, cv::Scalar(128, 128, 128)), d;
  cv::Mat out = run(flat, k, sev);
  out.convertTo(out, CV_32F);
  flat.convertTo(d, CV_32F);
  cv::Scalar m, s;
  const cv::Mat diff = out - d;
  cv::meanStdDev(diff.reshape(1), m, s);
  return s[0];
}

// high-frequency energy: mean absolute Laplacian (falls with blur)
double sharpness(const cv::Mat& img) {
  cv::Mat g, l;
  cv::cvtColor(img, g, cv::COLOR_BGR2GRAY);
  cv::Laplacian(g, l, CV_32F);
  return cv::mean(cv::abs(l))[0];
}

double mean_saturation(const cv::Mat& img) {
  cv::Mat hsv;
  cv::cvtColor(img, hsv, cv::COLOR_BGR2HSV);
  std::vector<cv::Mat> ch;
  cv::split(hsv, ch);
  return cv::mean(ch[1])[0];
}
}  // namespace

TEST(CorruptTest, EverySeverityOfEveryCorruptionChangesTheImageAndKeepsItsShape) {
  const cv::Mat img = picture();
  ASSERT_EQ(corruption_suite().size(), 15u);
  for (const auto& info : corruption_suite())
    for (int sev = 1; sev <= 5; ++sev) {
      const cv::Mat out = run(img, info.kind, sev);
      ASSERT_EQ(out.type(), CV_8UC3) << info.name;
      ASSERT_EQ(out.size(), img.size()) << info.name;
      EXPECT_GT(mean_abs_diff(out, img), 0.5) << info.name << ":" << sev;
    }
}

TEST(CorruptTest, DeterministicByTheGeneratorAndDifferentForAnother) {
  const cv::Mat img = picture();
  for (const auto& info : corruption_suite()) {
    const cv::Mat a = run(img, info.kind, 3, 7), b = run(img, info.kind, 3, 7);
    EXPECT_EQ(mean_abs_diff(a, b), 0.0) << info.name;
  }
  // the random ones differ with another seed
  for (CorruptionKind k : {CorruptionKind::gaussian_noise, CorruptionKind::shot_noise, CorruptionKind::impulse_noise,
                           CorruptionKind::fog, CorruptionKind::glare, CorruptionKind::motion_blur})
    EXPECT_GT(mean_abs_diff(run(img, k, 3, 7), run(img, k, 3, 8)), 0.0) << corruption_info(k).name;
  // the benchmark's generator depends on the seed, the corruption and the image index only
  const Corruption c{CorruptionKind::gaussian_noise, 2};
  std::mt19937 r1 = corruption_rng(5, c, 3), r2 = corruption_rng(5, c, 3), r3 = corruption_rng(5, c, 4);
  EXPECT_EQ(r1(), r2());
  EXPECT_NE(corruption_rng(5, c, 3)(), r3());
}

TEST(CorruptTest, NoiseGrowsWithSeverityAtTheDocumentedLevel) {
  double last = 0;
  for (int sev = 1; sev <= 5; ++sev) {
    const double s = noise_std(CorruptionKind::gaussian_noise, sev);
    EXPECT_GT(s, last) << sev;
    last = s;
  }
  // severity 1: sigma 0.08 of the range (20.4 grey levels) on mid-grey, where nothing clips
  EXPECT_NEAR(noise_std(CorruptionKind::gaussian_noise, 1), 0.08 * 255, 1.0);
  for (CorruptionKind k : {CorruptionKind::shot_noise, CorruptionKind::impulse_noise}) {
    last = 0;
    for (int sev = 1; sev <= 5; ++sev) {
      const double s = noise_std(k, sev);
      EXPECT_GT(s, last) << corruption_info(k).name << ":" << sev;
      last = s;
    }
  }
  // impulse noise sets values to 0 or 255: about 3% of them at severity 1
  cv::Mat flat(100, 100, CV_8UC3, cv::Scalar(128, 128, 128));
  const cv::Mat out = run(flat, CorruptionKind::impulse_noise, 1);
  const cv::Mat v = out.reshape(1);
  const double extreme = cv::countNonZero(v == 0) + cv::countNonZero(v == 255);
  EXPECT_NEAR(extreme / v.total(), 0.03, 0.006);
}

TEST(CorruptTest, BlursRemoveDetailMoreAtHigherSeverity) {
  const cv::Mat img = picture();
  for (CorruptionKind k : {CorruptionKind::gaussian_blur, CorruptionKind::defocus_blur, CorruptionKind::motion_blur}) {
    const double s1 = sharpness(run(img, k, 1)), s5 = sharpness(run(img, k, 5));
    EXPECT_LT(s1, 0.8 * sharpness(img)) << corruption_info(k).name;
    EXPECT_LT(s5, s1) << corruption_info(k).name;
  }
  // a blur keeps the mean brightness (no light lost)
  EXPECT_NEAR(cv::mean(run(img, CorruptionKind::gaussian_blur, 3))[0], cv::mean(img)[0], 2.0);
  // pixelate: blocks of equal pixels (25% of the size at severity 5: 4x4 blocks)
  const cv::Mat p = run(img, CorruptionKind::pixelate, 5);
  EXPECT_EQ(p.at<cv::Vec3b>(1, 1), p.at<cv::Vec3b>(2, 2));
}

TEST(CorruptTest, JpegIsLossyAndWorseAtLowerQuality) {
  const cv::Mat img = picture();
  const double e1 = mean_abs_diff(run(img, CorruptionKind::jpeg, 1), img);
  const double e5 = mean_abs_diff(run(img, CorruptionKind::jpeg, 5), img);
  EXPECT_GT(e1, 0.5);
  EXPECT_GT(e5, e1);
}

TEST(CorruptTest, LightAndColourCorruptionsMoveTheirQuantity) {
  const cv::Mat img = picture();
  const double mean0 = cv::mean(img.reshape(1))[0];
  // darker with lower exposure, and monotonically
  double last = mean0;
  for (int sev = 1; sev <= 5; ++sev) {
    const double m = cv::mean(run(img, CorruptionKind::low_light, sev).reshape(1))[0];
    EXPECT_LT(m, last) << sev;
    last = m;
  }
  // exposure x0.18 in linear light: mid-grey 128 (0.216 linear) -> about 0.039 linear = 56 in sRGB
  cv::Mat grey(8, 8, CV_8UC3, cv::Scalar(128, 128, 128));
  EXPECT_NEAR(run(grey, CorruptionKind::low_light, 3).at<cv::Vec3b>(0, 0)[0], 56, 2);
  EXPECT_GT(cv::mean(run(img, CorruptionKind::brightness, 3).reshape(1))[0], mean0 + 20);
  // fog and glare brighten and flatten: less contrast
  cv::Scalar m, s0, s;
  cv::meanStdDev(img.reshape(1), m, s0);
  for (CorruptionKind k : {CorruptionKind::contrast, CorruptionKind::fog}) {
    cv::meanStdDev(run(img, k, 3).reshape(1), m, s);
    EXPECT_LT(s[0], 0.8 * s0[0]) << corruption_info(k).name;
  }
  EXPECT_GT(cv::mean(run(img, CorruptionKind::glare, 5).reshape(1))[0], mean0 + 10);
  // saturation: severities 1-2 wash the colour out, 3-5 exaggerate it
  EXPECT_LT(mean_saturation(run(img, CorruptionKind::saturation, 2)), 0.5 * mean_saturation(img));
  EXPECT_GT(mean_saturation(run(img, CorruptionKind::saturation, 4)), 1.3 * mean_saturation(img));
  // colour cast on grey: blue and red pulled apart, green kept
  const cv::Vec3b c = run(grey, CorruptionKind::color_cast, 5).at<cv::Vec3b>(0, 0);
  EXPECT_GT(std::abs(int(c[0]) - int(c[2])), 60);
  EXPECT_NEAR(c[1], 128, 1);
}

TEST(CorruptTest, ParsesSpecsAndRejectsBadOnesByName) {
  auto v = parse_corruptions({"jpeg:3"});
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].kind, CorruptionKind::jpeg);
  EXPECT_EQ(v[0].severity, 3);
  EXPECT_EQ(v[0].name(), "jpeg:3");
  EXPECT_EQ(parse_corruptions({"fog"}).size(), 5u);
  EXPECT_EQ(parse_corruptions({"all"}).size(), 75u);
  EXPECT_EQ(parse_corruptions({"all:3"}).size(), 15u);
  EXPECT_EQ(parse_corruptions({"jpeg:3", "jpeg:3", "all:3"}).size(), 15u);  // kept once
  for (const std::string bad : {"jpeg:0", "jpeg:6", "jpeg:x", "jpeg:", "snow:2", ""}) {
    try {
      parse_corruptions({bad});
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(bad.empty() ? "corruption" : bad), std::string::npos) << msg;
    }
  }
  std::mt19937 rng(1);
  EXPECT_THROW(corrupt(picture(), {CorruptionKind::fog, 0}, rng), Error);
  EXPECT_THROW(corrupt(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)), {CorruptionKind::fog, 1}, rng), Error);
}

TEST(CorruptTest, TrainingAugmentationIsOffByDefaultAndDrawsFromTheSuiteWhenOn) {
  const cv::Mat img = picture();
  TrainTransformOptions o;
  o.size = img.size();
  o.flip = false;
  Sample s;
  s.image = img.clone();
  s.label = cv::Mat(img.size(), CV_32S, cv::Scalar(1));
  // off: the image as it was, and the generator as the transform without augmentation leaves it
  std::mt19937 a(3), b(3);
  const Sample plain = train_transform(s, o, a);
  EXPECT_EQ(mean_abs_diff(plain.image, img), 0.0);
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  coin(b);  // the flip's draw
  EXPECT_EQ(a(), b());
  // on: every image corrupted (probability 1), the label untouched, reproducible by the generator
  o.photometric.corrupt_prob = 1.0;
  o.photometric.corrupt_max_severity = 2;
  int changed = 0;
  for (uint32_t seed = 0; seed < 20; ++seed) {
    std::mt19937 r1(seed), r2(seed);
    const Sample x = train_transform(s, o, r1), y = train_transform(s, o, r2);
    EXPECT_EQ(mean_abs_diff(x.image, y.image), 0.0);
    EXPECT_EQ(cv::countNonZero(x.label != 1), 0);
    changed += mean_abs_diff(x.image, img) > 0.5;
  }
  EXPECT_EQ(changed, 20);
  // colour jitter alone changes brightness/contrast/saturation; only the kinds named are drawn
  PhotometricAugmentation p;
  p.color_jitter = 0.4;
  cv::Mat j = img.clone();
  std::mt19937 r(1);
  photometric_augment(j, p, r);
  EXPECT_GT(mean_abs_diff(j, img), 1.0);
  p = {};
  p.corrupt_prob = 1;
  p.corrupt_max_severity = 5;
  p.corrupt_kinds = {CorruptionKind::low_light};
  for (int i = 0; i < 5; ++i) {
    cv::Mat d = img.clone();
    photometric_augment(d, p, r);
    EXPECT_LT(cv::mean(d.reshape(1))[0], cv::mean(img.reshape(1))[0]);
  }
  // AUG.CONDITION: after the corruption, the input conditioning the assistance pipeline applies
  // (salt and pepper undone), drawing nothing more from the generator
  p = {};
  p.corrupt_prob = 1;
  p.corrupt_max_severity = 3;
  p.corrupt_kinds = {CorruptionKind::impulse_noise};
  std::mt19937 g1(4), g2(4);
  cv::Mat raw = img.clone(), cond = img.clone();
  photometric_augment(raw, p, g1);
  p.condition = true;
  EXPECT_TRUE(p.enabled());
  photometric_augment(cond, p, g2);
  EXPECT_EQ(g1(), g2());
  EXPECT_EQ(mean_abs_diff(cond, condition_image(raw)), 0.0);
  EXPECT_LT(mean_abs_diff(cond, img), mean_abs_diff(raw, img) / 3);
}

TEST(CorruptTest, AugConditionIsAConfigKey) {
  Config c;
  apply_config_text(c, "AUG:\n  CONDITION: True\n  CORRUPT_PROB: 0.5\n", "t.yaml");
  EXPECT_TRUE(c.aug.condition);
  EXPECT_TRUE(train_transform_options(c).photometric.condition);
  Config d;
  apply_config_text(d, "AUG:\n  CORRUPT_PROB: 0.5\n", "t.yaml");
  EXPECT_FALSE(d.aug.condition);
  EXPECT_FALSE(train_transform_options(d).photometric.condition);
  Config e;
  EXPECT_THROW(apply_config_text(e, "AUG:\n  CONDITION: maybe\n", "t.yaml"), Error);
}
