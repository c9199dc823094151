#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <fstream>

#include "data_test_util.h"
#include "t4t/data/scan.h"
#include "test_util.h"

namespace t4t {
namespace {

TEST(ScanTest, CountsClassPixelsAndCollectsEveryBadFile) {
  TempDir tmp;
  for (int i = 0; i < 4; ++i) {
    const std::string n = "f" + std::to_string(i);
    test::put_image(tmp.path() / "images" / (n + ".png"), test::test_image({4, 3}, i));
    cv::Mat m(3, 4, CV_8UC1, cv::Scalar(i % 2));
    m.at<uint8_t>(0, 0) = 255;
    test::put_grey(tmp.path() / "masks" / (n + ".png"), m);
  }
  DatasetOptions opt;
  opt.num_classes = 3;
  std::shared_ptr<const SegmentationDataset> ds = make_dataset("folder", tmp.path(), opt);
  DatasetStats s = scan_dataset(ds, 2, false);
  EXPECT_EQ(s.samples, 4);
  EXPECT_EQ(s.class_pixels, (std::vector<int64_t>{22, 22, 0}));
  EXPECT_EQ(s.ignored_pixels, 4);
  EXPECT_EQ(s.max_size, cv::Size(4, 3));
  EXPECT_TRUE(s.errors.empty());
  std::ofstream(tmp.path() / "images" / "f1.png") << "broken";
  test::put_grey(tmp.path() / "masks" / "f3.png", cv::Mat(3, 4, CV_8UC1, cv::Scalar(7)));
  s = scan_dataset(ds, 2, false);
  EXPECT_EQ(s.samples, 2);
  ASSERT_EQ(s.errors.size(), 2u);
  EXPECT_THAT(s.errors[0], ::testing::HasSubstr("f1.png"));
  EXPECT_THAT(s.errors[1], ::testing::HasSubstr("f3.png"));
}

}  // namespace
}  // namespace t4t
