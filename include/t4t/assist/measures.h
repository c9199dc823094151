#pragma once
// Per-frame measures (spec "Per frame"): walkable ratio of each vertical third, transparent-stuff
// ratio per class, the obstacle mean depth over valid depth, and per class and third the area and
// mean depth that the object messages need. All of it comes from one pass over the pixels.
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "t4t/assist/segmenter.h"

namespace t4t {

// The three vertical thirds of the image. Columns [i*W/3, (i+1)*W/3) (integer division) form third i.
enum Third { kLeft = 0, kForward = 1, kRight = 2 };
constexpr int kNumThirds = 3;
const char* third_name(int third);  // "left", "forward", "right" (walking directions)
// "left", "ahead", "right": where a thing is ("forward" is only the walking instruction); "ahead"
// for a third out of range.
const char* position_name(int third);

// Trans10K-v2 ids (transparency head) and Stanford2D3D ids (general head) the decision uses.
constexpr int kTransClasses = 12, kGeneralClasses = 13;
constexpr int kTransWindow = 4, kTransGlassDoor = 5, kTransGlassWall = 8;  // transparent stuff
constexpr int kGeneralFloor = 8;                                          // the path
constexpr std::array<int, 3> kTransStuffIds = {kTransWindow, kTransGlassDoor, kTransGlassWall};
bool is_transparent_stuff(int trans_id);
bool is_transparent_thing(int trans_id);  // shelf, jar/tank, freezer, eyeglass, cup, bowl, bottle, box

// Classes of both heads in one index ("class key"): 0..11 transparency ids, 12..24 general ids + 12.
constexpr int kNumClassKeys = kTransClasses + kGeneralClasses;
constexpr int trans_key(int trans_id) { return trans_id; }
constexpr int general_key(int general_id) { return kTransClasses + general_id; }
// Objects: the transparent things and every general class except floor.
bool is_object_key(int key);
// The spoken name: "glass door", "glass window", "glass wall", "cup", "chair", ...
std::string class_key_name(int key);
// The object key of a spoken name (case-insensitive), or -1.
int find_object_key(const std::string& name);
// All object names, for error messages.
std::vector<std::string> object_names();

struct FrameMeasures {
  int width = 0, height = 0;
  // R_i: path pixels in third i / pixels in third i.
  std::array<double, kNumThirds> walkable{};
  // Per class key and third: pixels / all pixels of the image (so the thirds of a class sum to its
  // ratio), and the mean of the valid depth under it (valid_pixels == 0: no measurement).
  struct Cell {
    double area = 0;
    double depth_m = 0;
    int valid_pixels = 0;
  };
  std::array<std::array<Cell, kNumThirds>, kNumClassKeys> cells{};
  // Obstacle distance: mean of the valid depth values (path pixels left out when asked);
  // nullopt when the frame has no depth or no valid value at all.
  std::optional<double> obstacle_depth_m;
  int obstacle_valid_pixels = 0;
  bool has_depth = false;
  // Instances (connected components of at least min_area of the image) of the class keys the
  // pipeline asked to count; empty unless a count request is pending.
  std::map<int, int> instance_counts;

  // Transparent-stuff ratio of one Trans10K-v2 stuff id (its pixels / all pixels).
  double stuff_ratio(int trans_id) const;
  // Fraction of third `third` covered by any transparent stuff.
  double stuff_in_third(int third) const;
};

// Measures one frame. `masks`: CV_8UC1 transparency and general ids of one size; `depth_m`:
// CV_32FC1 metres of the same size (0 = no measurement) or empty. Ids outside the heads' ranges
// count as nothing. Throws t4t::Error naming the sizes when they differ.
FrameMeasures measure_frame(const FrameSegmentation& masks, const cv::Mat& depth_m, bool obstacle_exclude_path,
                            const std::vector<int>& count_keys = {}, double count_min_area = 0.005);

}  // namespace t4t
