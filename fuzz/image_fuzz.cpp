// libFuzzer target: the image readers (src/core/image_io.cpp, src/core/png_palette.cpp) on any
// bytes: colour, grey and unchanged reads through OpenCV, and the label reader (palette indices or
// grey values through libpng). Each read ends in an image or a t4t::Error.
#include <opencv2/imgcodecs.hpp>

#include "fuzz_util.h"
#include "t4t/core/error.h"
#include "t4t/core/image_io.h"

using namespace t4t;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  setenv("OPENCV_IO_MAX_IMAGE_PIXELS", "4194304", 1);  // 4 Mpixel: a header claiming more is refused
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  // the first byte picks the file name's extension (OpenCV decodes by content, libpng by signature)
  const char* ext[] = {".png", ".jpg", ".bmp", ".ppm"};
  const auto path = fuzz::fresh_dir() / (std::string("image") + ext[data[0] % 4]);
  fuzz::put(path, std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
  for (int flags : {cv::IMREAD_COLOR, cv::IMREAD_GRAYSCALE, cv::IMREAD_UNCHANGED}) {
    try {
      const cv::Mat m = read_image(path, flags);
      if (m.empty()) fuzz::bug("read_image gave an empty image");
    } catch (const Error&) {
    }
  }
  try {
    const cv::Mat ids = read_label_png(path);
    if (ids.empty() || ids.channels() != 1 || (ids.depth() != CV_8U && ids.depth() != CV_16U))
      fuzz::bug("read_label_png gave something other than one 8/16-bit channel");
  } catch (const Error&) {
  }
  return 0;
}
