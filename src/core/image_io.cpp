#include "t4t/core/image_io.h"

#include <opencv2/imgcodecs.hpp>

#include "t4t/core/error.h"

namespace t4t {

cv::Mat read_image(const fs::path& path, int flags) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error("image not found: '" + path.string() + "'");
  cv::Mat image;
  try {
    image = cv::imread(path.string(), flags);
  } catch (const cv::Exception& e) {
    throw Error("cannot decode image '" + path.string() + "': " + e.what());
  }
  if (image.empty()) throw Error("cannot decode image '" + path.string() + "' (corrupt or not an image)");
  return image;
}

void write_image(const fs::path& path, const cv::Mat& image) {
  write_atomically(path, [&](const fs::path& tmp) {
    // OpenCV picks the encoder by extension: keep it on the temporary name
    fs::path tmp_ext = tmp;
    tmp_ext += path.extension();
    bool ok = false;
    try {
      ok = cv::imwrite(tmp_ext.string(), image);
    } catch (const cv::Exception& e) {
      throw Error("cannot write image '" + path.string() + "': " + e.what());
    }
    if (!ok) throw Error("cannot write image '" + path.string() + "'");
    fs::rename(tmp_ext, tmp);
  });
}

}  // namespace t4t
