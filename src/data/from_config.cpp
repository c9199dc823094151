#include "t4t/data/from_config.h"

#include <algorithm>

#include "t4t/core/error.h"

namespace t4t {

DatasetOptions dataset_options(const DatasetConfig& d, const std::string& split) {
  DatasetOptions o;
  o.split = split;
  o.stanford_label_maps_dir = d.label_maps_dir;
  o.stanford_area5_both = d.area5_both;
  o.acdc_condition = d.condition.empty() ? "all" : d.condition;
  o.num_classes = d.num_classes;
  return o;
}

std::unique_ptr<SegmentationDataset> make_dataset(const DatasetConfig& d, const std::string& split) {
  check(!d.name.empty(), "no dataset name given (DATASET.NAME or --dataset)");
  check(!d.root.empty(), "no root folder given for dataset '" + d.name + "' (DATASET.ROOT or --data-root)");
  return make_dataset(d.name, d.root, dataset_options(d, split));
}

Normalization normalization(const DatasetConfig& d) {
  Normalization n;
  n.mean = d.mean;
  n.std = d.std;
  return n;
}

TrainTransformOptions train_transform_options(const Config& c) {
  TrainTransformOptions t;
  t.size = cv::Size(c.train.crop_size.width, c.train.crop_size.height);
  t.base_size = c.train.base_size;
  t.flip = c.aug.mirror;
  t.scale_crop = uses_scale_crop(c);
  PhotometricAugmentation& p = t.photometric;
  p.color_jitter = c.aug.color_jitter;
  p.blur_prob = c.aug.blur_prob;
  p.blur_radius = c.aug.blur_radius;
  p.corrupt_prob = c.aug.corrupt_prob;
  p.corrupt_max_severity = c.aug.corrupt_max_severity;
  for (const auto& name : c.aug.corrupt_names) p.corrupt_kinds.push_back(parse_corruption_kind(name));
  p.condition = c.aug.condition;
  return t;
}

LoaderOptions train_loader_options(const Config& c, int rank, int world_size, int max_workers) {
  LoaderOptions o;
  o.batch_size = c.train.batch_size;
  o.num_workers = std::max(0, std::min(c.dataset.workers, max_workers));
  o.seed = c.seed;
  o.rank = rank;
  o.world_size = world_size;
  o.shuffle = true;
  o.drop_last = true;
  o.even_shards = true;
  o.normalization = normalization(c.dataset);
  return o;
}

}  // namespace t4t
