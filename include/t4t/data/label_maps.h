#pragma once
// How the datasets' label files encode classes, as functions the readers (and tools converting
// labels) share. All produce CV_32SC1 class ids with kIgnoreId (-1) for unscored pixels, and throw
// t4t::Error naming the file and the offending value for ids out of range.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "t4t/core/fs.h"

namespace t4t {

// Cityscapes label ids (0..33) -> the 19 train ids: 7,8,11,12,13,17,19,20,21,22,23,24,25,26,27,28,
// 31,32,33 -> 0..18, every other id -> ignore. 255 (ignore in 8-bit files) -> ignore; any other value
// above 33 is an error naming `file`. `ids` is CV_8UC1 or CV_16UC1.
cv::Mat cityscapes_ids_to_train_ids(const cv::Mat& ids, const fs::path& file);
// The train id of a Cityscapes label id, -1 when it is not one of the 19 classes.
int cityscapes_train_id(int label_id);

// A map of raw 8/16-bit class ids (already 0..N-1) to CV_32S: 255 -> ignore, other values >= N are
// an error naming `file` and the value.
cv::Mat raw_ids_to_labels(const cv::Mat& ids, int num_classes, const fs::path& file);

// Stanford2D3D's semantic PNGs: every pixel stores an instance index G*256 + B (R != 0: unknown).
// The index selects an entry of semantic_labels.json ("wall_1_office_1_3"; the class is the part
// before the first '_'), name2label.json maps the class to 0..13 with 0 = <UNK>; minus 1 gives the 13
// class ids, <UNK> becoming ignore. Pixels whose image RGB is exactly black are ignore too.
class StanfordLabelMap {
 public:
  // Reads semantic_labels.json and name2label.json from `dir`; throws t4t::Error naming the file when
  // one is missing or malformed.
  explicit StanfordLabelMap(const fs::path& dir);

  // The folder the maps were read from.
  const fs::path& dir() const { return dir_; }
  // Number of instance indices semantic_labels.json lists.
  int num_indices() const { return static_cast<int>(index_to_class_.size()) - 1; }
  // The class id (0..12, -1 = ignore) of an instance index. The index just past the list is <UNK>
  // (the reference appends that entry); larger indices are an error (decode names the file).
  int class_of_index(int index) const;
  // The class name ("wall") of instance index `index`.
  const std::string& name_of_index(int index) const;

  // Decodes a semantic PNG read by OpenCV (CV_8UC3, BGR channel order), with the matching image
  // (CV_8UC3; exactly black pixels -> ignore; may be empty). `file` names the label in errors.
  cv::Mat decode(const cv::Mat& semantic_bgr, const cv::Mat& image_bgr, const fs::path& file) const;

  // The BGR colour a semantic PNG uses for instance index `index` (for writing test data).
  static cv::Vec3b colour_of_index(int index);

 private:
  fs::path dir_;
  std::vector<int> index_to_class_;
  std::vector<std::string> index_to_name_;
};

}  // namespace t4t
