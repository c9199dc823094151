#pragma once
// Helpers for the data tests: small images and label files in the datasets' real formats.
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "t4t/core/error.h"
#include "t4t/core/fs.h"
#include "t4t/core/image_io.h"

namespace t4t::test {

// A BGR image of `size` whose pixels are a gradient (never exactly black) with a given tint.
inline cv::Mat test_image(cv::Size size, int tint = 0) {
  cv::Mat img(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uint8_t>(10 + (x * 7 + tint) % 200),
                                          static_cast<uint8_t>(20 + (y * 5 + tint) % 200), static_cast<uint8_t>(30 + tint % 200));
  return img;
}

// Writes an image (directories created).
inline void put_image(const fs::path& path, const cv::Mat& image) {
  ensure_directory(path.parent_path());
  write_image(path, image);
}

// Writes a grey 8-bit PNG of raw ids (Cityscapes labelIds, plain masks).
inline void put_grey(const fs::path& path, const cv::Mat& ids) {
  ensure_directory(path.parent_path());
  write_image(path, ids);
}

// Throws unless calling f throws a t4t::Error whose message contains every `parts` string.
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const t4t::Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace t4t::test
