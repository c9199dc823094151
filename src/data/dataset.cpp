// The dataset registry, the base class, the concatenation of datasets and the shared helpers.
#include "t4t/data/dataset.h"

#include <algorithm>
#include <map>

#include "readers.h"
#include "t4t/core/error.h"
#include "t4t/core/image_io.h"
#include "t4t/data/label_maps.h"

namespace t4t {

SegmentationDataset::SegmentationDataset(std::string name, ClassSet classes, std::vector<SamplePaths> pairs)
    : name_(std::move(name)), classes_(std::move(classes)), pairs_(std::move(pairs)) {}

cv::Mat SegmentationDataset::read_image(size_t i) const {
  check(i < pairs_.size(), name_ + ": sample " + std::to_string(i) + " out of range (" +
                               std::to_string(pairs_.size()) + " samples)");
  return t4t::read_image(pairs_[i].image, 1 /* cv::IMREAD_COLOR: 3-channel BGR */);
}

cv::Mat SegmentationDataset::read_label(size_t i) const { return get(i).label; }

Sample SegmentationDataset::get(size_t i) const {
  Sample s;
  s.image = read_image(i);
  s.index = static_cast<int64_t>(i);
  s.name = pairs_[i].image.filename().string();
  if (pairs_[i].label.empty()) return s;
  s.label = decode_label(i, s.image);
  check(s.label.type() == CV_32SC1, name_ + ": label of '" + pairs_[i].image.string() + "' did not decode to ids");
  check(s.label.size() == s.image.size(),
        name_ + ": label '" + pairs_[i].label.string() + "' is " + std::to_string(s.label.cols) + "x" +
            std::to_string(s.label.rows) + " but image '" + pairs_[i].image.string() + "' is " +
            std::to_string(s.image.cols) + "x" + std::to_string(s.image.rows));
  return s;
}

ConcatDataset::ConcatDataset(std::string name, std::vector<std::unique_ptr<SegmentationDataset>> parts)
    : SegmentationDataset(name, parts.empty() ? ClassSet{} : parts.front()->classes(),
                          [&] {
                            std::vector<SamplePaths> all;
                            for (const auto& p : parts) all.insert(all.end(), p->pairs().begin(), p->pairs().end());
                            return all;
                          }()),
      parts_(std::move(parts)) {
  check(!parts_.empty(), name + ": nothing to concatenate");
  size_t offset = 0;
  for (const auto& p : parts_) {
    check(p->classes().class_names == parts_.front()->classes().class_names,
          name + ": '" + p->name() + "' has other classes than '" + parts_.front()->name() + "'");
    offsets_.push_back(offset);
    offset += p->size();
  }
}

std::pair<const SegmentationDataset*, size_t> ConcatDataset::locate(size_t i) const {
  const auto it = std::upper_bound(offsets_.begin(), offsets_.end(), i);
  const size_t part = static_cast<size_t>(it - offsets_.begin()) - 1;
  return {parts_[part].get(), i - offsets_[part]};
}

cv::Mat ConcatDataset::decode_label(size_t i, const cv::Mat& image) const {
  const auto [part, local] = locate(i);
  return part->decode_label(local, image);
}

namespace {
struct RegistryEntry {
  std::string canonical;
  std::string classes;
};

const std::map<std::string, RegistryEntry>& registry() {
  static const std::map<std::string, RegistryEntry> r = {
      {"trans10k", {"trans10k", "trans10k"}},
      {"trans10kv2", {"trans10k", "trans10k"}},
      {"trans10k_v2", {"trans10k", "trans10k"}},
      {"transparent11", {"trans10k", "trans10k"}},  // the reference's DATASET.NAME
      {"stanford2d3d", {"stanford2d3d", "stanford2d3d"}},
      {"stanford", {"stanford2d3d", "stanford2d3d"}},
      {"cityscapes", {"cityscapes", "cityscapes"}},
      {"cityscape", {"cityscapes", "cityscapes"}},  // the reference's DATASET.NAME
      {"acdc", {"acdc", "cityscapes"}},
      {"acdc_fog", {"acdc_fog", "cityscapes"}},
      {"acdc_night", {"acdc_night", "cityscapes"}},
      {"acdc_rain", {"acdc_rain", "cityscapes"}},
      {"acdc_snow", {"acdc_snow", "cityscapes"}},
      {"dadaseg", {"dadaseg", "cityscapes"}},
      {"dada", {"dadaseg", "cityscapes"}},
      {"dada_seg", {"dadaseg", "cityscapes"}},
      {"cityscapes+acdc", {"cityscapes+acdc", "cityscapes"}},
      {"joint_cs_acdc", {"cityscapes+acdc", "cityscapes"}},
      {"cityscapes_acdc", {"cityscapes+acdc", "cityscapes"}},
      {"folder", {"folder", ""}},
  };
  return r;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}
}  // namespace

std::vector<std::string> dataset_names() {
  return {"trans10k", "stanford2d3d", "cityscapes", "acdc", "acdc_fog", "acdc_night", "acdc_rain", "acdc_snow",
          "dadaseg", "cityscapes+acdc", "folder"};
}

std::string canonical_dataset_name(const std::string& name) {
  const auto it = registry().find(lower(name));
  if (it != registry().end()) return it->second.canonical;
  std::string known;
  for (const auto& n : dataset_names()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown dataset '" + name + "'; known datasets: " + known);
}

ClassSet dataset_classes(const std::string& name, int num_classes) {
  const std::string canonical = canonical_dataset_name(name);
  if (canonical == "folder") {
    check(num_classes > 0, "dataset 'folder' needs the number of classes");
    return class_set_for(num_classes);
  }
  return class_set(registry().at(canonical).classes);
}

std::unique_ptr<SegmentationDataset> make_dataset(const std::string& name, const fs::path& root,
                                                  const DatasetOptions& options) {
  const std::string canonical = canonical_dataset_name(name);
  check(!root.empty(), "dataset '" + canonical + "': no root folder given");
  if (canonical == "trans10k") return detail::make_trans10k(root, options);
  if (canonical == "stanford2d3d") return detail::make_stanford2d3d(root, options);
  if (canonical == "cityscapes") return detail::make_cityscapes(root, options);
  if (canonical.rfind("acdc", 0) == 0) {
    DatasetOptions o = options;
    if (canonical != "acdc") o.acdc_condition = canonical.substr(5);
    return detail::make_acdc(root, o);
  }
  if (canonical == "dadaseg") return detail::make_dadaseg(root, options);
  if (canonical == "folder") return detail::make_folder(root, options);
  // cityscapes+acdc: both training sets (or both validation sets) as one
  std::error_code ec;
  const fs::path city_root = fs::is_directory(root / "cityscapes", ec) ? root / "cityscapes" : root;
  const fs::path acdc_root = !options.second_root.empty()            ? options.second_root
                             : fs::is_directory(root / "acdc", ec) ? root / "acdc"
                                                                   : root;
  DatasetOptions acdc_options = options;
  acdc_options.acdc_condition = "all";
  std::vector<std::unique_ptr<SegmentationDataset>> parts;
  parts.push_back(detail::make_cityscapes(city_root, options));
  parts.push_back(detail::make_acdc(acdc_root, acdc_options));
  return std::make_unique<ConcatDataset>("cityscapes+acdc", std::move(parts));
}

namespace detail {

fs::path dataset_folder(const fs::path& root, const std::string& dataset, const fs::path& marker,
                        const std::vector<std::string>& base_names) {
  std::error_code ec;
  if (fs::is_directory(root / marker, ec)) return root;
  for (const auto& name : base_names)
    if (fs::is_directory(root / name / marker, ec)) return root / name;
  std::string tried = "'" + root.string() + "' (expected '" + (root / marker).string() + "')";
  for (const auto& name : base_names)
    tried += " nor in '" + (root / name).string() + "' (expected '" + (root / name / marker).string() + "')";
  throw Error(dataset + ": the dataset is neither in " + tried);
}

void require_folder(const fs::path& dir, const std::string& dataset) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(dataset + ": folder not found: '" + dir.string() + "'");
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string strip_suffix(const std::string& name, const std::string& suffix) {
  return ends_with(name, suffix) ? name.substr(0, name.size() - suffix.size()) : name;
}

std::vector<fs::path> find_files_recursive(const fs::path& dir, const std::vector<std::string>& suffixes) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::follow_directory_symlink, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const std::string name = it->path().filename().string();
    if (name.rfind("._", 0) == 0) continue;
    for (const auto& s : suffixes)
      if (ends_with(name, s)) {
        out.push_back(it->path());
        break;
      }
  }
  if (ec) throw Error("cannot list folder '" + dir.string() + "': " + ec.message());
  std::sort(out.begin(), out.end());
  return out;
}

void require_pairs(const std::vector<SamplePaths>& pairs, const fs::path& dir, const std::string& dataset,
                   const std::string& pattern) {
  if (pairs.empty()) throw Error(dataset + ": no images (" + pattern + ") found in '" + dir.string() + "'");
}

void require_label(const fs::path& image, const fs::path& label, const std::string& dataset) {
  std::error_code ec;
  if (!fs::is_regular_file(label, ec))
    throw Error(dataset + ": image '" + image.string() + "' has no label (expected '" + label.string() + "')");
}

// root/images + root/masks with the same stem (or root/SPLIT/images + root/SPLIT/masks).
std::unique_ptr<SegmentationDataset> make_folder(const fs::path& root, const DatasetOptions& options) {
  const std::string dataset = "folder";
  check(options.num_classes > 0 && options.num_classes < 255,
        "dataset 'folder' at '" + root.string() + "': set the number of classes (1..254)");
  require_folder(root, dataset);
  std::error_code ec;
  fs::path base = root;
  if (!options.split.empty() && fs::is_directory(root / options.split / "images", ec)) base = root / options.split;
  const fs::path images = base / "images", masks = base / "masks";
  require_folder(images, dataset);
  require_folder(masks, dataset);
  std::vector<SamplePaths> pairs;
  for (const auto& image : list_files(images, {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff"})) {
    const fs::path label = masks / (image.stem().string() + ".png");
    require_label(image, label, dataset);
    pairs.push_back({image, label});
  }
  require_pairs(pairs, images, dataset, "*.png, *.jpg, ...");
  const int n = options.num_classes;
  return std::make_unique<FileDataset>(
      dataset, class_set_for(n), std::move(pairs),
      [n](const SamplePaths& p, const cv::Mat&) { return raw_ids_to_labels(read_label_png(p.label), n, p.label); });
}

}  // namespace detail
}  // namespace t4t
