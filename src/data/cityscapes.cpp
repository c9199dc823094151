// The driving datasets with Cityscapes label ids (19 classes): Cityscapes, ACDC and DADA-seg.
#include <algorithm>
#include <array>

#include "readers.h"
#include "t4t/core/error.h"
#include "t4t/core/image_io.h"
#include "t4t/data/label_maps.h"

namespace t4t::detail {

namespace {
cv::Mat decode_label_ids(const SamplePaths& p, const cv::Mat&) {
  return cityscapes_ids_to_train_ids(read_label_png(p.label), p.label);
}

// Cityscapes and ACDC publish no test labels: "test" scores on val, as the reference does.
std::string labelled_split(const std::string& dataset, const std::string& split) {
  if (split == "train") return "train";
  if (split == "val" || split == "validation" || split == "test") return "val";
  throw Error(dataset + ": unknown split '" + split + "'; expected train, val or test (= val)");
}
}  // namespace

// root/leftImg8bit/SPLIT/CITY/*_leftImg8bit.png, root/gtFine/SPLIT/CITY/*_gtFine_labelIds.png; `root`
// may also be the folder that holds cityscapes/ (SegmenTron's datasets/ folder)
std::unique_ptr<SegmentationDataset> make_cityscapes(const fs::path& given_root, const DatasetOptions& options) {
  const std::string dataset = "cityscapes";
  const std::string split = labelled_split(dataset, options.split);
  require_folder(given_root, dataset);
  const fs::path root = dataset_folder(given_root, dataset, "leftImg8bit", {"cityscapes", "Cityscapes"});
  const fs::path images = root / "leftImg8bit" / split, labels = root / "gtFine" / split;
  require_folder(images, dataset);
  require_folder(labels, dataset);
  std::vector<SamplePaths> pairs;
  for (const auto& image : find_files_recursive(images, {"_leftImg8bit.png"})) {
    const fs::path rel = fs::relative(image.parent_path(), images);
    const fs::path label =
        labels / rel / (strip_suffix(image.filename().string(), "_leftImg8bit.png") + "_gtFine_labelIds.png");
    require_label(image, label, dataset);
    pairs.push_back({image, label});
  }
  require_pairs(pairs, images, dataset, "CITY/*_leftImg8bit.png");
  return std::make_unique<FileDataset>(dataset, class_set("cityscapes"), std::move(pairs), decode_label_ids);
}

// root/rgb_anon/COND/SPLIT/SEQ/*_rgb_anon.png, root/gt/COND/SPLIT/SEQ/*_gt_labelIds.png; `root` may
// also be the folder that holds acdc/ (SegmenTron's datasets/ folder) or ACDC/
std::unique_ptr<SegmentationDataset> make_acdc(const fs::path& given_root, const DatasetOptions& options) {
  const std::string condition = options.acdc_condition.empty() ? "all" : options.acdc_condition;
  const std::string dataset = condition == "all" ? "acdc" : "acdc_" + condition;
  const std::array<std::string, 4> all = {"fog", "night", "rain", "snow"};
  std::vector<std::string> conditions;
  if (condition == "all") {
    conditions.assign(all.begin(), all.end());
  } else {
    check(std::find(all.begin(), all.end(), condition) != all.end(),
          "acdc: unknown condition '" + condition + "'; expected fog, night, rain, snow or all");
    conditions = {condition};
  }
  const std::string split = labelled_split(dataset, options.split);
  require_folder(given_root, dataset);
  const fs::path root = dataset_folder(given_root, dataset, "rgb_anon", {"acdc", "ACDC"});
  require_folder(root / "rgb_anon", dataset);
  require_folder(root / "gt", dataset);
  std::vector<SamplePaths> pairs;
  for (const auto& cond : conditions) {
    const fs::path images = root / "rgb_anon" / cond / split, labels = root / "gt" / cond / split;
    std::error_code ec;
    // with "all", a condition the user did not download is skipped; a named one must be there
    if (condition == "all" && !fs::is_directory(images, ec)) continue;
    require_folder(images, dataset);
    require_folder(labels, dataset);
    for (const auto& image : find_files_recursive(images, {"_rgb_anon.png"})) {
      const fs::path rel = fs::relative(image.parent_path(), images);
      const fs::path label =
          labels / rel / (strip_suffix(image.filename().string(), "_rgb_anon.png") + "_gt_labelIds.png");
      require_label(image, label, dataset);
      pairs.push_back({image, label});
    }
  }
  require_pairs(pairs, root / "rgb_anon", dataset, "COND/" + split + "/SEQ/*_rgb_anon.png");
  return std::make_unique<FileDataset>(dataset, class_set("cityscapes"), std::move(pairs), decode_label_ids);
}

// DADA-seg as released with ISSAFE: root/leftImg8bit/val/SEQ/NAME.{png,jpg} and
// root/gtFine/val/SEQ/NAME_{gtFine_labelIds,labelIds,labelTrainIds}.png; `root` may also be the folder
// that holds DADA_seg/ (or DADA-seg/, dadaseg/).
std::unique_ptr<SegmentationDataset> make_dadaseg(const fs::path& given_root, const DatasetOptions& options) {
  const std::string dataset = "dadaseg";
  check(options.split == "test" || options.split == "val" || options.split == "validation",
        dataset + ": DADA-seg is a test set; split '" + options.split + "' does not exist (use test or val)");
  require_folder(given_root, dataset);
  const fs::path root = dataset_folder(given_root, dataset, "leftImg8bit", {"DADA_seg", "DADA-seg", "dadaseg"});
  std::error_code ec;
  // DADA-seg ships its labelled images as val/; a test/ folder is read when asked for and present
  const std::string split = options.split == "test" && fs::is_directory(root / "leftImg8bit" / "test", ec) ? "test" : "val";
  const fs::path images = root / "leftImg8bit" / split, labels = root / "gtFine" / split;
  require_folder(images, dataset);
  require_folder(labels, dataset);
  std::vector<SamplePaths> pairs;
  for (const auto& image : find_files_recursive(images, {".png", ".jpg"})) {
    const std::string stem = strip_suffix(image.stem().string(), "_leftImg8bit");
    const fs::path dir = labels / fs::relative(image.parent_path(), images);
    fs::path label;
    for (const char* suffix : {"_gtFine_labelIds.png", "_labelIds.png", "_gtFine_labelTrainIds.png", "_labelTrainIds.png"})
      if (fs::is_regular_file(dir / (stem + suffix), ec)) {
        label = dir / (stem + suffix);
        break;
      }
    if (label.empty()) require_label(image, dir / (stem + "_labelIds.png"), dataset);
    pairs.push_back({image, label});
  }
  require_pairs(pairs, images, dataset, "SEQ/*.png or *.jpg");
  return std::make_unique<FileDataset>(
      dataset, class_set("cityscapes"), std::move(pairs), [](const SamplePaths& p, const cv::Mat&) {
        const cv::Mat raw = read_label_png(p.label);
        if (ends_with(p.label.filename().string(), "_labelTrainIds.png")) return raw_ids_to_labels(raw, 19, p.label);
        return cityscapes_ids_to_train_ids(raw, p.label);
      });
}

}  // namespace t4t::detail
