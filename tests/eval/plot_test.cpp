#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "t4t/core/error.h"
#include "t4t/eval/metrics.h"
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

// Pixels of `img` within `tol` of a BGR colour.
int count_colour(const cv::Mat& img, cv::Scalar bgr, int tol = 6) {
  cv::Mat hit;
  cv::inRange(img, bgr - cv::Scalar::all(tol), bgr + cv::Scalar::all(tol), hit);
  return cv::countNonZero(hit);
}

TEST(PlotTest, ConfusionMatrixHeatMapShadesEachRowsShares) {
  TempDir tmp;
  // class 0: 3 of 4 pixels right, 1 taken for class 1; class 1: all right; class 2: absent
  ConfusionMatrix m(3);
  const std::vector<int64_t> label{0, 0, 0, 0, 1, 1}, pred{0, 0, 0, 1, 1, 1};
  m.add(pred.data(), label.data(), label.size());
  const fs::path png = tmp.path() / "out" / "confusion.png";
  write_confusion_plot(png, m, {"background", "glass", "cup"}, "test: mIoU 50%");
  const cv::Mat img = cv::imread(png.string());
  ASSERT_FALSE(img.empty());
  // white (0%) to dark blue (100%) on a square-root scale: 100%, 75% and 25% each fill one cell
  // (less its printed number), the other six cells (0% or an absent class) stay white
  const auto shade = [](double share) {
    const double t = std::sqrt(share);
    return cv::Scalar(255 - t * 135, 255 - t * 215, 255 - t * 245);
  };
  for (double share : {1.0, 0.75, 0.25}) {
    const int n = count_colour(img, shade(share));
    EXPECT_GT(n, 1200) << "share " << share;
    EXPECT_LT(n, 44 * 44 + 1) << "share " << share;
  }
  cv::Mat bgr[3];
  cv::split(img, bgr);
  cv::Mat bluish = (bgr[0] > bgr[2] + 40);
  EXPECT_LT(cv::countNonZero(bluish), 3 * 44 * 44 + 1);  // no fourth shaded cell
  // the matrix's own size decides the image's, class names decide the margins
  ConfusionMatrix big(13);
  std::vector<int64_t> l13, p13;
  for (int i = 0; i < 13; ++i) l13.push_back(i), p13.push_back((i + 1) % 13);
  big.add(p13.data(), l13.data(), l13.size());
  write_confusion_plot(tmp.path() / "big.png", big, {});
  const cv::Mat img13 = cv::imread((tmp.path() / "big.png").string());
  ASSERT_FALSE(img13.empty());
  EXPECT_GT(img13.cols, img.cols);
  EXPECT_GT(img13.rows, img.rows);
  EXPECT_GT(count_colour(img13, shade(1.0)), 13 * 1200);  // every row all off the diagonal
  // a long title widens the image rather than being cut off
  write_confusion_plot(tmp.path() / "titled.png", m, {"background", "glass", "cup"}, std::string(120, 'x'));
  EXPECT_GT(cv::imread((tmp.path() / "titled.png").string()).cols, 120 * 8);  // a glyph is about 9 px wide
  // names that do not fit the matrix, or an unwritable path: clear errors, nothing written
  EXPECT_THROW(write_confusion_plot(tmp.path() / "bad.png", m, {"a", "b"}), Error);
  EXPECT_FALSE(fs::exists(tmp.path() / "bad.png"));
  write_file_atomically(tmp.path() / "file", "x");
  EXPECT_THROW(write_confusion_plot(tmp.path() / "file" / "c.png", m, {}), Error);
}

}  // namespace
}  // namespace t4t
