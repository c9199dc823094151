#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include "t4t/core/error.h"
#include "t4t/eval/metrics.h"

using ::testing::HasSubstr;

namespace t4t {
namespace {

cv::Mat row(const std::vector<int>& v) {
  cv::Mat m(1, static_cast<int>(v.size()), CV_32SC1);
  for (size_t i = 0; i < v.size(); ++i) m.at<int32_t>(0, static_cast<int>(i)) = v[i];
  return m;
}

// label: 0 0 0 1 1 - - 1 ; prediction: 0 0 1 1 0 2 1 1  (- = ignore, class 2 never labelled)
//   confusion (row = label): [[2, 1, 0], [1, 2, 0], [0, 0, 0]]
//   inter [2, 2, 0], union [4, 4, 0] -> IoU [0.5, 0.5, 0], mIoU 1/3, pixel accuracy 4/6
TEST(MetricsTest, HandComputedMatrixWithIgnoreAndEmptyClass) {
  ConfusionMatrix m(3);
  m.add(row({0, 0, 1, 1, 0, 2, 1, 1}), row({0, 0, 0, 1, 1, -1, -1, 1}));
  EXPECT_EQ(m.count(0, 0), 2);
  EXPECT_EQ(m.count(0, 1), 1);
  EXPECT_EQ(m.count(1, 0), 1);
  EXPECT_EQ(m.count(1, 1), 2);
  EXPECT_EQ(m.count(2, 2), 0);
  EXPECT_EQ(m.labelled_pixels(), 6);
  EXPECT_EQ(m.intersection(), (std::vector<int64_t>{2, 2, 0}));
  EXPECT_EQ(m.union_counts(), (std::vector<int64_t>{4, 4, 0}));
  const auto iou = m.iou();
  EXPECT_DOUBLE_EQ(iou[0], 0.5);
  EXPECT_DOUBLE_EQ(iou[1], 0.5);
  EXPECT_DOUBLE_EQ(iou[2], 0.0);
  EXPECT_DOUBLE_EQ(m.mean_iou(), 1.0 / 3);  // the empty class counts as 0
  EXPECT_DOUBLE_EQ(m.pixel_accuracy(), 4.0 / 6);
  EXPECT_DOUBLE_EQ(m.class_accuracy()[0], 2.0 / 3);
}

// A class predicted but never labelled has union > 0 and IoU 0; 8-bit labels use 255 as ignore.
TEST(MetricsTest, FalsePositivesOfAnAbsentClassAndByteLabels) {
  ConfusionMatrix m(3);
  cv::Mat label(2, 2, CV_8UC1), pred(2, 2, CV_8UC1);
  label.at<uint8_t>(0, 0) = 0, pred.at<uint8_t>(0, 0) = 2;
  label.at<uint8_t>(0, 1) = 0, pred.at<uint8_t>(0, 1) = 0;
  label.at<uint8_t>(1, 0) = 255, pred.at<uint8_t>(1, 0) = 1;
  label.at<uint8_t>(1, 1) = 1, pred.at<uint8_t>(1, 1) = 1;
  m.add(pred, label);
  EXPECT_EQ(m.labelled_pixels(), 3);
  EXPECT_EQ(m.union_counts(), (std::vector<int64_t>{2, 1, 1}));
  EXPECT_DOUBLE_EQ(m.iou()[0], 0.5);
  EXPECT_DOUBLE_EQ(m.iou()[1], 1.0);
  EXPECT_DOUBLE_EQ(m.iou()[2], 0.0);
  EXPECT_DOUBLE_EQ(m.mean_iou(), 0.5);
  EXPECT_DOUBLE_EQ(m.pixel_accuracy(), 2.0 / 3);
}

TEST(MetricsTest, MergingAddsCountsLikeOneMatrix) {
  const std::vector<int64_t> p1 = {0, 1, 1, 0}, l1 = {0, 1, 0, -1}, p2 = {1, 1, 0}, l2 = {1, 0, 0};
  ConfusionMatrix a(2), b(2), all(2);
  a.add(p1.data(), l1.data(), p1.size());
  b.add(p2.data(), l2.data(), p2.size());
  all.add(p1.data(), l1.data(), p1.size());
  all.add(p2.data(), l2.data(), p2.size());
  a.merge(b);
  EXPECT_EQ(a.counts(), all.counts());
  EXPECT_EQ(a.labelled_pixels(), 6);
  EXPECT_DOUBLE_EQ(a.mean_iou(), all.mean_iou());
  ConfusionMatrix other(3);
  EXPECT_THROW(a.merge(other), Error);
  a.reset();
  EXPECT_EQ(a.labelled_pixels(), 0);
  EXPECT_DOUBLE_EQ(a.pixel_accuracy(), 0.0);
}

TEST(MetricsTest, OutOfRangeIdsAreErrors) {
  ConfusionMatrix m(2);
  EXPECT_THAT([&] {
    try {
      m.add(row({0, 5}), row({0, 1}), "frame_7.png");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  }(), HasSubstr("frame_7.png"));
  EXPECT_THROW(m.add(row({0, 1}), row({0, 2})), Error);
  EXPECT_THROW(m.add(row({0, 1, 1}), row({0, 1})), Error);  // size mismatch
}

TEST(MetricsTest, TableAndJson) {
  ConfusionMatrix m(3);
  m.add(row({0, 0, 1, 1, 0, 2, 1, 1}), row({0, 0, 0, 1, 1, -1, -1, 1}));
  const std::vector<std::string> names = {"road", "sidewalk", "building"};
  const std::string table = results_table_markdown(m, names, "cityscapes val");
  EXPECT_THAT(table, HasSubstr("| road | 50.00 |"));
  EXPECT_THAT(table, HasSubstr("| building | 0.00 |"));
  EXPECT_THAT(table, HasSubstr("**33.33**"));
  EXPECT_THAT(table, HasSubstr("66.67"));
  const auto j = results_json(m, names, {{"dataset", "cityscapes"}, {"protocol", "resized 512x512"}});
  EXPECT_EQ(j["dataset"], "cityscapes");
  EXPECT_NEAR(j["mIoU"].get<double>(), 1.0 / 3, 1e-12);
  EXPECT_EQ(j["classes"][1]["name"], "sidewalk");
  EXPECT_EQ(j["classes"][1]["union"], 4);
  EXPECT_EQ(j["labelled_pixels"], 6);
  const ConfusionMatrix back = confusion_matrix_from_json(nlohmann::json::parse(j.dump()));
  EXPECT_EQ(back.counts(), m.counts());
}

}  // namespace
}  // namespace t4t
