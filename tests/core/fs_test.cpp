#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "t4t/core/error.h"
#include "t4t/core/fs.h"
#include "t4t/core/image_io.h"
#include "test_util.h"

using namespace t4t;

TEST(Fs, WriteAtomicallyLeavesOldFileWhenWriterThrows) {
  TempDir dir;
  const fs::path p = dir.path() / "a.txt";
  write_file_atomically(p, "old");
  EXPECT_THROW(write_atomically(p, [](const fs::path&) { throw Error("boom"); }), Error);
  EXPECT_EQ(read_file(p), "old");
  int n = 0;
  for (auto& e : fs::directory_iterator(dir.path())) { (void)e; ++n; }
  EXPECT_EQ(n, 1) << "the temporary file must be removed";
}

TEST(Fs, ReadMissingFileNamesIt) {
  try {
    read_file("/nonexistent/x.bin");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.bin"), std::string::npos);
  }
}

TEST(ImageIo, PalettePngRoundTripKeepsIds) {
  TempDir dir;
  cv::Mat ids(7, 9, CV_8UC1);
  for (int y = 0; y < ids.rows; ++y)
    for (int x = 0; x < ids.cols; ++x) ids.at<uint8_t>(y, x) = static_cast<uint8_t>((x + y * 3) % 13);
  ids.at<uint8_t>(0, 0) = 255;
  write_palette_png(dir.path() / "m.png", ids, {{0, 0, 0}, {255, 0, 0}});
  cv::Mat back = read_label_png(dir.path() / "m.png");
  ASSERT_EQ(back.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(back != ids), 0);
  // OpenCV sees the palette colours
  cv::Mat colour = cv::imread((dir.path() / "m.png").string(), cv::IMREAD_COLOR);
  EXPECT_EQ(colour.at<cv::Vec3b>(0, 1), cv::Vec3b(0, 0, 255));  // id 1 -> red, BGR order
}

TEST(ImageIo, CorruptImagesGiveClearErrors) {
  TempDir dir;
  write_file_atomically(dir.path() / "bad.png", "\x89PNG\r\n\x1a\n garbage");
  EXPECT_THROW(read_label_png(dir.path() / "bad.png"), Error);
  EXPECT_THROW(read_image(dir.path() / "bad.png"), Error);
  write_file_atomically(dir.path() / "text.png", "hello");
  EXPECT_THROW(read_label_png(dir.path() / "text.png"), Error);
  cv::Mat colour(4, 4, CV_8UC3, cv::Scalar(1, 2, 3));
  write_image(dir.path() / "c.png", colour);
  EXPECT_THROW(read_label_png(dir.path() / "c.png"), Error);
}
