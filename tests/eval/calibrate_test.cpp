#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <random>

#include "t4t/core/error.h"
#include "t4t/eval/calibrate.h"

using ::testing::HasSubstr;

namespace t4t {
namespace {

// One "image" of n pixels: labels drawn with the given class frequencies, logits = gap * one-hot(label)
// + Gaussian noise, then `shift` added to each class's logits (a head that under-predicts a class).
LogitSamples noisy_samples(const std::vector<double>& frequencies, const std::vector<double>& shift, int n,
                           double gap, double noise, uint32_t seed) {
  const int C = static_cast<int>(frequencies.size());
  std::mt19937 rng(seed);
  std::discrete_distribution<int> pick(frequencies.begin(), frequencies.end());
  std::normal_distribution<float> gauss(0.0f, static_cast<float>(noise));
  std::vector<int64_t> labels(n);
  std::vector<float> planar(static_cast<size_t>(C) * n);
  for (int p = 0; p < n; ++p) {
    labels[p] = pick(rng);
    for (int c = 0; c < C; ++c)
      planar[static_cast<size_t>(c) * n + p] = (c == labels[p] ? gap : 0.0f) + gauss(rng) + static_cast<float>(shift[c]);
  }
  LogitSamples s(C);
  s.add_image(planar.data(), labels.data(), n);
  return s;
}

TEST(Calibrate, SamplesKeepLabelledPixelsPixelMajorWithStride) {
  // 2 classes, 6 pixels, planar: class 0 = 0..5, class 1 = 10..15; pixel 2 unlabelled
  const std::vector<float> planar{0, 1, 2, 3, 4, 5, 10, 11, 12, 13, 14, 15};
  const std::vector<int64_t> labels{0, 1, -1, 1, 0, 1};
  LogitSamples all(2);
  all.add_image(planar.data(), labels.data(), 6);
  ASSERT_EQ(all.size(), 5);
  EXPECT_EQ(all.logits(2)[0], 3.0f);
  EXPECT_EQ(all.logits(2)[1], 13.0f);
  EXPECT_EQ(all.label(2), 1);
  LogitSamples every_other(2);
  every_other.add_image(planar.data(), labels.data(), 6, 2);  // pixels 0, 2 (ignored), 4
  ASSERT_EQ(every_other.size(), 2);
  EXPECT_EQ(every_other.logits(1)[0], 4.0f);
  EXPECT_EQ(every_other.label(1), 0);
  // argmax with offsets: class 1 wins everywhere at 0, class 0 with offset -20 on class 1
  EXPECT_EQ(all.confusion({0, 0}).count(0, 1), 2);
  EXPECT_EQ(all.confusion({0, -20}).count(1, 0), 3);
}

TEST(Calibrate, FindsTheOffsetOfAnUnderPredictedClass) {
  // class 2 is rare and its logits are 2 lower: the search gives it back most of that
  const LogitSamples s = noisy_samples({0.7, 0.2, 0.1}, {0, 0, -2.0}, 60000, 3.0, 1.0, 7);
  const OffsetSearchResult r = search_class_offsets(s);
  ASSERT_EQ(r.offsets.size(), 3u);
  EXPECT_EQ(r.offsets[0], 0.0);
  EXPECT_GT(r.offsets[2], 1.2);
  EXPECT_LT(r.offsets[2], 2.8);
  EXPECT_LT(std::abs(r.offsets[1]), 0.6);
  EXPECT_GT(r.miou_after, r.miou_before + 0.05);
  // the reported matrices are the argmax's with and without the offsets
  EXPECT_EQ(r.before.counts(), s.confusion({0, 0, 0}).counts());
  EXPECT_EQ(r.after.counts(), s.confusion(r.offsets).counts());
  EXPECT_DOUBLE_EQ(r.miou_after, r.after.mean_iou());
}

TEST(Calibrate, ResultIsALocalOptimumOfTheExactArgmax) {
  // The histogram scores every candidate; check it against the plain argmax: no single class moved
  // by a grid step (or two) scores better than the result.
  const LogitSamples s = noisy_samples({0.5, 0.25, 0.15, 0.07, 0.03}, {0.5, -1.0, 0.3, -1.5, -0.7}, 30000, 2.5, 1.2, 11);
  OffsetSearchOptions o;
  o.step = 0.1;
  o.max_offset = 3.0;
  const OffsetSearchResult r = search_class_offsets(s, o);
  EXPECT_GE(r.miou_after, r.miou_before);
  EXPECT_GE(r.rounds, 1);
  for (int c = 1; c < 5; ++c)
    for (double d : {-0.2, -0.1, 0.1, 0.2}) {
      std::vector<double> moved = r.offsets;
      moved[c] += d;
      if (std::abs(moved[c]) > o.max_offset + 1e-9) continue;
      EXPECT_LE(s.confusion(moved).mean_iou(), r.miou_after + 1e-12) << "class " << c << " moved by " << d;
    }
}

TEST(Calibrate, WellCalibratedBalancedClassesStayNearZero) {
  const LogitSamples s = noisy_samples({1, 1, 1}, {0, 0, 0}, 60000, 2.0, 1.0, 3);
  const OffsetSearchResult r = search_class_offsets(s);
  for (double v : r.offsets) EXPECT_LT(std::abs(v), 0.3);
  EXPECT_GE(r.miou_after, r.miou_before);
  EXPECT_LT(r.miou_after - r.miou_before, 0.01);
}

TEST(Calibrate, BadInputIsAClearError) {
  LogitSamples s(3);
  const std::vector<float> planar(6, 0.0f);
  const std::vector<int64_t> bad{0, 3};
  try {
    s.add_image(planar.data(), bad.data(), 2);
    FAIL() << "a label outside the classes was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("label 3 is outside 0..2"));
  }
  EXPECT_THROW(search_class_offsets(LogitSamples(3)), Error);  // nothing labelled
  const std::vector<int64_t> ok{0, 1};
  s.add_image(planar.data(), ok.data(), 2);
  OffsetSearchOptions o;
  o.step = 0;
  EXPECT_THROW(search_class_offsets(s, o), Error);
  EXPECT_THROW(s.confusion({0, 0}), Error);  // one offset per class
  EXPECT_THROW(s.add_image(planar.data(), ok.data(), 2, 0), Error);
}

}  // namespace
}  // namespace t4t
