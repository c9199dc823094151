#pragma once
// Segmentation datasets in the on-disk layouts their users already have, addressed by name
// (mmsegmentation-like registry): "trans10k", "stanford2d3d", "cityscapes", "acdc" (+ per condition),
// "dadaseg", "cityscapes+acdc" and "folder". See make_dataset() for the layouts.
//
// In memory, every reader gives
//   image: CV_8UC3 in OpenCV's BGR order (as cv::imread returns it; to_normalized_chw() in
//          transforms.h turns it into the RGB, mean/std-normalised planes the model expects);
//   label: CV_32SC1 class ids 0..N-1, kIgnoreId (-1) for pixels that are not scored.
// Pairs are listed once, at construction, in a stable sorted order; a missing folder, an empty split
// or an image without its label is a t4t::Error naming the folder or file.
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "t4t/core/fs.h"
#include "t4t/data/classes.h"

namespace t4t {

// One image/label pair of a split, by path (label may be empty for unlabelled data).
struct SamplePaths {
  fs::path image;
  fs::path label;
};

// One decoded sample.
struct Sample {
  cv::Mat image;      // CV_8UC3 BGR
  cv::Mat label;      // CV_32SC1 class ids, -1 = ignore
  std::string name;   // image file name without folders, for prediction files and logs
  int64_t index = -1; // position in the dataset
};

class SegmentationDataset {
 public:
  SegmentationDataset(std::string name, ClassSet classes, std::vector<SamplePaths> pairs);
  virtual ~SegmentationDataset() = default;

  const std::string& name() const { return name_; }
  const ClassSet& classes() const { return classes_; }
  int num_classes() const { return classes_.num_classes(); }
  size_t size() const { return pairs_.size(); }
  const std::vector<SamplePaths>& pairs() const { return pairs_; }

  // Decoded sample `i` (thread-safe: readers keep no mutable state).
  // Throws t4t::Error naming the file for corrupt images, label ids out of range or size mismatches.
  virtual Sample get(size_t i) const;
  cv::Mat read_image(size_t i) const;
  cv::Mat read_label(size_t i) const;  // needs the image for some datasets (Stanford2D3D); reads it

  // Turns the label file of pair `i` into CV_32S class ids; `image` is the decoded image of pair `i`.
  virtual cv::Mat decode_label(size_t i, const cv::Mat& image) const = 0;

 private:
  std::string name_;
  ClassSet classes_;
  std::vector<SamplePaths> pairs_;
};

// Settings the readers need beyond the root folder and split.
struct DatasetOptions {
  std::string split = "train";  // "train", "val" or "test" (aliases "validation"; see make_dataset)
  // Stanford2D3D: folder with semantic_labels.json and name2label.json; empty = stanford_label_maps_dir().
  fs::path stanford_label_maps_dir;
  // Stanford2D3D: evaluate on areas 5a+5b together for "val" and "test" (some tools do; the paper uses
  // 5a for val and 5b for test).
  bool stanford_area5_both = false;
  // ACDC: "fog", "night", "rain", "snow" or "all"; a dataset name "acdc_fog" etc. sets it too.
  std::string acdc_condition = "all";
  // cityscapes+acdc: the ACDC root when it is not `root/acdc` (Cityscapes is `root/cityscapes` or `root`).
  fs::path second_root;
  // "folder": number of classes (required, 1..254); mask values 0..N-1, 255 = ignore.
  int num_classes = 0;
};

// The dataset `name` rooted at `root`. Names and layouts (aliases in brackets):
//  trans10k [trans10kv2, trans10k_v2, transparent11]: root/{train,validation,test}/images/NAME.jpg and
//     root/SPLIT/masks_12/NAME_mask.png (palette PNG, pixel values = ids 0..11; 255 = ignore).
//     split "val" reads validation/.
//  stanford2d3d [stanford]: root/area_K/data/rgb/*_rgb.png and root/area_K/data/semantic/*_semantic.png.
//     Fold 1: train = areas 1,2,3,4,6; val = 5a; test = 5b (both 5a+5b with stanford_area5_both, or the
//     split name "area5"). Label colours decode as described in label_maps.h.
//  cityscapes [cityscape]: root/leftImg8bit/SPLIT/CITY/*_leftImg8bit.png and
//     root/gtFine/SPLIT/CITY/*_gtFine_labelIds.png; label ids -> 19 train ids. "test" reads val/ (the
//     public test labels are blank).
//  acdc, acdc_fog, acdc_night, acdc_rain, acdc_snow: root/rgb_anon/COND/SPLIT/SEQ/*_rgb_anon.png and
//     root/gt/COND/SPLIT/SEQ/*_gt_labelIds.png; label ids as Cityscapes. "test" reads val/ (test labels
//     are withheld). "acdc" = all four conditions.
//  dadaseg [dada, dada_seg]: test only, the layout DADA-seg ships in (Cityscapes-like):
//     root/leftImg8bit/SPLIT/SEQ/NAME.{png,jpg} (NAME may end in _leftImg8bit) with the label beside it in
//     root/gtFine/SPLIT/SEQ/ as NAME_gtFine_labelIds.png, NAME_labelIds.png (Cityscapes label ids) or
//     NAME_labelTrainIds.png (train ids 0..18, 255 = ignore). SPLIT is "val"; "test" reads val/ as well
//     when there is no test/ folder.
//  cityscapes+acdc [joint_cs_acdc, cityscapes_acdc]: the union of the Cityscapes and ACDC (all
//     conditions) splits; Cityscapes at root/cityscapes (or root), ACDC at options.second_root (or
//     root/acdc, or root).
//  folder: root/images/NAME.* and root/masks/NAME.png (same stem; grey or palette PNG of ids 0..N-1,
//     255 = ignore), or root/SPLIT/images + root/SPLIT/masks when root/SPLIT exists. Needs num_classes.
std::unique_ptr<SegmentationDataset> make_dataset(const std::string& name, const fs::path& root,
                                                  const DatasetOptions& options = {});

// The canonical registry names (for help texts and error messages).
std::vector<std::string> dataset_names();

// The canonical name of a dataset name or alias ("transparent11" -> "trans10k"); throws t4t::Error
// listing the known names when unknown.
std::string canonical_dataset_name(const std::string& name);

// The class set a dataset name scores with (trans10k, stanford2d3d or cityscapes); "folder" gives the
// generic set of `num_classes`.
ClassSet dataset_classes(const std::string& name, int num_classes = 0);

// A dataset that concatenates others with the same class set (for joint training sets).
class ConcatDataset : public SegmentationDataset {
 public:
  ConcatDataset(std::string name, std::vector<std::unique_ptr<SegmentationDataset>> parts);
  cv::Mat decode_label(size_t i, const cv::Mat& image) const override;

 private:
  std::pair<const SegmentationDataset*, size_t> locate(size_t i) const;
  std::vector<std::unique_ptr<SegmentationDataset>> parts_;
  std::vector<size_t> offsets_;
};

}  // namespace t4t
