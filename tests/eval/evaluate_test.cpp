#include <gtest/gtest.h>

#include "../data/data_test_util.h"
#include "t4t/core/image_io.h"
#include "t4t/eval/evaluate.h"
#include "test_util.h"

namespace t4t {
namespace {

// A folder dataset of 16x12 images whose left half is class 0 and right half class 1 (one 255 pixel).
std::shared_ptr<const SegmentationDataset> halves(const fs::path& root, int n) {
  for (int i = 0; i < n; ++i) {
    const std::string name = "im" + std::to_string(i);
    test::put_image(root / "images" / (name + ".png"), test::test_image({16, 12}, i));
    cv::Mat m(12, 16, CV_8UC1, cv::Scalar(0));
    m(cv::Rect(8, 0, 8, 12)).setTo(1);
    m.at<uint8_t>(0, 0) = 255;
    test::put_grey(root / "masks" / (name + ".png"), m);
  }
  DatasetOptions opt;
  opt.num_classes = 2;
  return make_dataset("folder", root, opt);
}

// Predicts "left half 0, right half 1" at whatever size is asked.
std::vector<cv::Mat> perfect(const Batch& b, const std::vector<cv::Size>& sizes) {
  std::vector<cv::Mat> out;
  for (const auto& s : sizes) {
    cv::Mat m(s, CV_32SC1, cv::Scalar(0));
    m(cv::Rect(s.width / 2, 0, s.width - s.width / 2, s.height)).setTo(1);
    out.push_back(m);
  }
  return out;
}

TEST(EvaluateTest, BothProtocolsScoreAPerfectPredictor) {
  TempDir tmp;
  auto ds = halves(tmp.path() / "data", 3);
  EvalOptions opt;
  opt.size = {8, 6};
  opt.progress = false;
  opt.save_predictions_dir = tmp.path() / "pred";
  std::vector<cv::Size> asked;
  const ConfusionMatrix ref = evaluate(ds, [&](const Batch& b, const std::vector<cv::Size>& s) {
    EXPECT_EQ(b.width, 8);  // the model always sees the evaluation size
    asked.insert(asked.end(), s.begin(), s.end());
    return perfect(b, s);
  }, opt);
  EXPECT_DOUBLE_EQ(ref.mean_iou(), 1.0);
  EXPECT_EQ(ref.labelled_pixels(), 3 * (8 * 6 - 1));
  EXPECT_EQ(asked.front(), cv::Size(8, 6));
  const cv::Mat saved = read_label_png(tmp.path() / "pred" / "im1.png");
  EXPECT_EQ(saved.at<uint8_t>(0, 7), 1);
  opt.original_resolution = true;
  opt.batch_size = 2;
  const ConfusionMatrix orig = evaluate(ds, perfect, opt);
  EXPECT_EQ(orig.labelled_pixels(), 3 * (16 * 12 - 1));
  EXPECT_DOUBLE_EQ(orig.mean_iou(), 1.0);
  EXPECT_NE(protocol_name(opt).find("original"), std::string::npos);
  // two ranks together score every pixel once
  opt.world_size = 2;
  ConfusionMatrix merged(2);
  for (int r = 0; r < 2; ++r) {
    opt.rank = r;
    merged.merge(evaluate(ds, perfect, opt));
  }
  EXPECT_EQ(merged.counts(), orig.counts());
}

}  // namespace
}  // namespace t4t
