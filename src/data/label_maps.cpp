#include "t4t/data/label_maps.h"

#include <array>
#include <nlohmann/json.hpp>

#include "t4t/core/error.h"
#include "t4t/data/classes.h"

namespace t4t {

namespace {
// Label id -> train id for the 34 Cityscapes label ids (the standard cityscapesScripts table).
constexpr std::array<int, 34> kCityscapesTrainIds = {
    -1, -1, -1, -1, -1, -1, -1, 0,  1,  -1, -1, 2,  3,  4,  -1, -1, -1,
    5,  -1, 6,  7,  8,  9,  10, 11, 12, 13, 14, 15, -1, -1, 16, 17, 18};

// Applies `lookup` (raw value -> class id, or throws) to a CV_8U/CV_16U map through a table.
template <typename Raw>
cv::Mat map_through_table(const cv::Mat& raw, const std::vector<int>& table, const std::vector<bool>& valid,
                          const fs::path& file, const std::string& expected) {
  cv::Mat out(raw.size(), CV_32SC1);
  for (int y = 0; y < raw.rows; ++y) {
    const Raw* in = raw.ptr<Raw>(y);
    int32_t* o = out.ptr<int32_t>(y);
    for (int x = 0; x < raw.cols; ++x) {
      const unsigned v = in[x];
      if (v >= valid.size() || !valid[v])
        throw Error("label '" + file.string() + "' has value " + std::to_string(v) + " at pixel (" +
                    std::to_string(x) + ", " + std::to_string(y) + "); expected " + expected);
      o[x] = table[v];
    }
  }
  return out;
}

cv::Mat map_ids(const cv::Mat& raw, const std::vector<int>& table, const std::vector<bool>& valid,
                const fs::path& file, const std::string& expected) {
  check(raw.channels() == 1, "label '" + file.string() + "' has " + std::to_string(raw.channels()) +
                                 " channels; expected a one-channel map of ids");
  if (raw.depth() == CV_8U) return map_through_table<uint8_t>(raw, table, valid, file, expected);
  if (raw.depth() == CV_16U) return map_through_table<uint16_t>(raw, table, valid, file, expected);
  throw Error("label '" + file.string() + "' is not an 8- or 16-bit id map");
}
}  // namespace

int cityscapes_train_id(int label_id) {
  if (label_id < 0 || label_id >= static_cast<int>(kCityscapesTrainIds.size())) return kIgnoreId;
  return kCityscapesTrainIds[label_id];
}

cv::Mat cityscapes_ids_to_train_ids(const cv::Mat& ids, const fs::path& file) {
  static const std::pair<std::vector<int>, std::vector<bool>> table = [] {
    std::vector<int> t(256, kIgnoreId);
    std::vector<bool> ok(256, false);
    for (int i = 0; i < 34; ++i) t[i] = kCityscapesTrainIds[i], ok[i] = true;
    ok[kIgnoreByte] = true;
    return std::make_pair(t, ok);
  }();
  return map_ids(ids, table.first, table.second, file, "Cityscapes label ids 0..33 (or 255)");
}

cv::Mat raw_ids_to_labels(const cv::Mat& ids, int num_classes, const fs::path& file) {
  check(num_classes > 0 && num_classes < 255, "number of classes must be in 1..254");
  std::vector<int> t(256, kIgnoreId);
  std::vector<bool> ok(256, false);
  for (int i = 0; i < num_classes; ++i) t[i] = i, ok[i] = true;
  ok[kIgnoreByte] = true;
  return map_ids(ids, t, ok, file, "class ids 0.." + std::to_string(num_classes - 1) + " (or 255 = ignore)");
}

StanfordLabelMap::StanfordLabelMap(const fs::path& dir) : dir_(dir) {
  const fs::path labels_file = dir / "semantic_labels.json", names_file = dir / "name2label.json";
  nlohmann::json labels, names;
  try {
    labels = nlohmann::json::parse(read_file(labels_file));
  } catch (const nlohmann::json::exception& e) {
    throw Error("cannot parse '" + labels_file.string() + "': " + e.what());
  }
  try {
    names = nlohmann::json::parse(read_file(names_file));
  } catch (const nlohmann::json::exception& e) {
    throw Error("cannot parse '" + names_file.string() + "': " + e.what());
  }
  check(labels.is_array() && !labels.empty(),
        "'" + labels_file.string() + "' must be a JSON list of strings like \"wall_1_office_1_3\"");
  check(names.is_object(), "'" + names_file.string() + "' must be a JSON object mapping class names to 0..13");
  for (const auto& entry : labels) {
    check(entry.is_string(), "'" + labels_file.string() + "' has a non-string entry");
    const std::string full = entry.get<std::string>();
    const std::string name = full.substr(0, full.find('_'));
    const auto it = names.find(name);
    check(it != names.end() && it->is_number_integer(),
          "'" + names_file.string() + "' has no class id for '" + name + "' (from entry '" + full + "' of '" +
              labels_file.string() + "')");
    // the range is checked on the file's own integer: get<int>() of 2147483648 would wrap to INT_MIN
    // (and minus 1 overflow); an unsigned beyond 2^63 reads as negative here, out of range too
    const long long raw = it->get<long long>();
    check(raw >= 0 && raw <= 254, "'" + names_file.string() + "': class id of '" + name + "' out of range (" +
                                      it->dump() + "; expected 0..254)");
    const int id = static_cast<int>(raw) - 1;  // 0 = <UNK> becomes ignore
    index_to_class_.push_back(id < 0 ? kIgnoreId : id);
    index_to_name_.push_back(name);
  }
  // the reference appends <UNK> past the end of the list
  index_to_class_.push_back(kIgnoreId);
  index_to_name_.push_back("<UNK>");
}

int StanfordLabelMap::class_of_index(int index) const {
  check(index >= 0 && index < static_cast<int>(index_to_class_.size()),
        "Stanford2D3D instance index " + std::to_string(index) + " is past the " +
            std::to_string(index_to_class_.size() - 1) + " entries of '" + (dir_ / "semantic_labels.json").string() + "'");
  return index_to_class_[index];
}

const std::string& StanfordLabelMap::name_of_index(int index) const {
  class_of_index(index);  // range check
  return index_to_name_[index];
}

cv::Mat StanfordLabelMap::decode(const cv::Mat& semantic_bgr, const cv::Mat& image_bgr, const fs::path& file) const {
  check(semantic_bgr.type() == CV_8UC3,
        "Stanford2D3D label '" + file.string() + "' must be an 8-bit RGB PNG (instance index = G*256 + B)");
  check(image_bgr.empty() || (image_bgr.type() == CV_8UC3 && image_bgr.size() == semantic_bgr.size()),
        "Stanford2D3D label '" + file.string() + "' is " + std::to_string(semantic_bgr.cols) + "x" +
            std::to_string(semantic_bgr.rows) + " but its image is " + std::to_string(image_bgr.cols) + "x" +
            std::to_string(image_bgr.rows));
  const int limit = static_cast<int>(index_to_class_.size());
  cv::Mat out(semantic_bgr.size(), CV_32SC1);
  for (int y = 0; y < semantic_bgr.rows; ++y) {
    const cv::Vec3b* s = semantic_bgr.ptr<cv::Vec3b>(y);
    const cv::Vec3b* im = image_bgr.empty() ? nullptr : image_bgr.ptr<cv::Vec3b>(y);
    int32_t* o = out.ptr<int32_t>(y);
    for (int x = 0; x < semantic_bgr.cols; ++x) {
      const cv::Vec3b bgr = s[x];
      if (bgr[2] != 0 || (im && im[x] == cv::Vec3b(0, 0, 0))) {  // R != 0: unknown; black image pixel
        o[x] = kIgnoreId;
        continue;
      }
      const int index = bgr[1] * 256 + bgr[0];  // G*256 + B
      if (index >= limit)
        throw Error("Stanford2D3D label '" + file.string() + "' has instance index " + std::to_string(index) +
                    " at pixel (" + std::to_string(x) + ", " + std::to_string(y) + "); semantic_labels.json in '" +
                    dir_.string() + "' lists only " + std::to_string(limit - 1));
      o[x] = index_to_class_[index];
    }
  }
  return out;
}

cv::Vec3b StanfordLabelMap::colour_of_index(int index) {
  return cv::Vec3b(static_cast<uint8_t>(index % 256), static_cast<uint8_t>(index / 256), 0);  // B, G, R
}

}  // namespace t4t
