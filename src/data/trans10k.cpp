// Trans10K-v2 (12 classes): root/{train,validation,test}/images/NAME.jpg with
// root/SPLIT/masks_12/NAME_mask.png, palette PNGs whose pixel values are the class ids. `root` may also
// be the folder that holds Trans10K_cls12/ (SegmenTron's `root`) or SegmenTron's datasets/ folder
// (datasets/transparent/Trans10K_cls12).
#include "readers.h"
#include "t4t/core/error.h"
#include "t4t/core/image_io.h"
#include "t4t/data/label_maps.h"

namespace t4t::detail {

std::unique_ptr<SegmentationDataset> make_trans10k(const fs::path& root, const DatasetOptions& options) {
  const std::string dataset = "trans10k";
  std::string split = options.split;
  if (split == "val") split = "validation";
  check(split == "train" || split == "validation" || split == "test",
        dataset + ": unknown split '" + options.split + "'; expected train, val or test");
  require_folder(root, dataset);
  const fs::path base =
      dataset_folder(root, dataset, fs::path(split) / "images", {"Trans10K_cls12", "transparent/Trans10K_cls12"});
  const fs::path images = base / split / "images", masks = base / split / "masks_12";
  require_folder(images, dataset);
  require_folder(masks, dataset);
  std::vector<SamplePaths> pairs;
  for (const auto& image : list_files(images, {".jpg", ".jpeg", ".png"})) {
    const fs::path label = masks / (image.stem().string() + "_mask.png");
    require_label(image, label, dataset);
    pairs.push_back({image, label});
  }
  require_pairs(pairs, images, dataset, "*.jpg");
  const ClassSet& classes = class_set("trans10k");
  const int n = classes.num_classes();
  return std::make_unique<FileDataset>(dataset, classes, std::move(pairs), [n](const SamplePaths& p, const cv::Mat&) {
    return raw_ids_to_labels(read_label_png(p.label), n, p.label);  // palette indices are the ids
  });
}

}  // namespace t4t::detail
