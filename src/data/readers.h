#pragma once
// Internal: the pieces the dataset readers share (one file per dataset in src/data/).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "t4t/data/dataset.h"

namespace t4t::detail {

// Decodes the label of one pair, given its decoded image.
using LabelDecoder = std::function<cv::Mat(const SamplePaths& pair, const cv::Mat& image)>;

// A dataset whose pairs were listed up front and whose labels all decode the same way.
class FileDataset : public SegmentationDataset {
 public:
  FileDataset(std::string name, ClassSet classes, std::vector<SamplePaths> pairs, LabelDecoder decoder)
      : SegmentationDataset(std::move(name), std::move(classes), std::move(pairs)), decoder_(std::move(decoder)) {}
  cv::Mat decode_label(size_t i, const cv::Mat& image) const override { return decoder_(pairs()[i], image); }

 private:
  LabelDecoder decoder_;
};

// The dataset's own folder for `root` as given on the command line: `root` itself when it holds
// `marker` (a path inside the dataset's folder, e.g. "train/images"), else root/NAME for the first of
// `base_names` that holds it: the folder that holds the dataset's folder, as SegmenTron's `root` holds
// `Trans10K_cls12/`. Throws t4t::Error naming every path tried when none holds it.
fs::path dataset_folder(const fs::path& root, const std::string& dataset, const fs::path& marker,
                        const std::vector<std::string>& base_names);
// Throws t4t::Error "<dataset>: folder not found: '<dir>'" unless `dir` is a folder.
void require_folder(const fs::path& dir, const std::string& dataset);
// Regular files below `dir` (recursively) whose name ends with one of `suffixes` (case-sensitive),
// sorted by path; skips macOS "._" files.
std::vector<fs::path> find_files_recursive(const fs::path& dir, const std::vector<std::string>& suffixes);
// `name` without `suffix` at its end (unchanged if it does not end with it).
std::string strip_suffix(const std::string& name, const std::string& suffix);
bool ends_with(const std::string& s, const std::string& suffix);
// Throws the "no images" error naming `dir` when `pairs` is empty.
void require_pairs(const std::vector<SamplePaths>& pairs, const fs::path& dir, const std::string& dataset,
                   const std::string& pattern);
// Throws "<dataset>: image '<image>' has no label (expected '<label>')" unless `label` is a file.
void require_label(const fs::path& image, const fs::path& label, const std::string& dataset);

std::unique_ptr<SegmentationDataset> make_trans10k(const fs::path& root, const DatasetOptions& options);
std::unique_ptr<SegmentationDataset> make_stanford2d3d(const fs::path& root, const DatasetOptions& options);
std::unique_ptr<SegmentationDataset> make_cityscapes(const fs::path& root, const DatasetOptions& options);
std::unique_ptr<SegmentationDataset> make_acdc(const fs::path& root, const DatasetOptions& options);
std::unique_ptr<SegmentationDataset> make_dadaseg(const fs::path& root, const DatasetOptions& options);
std::unique_ptr<SegmentationDataset> make_folder(const fs::path& root, const DatasetOptions& options);

}  // namespace t4t::detail
