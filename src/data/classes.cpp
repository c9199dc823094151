#include "t4t/data/classes.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "t4t/core/error.h"

namespace t4t {

namespace {
ClassSet make_trans10k() {
  return {"trans10k",
          {"background", "shelf", "jar or tank", "freezer", "window", "glass door", "eyeglass", "cup",
           "glass wall", "glass bowl", "water bottle", "storage box"},
          {{0, 0, 0}, {255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 0}, {255, 0, 255}, {0, 255, 255},
           {255, 128, 0}, {128, 0, 255}, {0, 128, 255}, {128, 255, 0}, {255, 0, 128}}};
}
ClassSet make_stanford() {
  return {"stanford2d3d",
          {"beam", "board", "bookcase", "ceiling", "chair", "clutter", "column", "door", "floor", "sofa",
           "table", "wall", "window"},
          {{241, 255, 82}, {102, 168, 226}, {0, 255, 0}, {113, 143, 65}, {89, 173, 163}, {254, 158, 137},
           {190, 123, 75}, {100, 22, 116}, {0, 18, 141}, {84, 84, 84}, {85, 116, 127}, {255, 31, 33},
           {228, 228, 228}}};
}
ClassSet make_cityscapes() {
  return {"cityscapes",
          {"road", "sidewalk", "building", "wall", "fence", "pole", "traffic light", "traffic sign",
           "vegetation", "terrain", "sky", "person", "rider", "car", "truck", "bus", "train", "motorcycle",
           "bicycle"},
          {{128, 64, 128}, {244, 35, 232}, {70, 70, 70}, {102, 102, 156}, {190, 153, 153}, {153, 153, 153},
           {250, 170, 30}, {220, 220, 0}, {107, 142, 35}, {152, 251, 152}, {70, 130, 180}, {220, 20, 60},
           {255, 0, 0}, {0, 0, 142}, {0, 0, 70}, {0, 60, 100}, {0, 80, 100}, {0, 0, 230}, {119, 11, 32}}};
}
}  // namespace

const ClassSet& class_set(const std::string& name) {
  static const ClassSet trans10k = make_trans10k(), stanford = make_stanford(), city = make_cityscapes();
  if (name == "trans10k" || name == "trans10kv2" || name == "trans10k_v2") return trans10k;
  if (name == "stanford2d3d" || name == "stanford") return stanford;
  if (name == "cityscapes" || name == "acdc" || name == "dada" || name == "dadaseg") return city;
  throw Error("unknown class set '" + name + "'; expected trans10k, stanford2d3d or cityscapes");
}

ClassSet class_set_for(int num_classes) {
  for (const char* n : {"trans10k", "stanford2d3d", "cityscapes"})
    if (class_set(n).num_classes() == num_classes) return class_set(n);
  check(num_classes > 0 && num_classes < 255, "number of classes must be in 1..254, got " + std::to_string(num_classes));
  ClassSet s{"classes" + std::to_string(num_classes), {}, {}};
  for (int i = 0; i < num_classes; ++i) {
    s.class_names.push_back("class" + std::to_string(i));
    // golden-ratio hues: distinct colours for any count
    const double h = std::fmod(i * 0.618033988749895, 1.0) * 180.0;
    cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(h, 200, 230)), rgb;
    cv::cvtColor(hsv, rgb, cv::COLOR_HSV2RGB);
    s.palette_rgb.push_back(rgb.at<cv::Vec3b>(0, 0));
  }
  return s;
}

}  // namespace t4t
