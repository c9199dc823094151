#pragma once
// The class sets of the paper's datasets: names and colour palettes, addressed by name
// ("trans10k", "stanford2d3d", "cityscapes").
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace t4t {

struct ClassSet {
  std::string name;                      // "trans10k", "stanford2d3d", "cityscapes"
  std::vector<std::string> class_names;  // index = class id
  std::vector<cv::Vec3b> palette_rgb;    // index = class id
  int num_classes() const { return static_cast<int>(class_names.size()); }
};

// Throws t4t::Error listing the known names when `name` is unknown.
const ClassSet& class_set(const std::string& name);
// The class set whose size is `num_classes` (12 -> trans10k, 13 -> stanford2d3d, 19 -> cityscapes),
// or a generic set "classesN" with generated colours.
ClassSet class_set_for(int num_classes);

constexpr int kIgnoreId = -1;        // in memory
constexpr int kIgnoreByte = 255;     // in 8-bit label files

}  // namespace t4t
