#pragma once
// Writers of generated datasets in the real on-disk layouts, so the ordinary readers load them:
//
//  Trans10K-v2:  ROOT/{train,validation,test}/images/NAME.jpg
//                ROOT/{train,validation,test}/masks_12/NAME_mask.png   (palette PNG, values = ids 0..11)
//                close-up views (ViewStyle::closeup) cycling through the 11 transparent classes,
//                optionally mixed with a fraction of room views (DatasetOptions::room_views).
//                Either layout may mix in frames of corridor walks (DatasetOptions::walk_views).
//  Stanford2D3D: ROOT/area_N/data/rgb/NAME_rgb.png
//                ROOT/area_N/data/semantic/NAME_semantic.png  (R = 0, G*256 + B = an index into
//                semantic_labels.json whose class maps to the pixel's class through name2label.json)
//                room views (ViewStyle::room); train scenes spread over areas 1, 2, 3, 4, 6, validation
//                in area_5a, test in area_5b.
//
// Splits come from disjoint ranges of scene indices (train [0, 1e6), validation [1e6, 2e6), test
// [2e6, 3e6)), so no validation or test world is ever a training world of the same seed.
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "t4t/core/fs.h"
#include "t4t/sim/appearance.h"
#include "t4t/sim/render.h"

namespace t4t::sim {

enum class SimSplit { train = 0, validation = 1, test = 2 };
constexpr uint64_t kSplitIndexStride = 1000000;  // scene index = split * stride + i
constexpr uint64_t kWalkIndexBase = 3 * kSplitIndexStride;  // walks use indices from here on

struct DatasetOptions {
  std::string format = "trans10k";  // "trans10k" or "stanford2d3d"
  fs::path out;
  int train = 0, val = 0, test = 0;
  int height = 256, width = 256;
  uint64_t seed = 0;
  int threads = 0;  // rendering threads per image (0 = all cores)
  // trans10k only: the fraction (0..1) of images that are whole-room views (ViewStyle::room) instead of
  // close-ups, spread evenly over each split; the transparency head then also learns glass as a walker sees it
  double room_views = 0.0;
  // the fraction (0..1) of images, spread evenly over each split, that are frames of corridor walks
  // (t4t/sim/walk.h: a head-mounted camera walking towards a glass door, glass wall or door, past
  // obstacles): glass and the floor as the assistance system sees them. Their scenes are walks of
  // their own (render_dataset_walk_view), never one of sim-bench's. A walk view is not also a room view.
  double walk_views = 0.0;
  // materials, lights and camera effects: standard, or wide (t4t/sim/appearance.h; the same labels)
  Appearance appearance = Appearance::standard;
  // trans10k only, the train split: render `candidates` scenes (>= train) and keep `train` of them,
  // every scene that shows a pixel of a class in `prefer_classes` (Trans10K-v2 ids) first, the rest
  // filled with the other scenes, each group in scene order. The thin and small glass things
  // (eyeglasses, cups, shelves) cover few pixels, so a model meets them more often this way.
  // Kept images keep their scene's name. Empty prefer_classes: no selection.
  std::vector<int> prefer_classes;
  int candidates = 0;
  // folder with semantic_labels.json and name2label.json; empty = stanford_label_maps_dir()
  fs::path stanford_label_maps_dir;
  // called after each written image with (done, total)
  std::function<void(int, int)> progress;
};

// How many images write_dataset renders: every split's, the train split's `candidates` with a
// preferred-class selection.
int rendered_images(const DatasetOptions& options);

// Writes the dataset; throws t4t::Error naming the format or folder on bad options.
void write_dataset(const DatasetOptions& options);

// Stanford2D3D colour encoding of class ids. For each of the 13 classes, one index of
// semantic_labels.json whose name maps to that class (the first such entry).
class StanfordEncoder {
 public:
  explicit StanfordEncoder(const fs::path& label_maps_dir);
  int index_of_class(int class_id) const { return index_of_class_.at(static_cast<size_t>(class_id)); }
  // CV_8UC3 BGR semantic image of a CV_8UC1 map of class ids (255 / unknown -> index 0, <UNK>).
  cv::Mat encode(const cv::Mat& general_ids) const;

 private:
  std::vector<int> index_of_class_;
};

// The preferred-class selection of DatasetOptions: given, in scene order, whether each candidate
// shows a preferred class, the candidates kept (indices into the list, ascending), `keep` at most.
std::vector<int> select_preferred(const std::vector<bool>& shows_preferred, int keep);

// Whether image i of a split is a room view when a fraction `room_views` of them are (evenly spread);
// the same spreading picks the walk views.
bool is_room_view(double room_views, uint64_t i);

// Walk views (DatasetOptions::walk_views) are frames of walks with indices from here on (scene index
// kWalkIndexBase + kDatasetWalkFirst + the image's scene index): far from sim-bench's walks
// (kSimBenchFirstWalk, t4t/sim/bench.h, at most kSimBenchMaxWalks of them) and from `t4t sim walk`'s (0, 1, ...).
constexpr uint64_t kDatasetWalkFirst = 10 * kSplitIndexStride;
constexpr int kDatasetWalkFrames = 80;  // each walk view's walk: 80 frames at 10 frames/s, as sim-bench's

// Image `index` of a dataset with `seed` as a walk view: frame F, drawn from the scene's own stream,
// of walk kDatasetWalkFirst + index, rendered at height x width, with the appearance re-drawn when wide.
RenderedFrame render_dataset_walk_view(uint64_t seed, uint64_t index, int height, int width, Appearance appearance,
                                       int threads = 0);

// The file stem a generated image gets: "sim_S_NNNNNNN" (seed S, scene index).
std::string sim_image_name(uint64_t seed, uint64_t index);

}  // namespace t4t::sim
