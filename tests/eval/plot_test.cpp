#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "t4t/core/error.h"
#include "t4t/eval/plot.h"
#include "test_util.h"

namespace t4t {
namespace {

TEST(PlotTest, WritesAPngWithTwoPanels) {
  TempDir tmp;
  std::vector<double> it, loss, ep, miou;
  for (int i = 0; i < 200; ++i) it.push_back(i), loss.push_back(2.0 * std::exp(-i / 50.0) + 0.1);
  for (int e = 1; e <= 5; ++e) ep.push_back(e), miou.push_back(0.2 + 0.1 * e);
  const fs::path png = tmp.path() / "run" / "curves.png";
  write_training_plot(png, it, loss, ep, miou);
  const cv::Mat img = cv::imread(png.string());
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 900);
  EXPECT_EQ(img.rows, 720);
  // both halves have drawn (non-white) pixels, and the series colours are there
  cv::Mat grey;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(grey(cv::Rect(0, 0, 900, 360)) < 250), 500);
  EXPECT_GT(cv::countNonZero(grey(cv::Rect(0, 360, 900, 360)) < 250), 500);
  cv::Mat blue;
  cv::inRange(img, cv::Scalar(170, 110, 20), cv::Scalar(190, 130, 45), blue);
  EXPECT_GT(cv::countNonZero(blue), 50);
}

TEST(PlotTest, GenericSeriesAndErrors) {
  TempDir tmp;
  write_training_plot(tmp.path() / "p.png", {{"head 1 mIoU", {1, 2, 3}, {0.1, 0.2, NAN}, 0}, {"head 2 mIoU", {1}, {0.3}, 0}},
                      {{"mIoU", "epoch", ""}});
  EXPECT_TRUE(fs::exists(tmp.path() / "p.png"));
  write_training_plot(tmp.path() / "empty.png", {});
  EXPECT_TRUE(fs::exists(tmp.path() / "empty.png"));
  EXPECT_THROW(write_training_plot(tmp.path() / "bad.png", {{"x", {1, 2}, {1}, 0}}), Error);
}

}  // namespace
}  // namespace t4t
