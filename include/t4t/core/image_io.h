#pragma once
// Image reading and writing with clear errors and atomic writes.
#include <opencv2/core.hpp>

#include "t4t/core/fs.h"

namespace t4t {

// cv::imread with a t4t::Error naming the file when it is missing or not a decodable image.
cv::Mat read_image(const fs::path& path, int flags = 1 /* cv::IMREAD_COLOR */);

// cv::imwrite to a temporary file, then rename; throws t4t::Error naming the file on failure.
void write_image(const fs::path& path, const cv::Mat& image);

// Writes a class-id map (CV_8U) as an 8-bit palette PNG (colour type 3), so that tools show the
// colours while the pixel values stay the class ids (as Trans10K-v2's masks are stored).
void write_palette_png(const fs::path& path, const cv::Mat& ids, const std::vector<cv::Vec3b>& rgb_palette);

}  // namespace t4t

namespace t4t {
// Reads a label PNG as raw pixel values (CV_8U or CV_16U, one channel): a palette PNG gives its
// palette indices (OpenCV would expand them to colours), a grey PNG its grey values. Throws
// t4t::Error naming the file when it is missing, corrupt or a colour image.
cv::Mat read_label_png(const fs::path& path);
}  // namespace t4t
