// Stanford2D3D (13 classes), fold 1: root/area_K/data/rgb/*_rgb.png with the semantic PNG
// root/area_K/data/semantic/*_semantic.png (same name, "rgb" replaced by "semantic"). `root` may also be
// the folder that holds stanford2d3d/ (SegmenTron's datasets/ folder) or Stanford2D3D/.
#include <opencv2/imgcodecs.hpp>

#include "readers.h"
#include "t4t/core/error.h"
#include "t4t/core/image_io.h"
#include "t4t/core/paths.h"
#include "t4t/data/label_maps.h"

namespace t4t::detail {

namespace {
std::vector<std::string> fold1_areas(const std::string& split, bool area5_both) {
  if (split == "train") return {"area_1", "area_2", "area_3", "area_4", "area_6"};
  if (split == "area5" || split == "val+test" || ((split == "val" || split == "test") && area5_both))
    return {"area_5a", "area_5b"};
  if (split == "val" || split == "validation") return {"area_5a"};
  if (split == "test") return {"area_5b"};
  throw Error("stanford2d3d: unknown split '" + split + "'; expected train, val (area 5a), test (area 5b) or area5");
}
}  // namespace

std::unique_ptr<SegmentationDataset> make_stanford2d3d(const fs::path& root, const DatasetOptions& options) {
  const std::string dataset = "stanford2d3d";
  const auto areas = fold1_areas(options.split, options.stanford_area5_both);
  require_folder(root, dataset);
  const fs::path base = dataset_folder(root, dataset, areas.front(), {"stanford2d3d", "Stanford2D3D"});
  std::vector<SamplePaths> pairs;
  for (const auto& area : areas) {
    const fs::path rgb = base / area / "data" / "rgb", semantic = base / area / "data" / "semantic";
    require_folder(rgb, dataset);
    require_folder(semantic, dataset);
    size_t found = 0;
    for (const auto& image : list_files(rgb, {".png"})) {
      const std::string name = image.filename().string();
      if (!ends_with(name, "_rgb.png")) continue;
      const fs::path label = semantic / (strip_suffix(name, "_rgb.png") + "_semantic.png");
      require_label(image, label, dataset);
      pairs.push_back({image, label});
      ++found;
    }
    if (found == 0) throw Error(dataset + ": no images (*_rgb.png) found in '" + rgb.string() + "'");
  }
  const fs::path maps_dir =
      options.stanford_label_maps_dir.empty() ? stanford_label_maps_dir() : options.stanford_label_maps_dir;
  auto map = std::make_shared<const StanfordLabelMap>(maps_dir);
  return std::make_unique<FileDataset>(dataset, class_set("stanford2d3d"), std::move(pairs),
                                       [map](const SamplePaths& p, const cv::Mat& image) {
                                         // IMREAD_COLOR: 8-bit BGR whatever the PNG's depth
                                         const cv::Mat semantic = read_image(p.label, cv::IMREAD_COLOR);
                                         return map->decode(semantic, image, p.label);
                                       });
}

}  // namespace t4t::detail
