// libFuzzer target: Stanford2D3D's JSON maps (semantic_labels.json, name2label.json;
// src/data/label_maps.cpp) and the decoding of a semantic PNG with them. The input is the two
// files, then bytes that become a small semantic image (instance index G*256 + B, R != 0 unknown).
// Reading ends in a map or a t4t::Error; decoding in class ids (-1..12) or a t4t::Error.
#include <opencv2/core.hpp>

#include "fuzz_util.h"
#include "t4t/core/error.h"
#include "t4t/data/label_maps.h"

using namespace t4t;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto parts = fuzz::split_parts(std::string(reinterpret_cast<const char*>(data), size), 3);
  const auto dir = fuzz::fresh_dir();
  fuzz::put(dir / "semantic_labels.json", parts[0]);
  if (parts.size() > 1) fuzz::put(dir / "name2label.json", parts[1]);
  try {
    StanfordLabelMap map(dir);
    for (int i = -1; i <= map.num_indices() + 1 && i < 1000; ++i) {
      try {
        const int c = map.class_of_index(i);
        if (c < -1 || c > 254) fuzz::bug("class id " + std::to_string(c));
        (void)map.name_of_index(i);
      } catch (const Error&) {
      }
    }
    if (parts.size() > 2 && parts[2].size() >= 3) {
      const std::string& px = parts[2];
      const int n = static_cast<int>(std::min<size_t>(px.size() / 3, 256));
      cv::Mat semantic(1, n, CV_8UC3), image(1, n, CV_8UC3, cv::Scalar(7, 7, 7));
      std::memcpy(semantic.data, px.data(), static_cast<size_t>(n) * 3);
      if (n > 1) image.at<cv::Vec3b>(0, 1) = cv::Vec3b(0, 0, 0);
      try {
        const cv::Mat ids = map.decode(semantic, image, dir / "x_semantic.png");
        if (ids.size() != semantic.size()) fuzz::bug("decode changed the size");
      } catch (const Error&) {
      }
    }
  } catch (const Error&) {
  }
  return 0;
}
