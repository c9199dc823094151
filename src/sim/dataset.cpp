// Generated datasets in the Trans10K-v2 and Stanford2D3D layouts.
#include "t4t/sim/dataset.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "t4t/core/error.h"
#include "t4t/core/image_io.h"
#include "t4t/core/paths.h"
#include "t4t/data/classes.h"
#include "t4t/sim/builder.h"
#include "t4t/sim/walk.h"
#include "t4t/sim/world.h"

namespace t4t::sim {

RenderedFrame render_dataset_walk_view(uint64_t seed, uint64_t index, int height, int width, Appearance appearance,
                                       int threads) {
  const uint64_t walk_index = kDatasetWalkFirst + index;
  Walk walk = generate_walk(seed, walk_index, kDatasetWalkFrames, 10.0, height, width);
  Rng rng = Rng::for_scene(seed, kWalkIndexBase + walk_index, 5);
  const int i = rng.integer(0, static_cast<int>(walk.frames.size()) - 1);
  if (appearance == Appearance::wide) {
    Rng wide = Rng::for_scene(seed, kWalkIndexBase + walk_index, 4);
    widen_appearance(walk.scene, walk.render, walk.frames[static_cast<size_t>(i)].camera.position, wide);
  }
  return render_walk_frame(walk, i, threads);
}

std::string sim_image_name(uint64_t seed, uint64_t index) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "sim_%llu_%07llu", static_cast<unsigned long long>(seed),
                static_cast<unsigned long long>(index));
  return buf;
}

StanfordEncoder::StanfordEncoder(const fs::path& dir) {
  const fs::path labels_path = dir / "semantic_labels.json", names_path = dir / "name2label.json";
  nlohmann::json labels, names;
  try {
    labels = nlohmann::json::parse(read_file(labels_path));
    names = nlohmann::json::parse(read_file(names_path));
  } catch (const nlohmann::json::exception& e) {
    throw Error("cannot parse the Stanford2D3D label maps in '" + dir.string() + "': " + e.what());
  }
  check(labels.is_array(), "'" + labels_path.string() + "' is not a JSON list of label names");
  check(names.is_object(), "'" + names_path.string() + "' is not a JSON object of class names");
  index_of_class_.assign(13, -1);
  for (size_t i = 0; i < labels.size(); ++i) {
    if (!labels[i].is_string()) continue;
    const std::string entry = labels[i].get<std::string>();
    const std::string cls = entry.substr(0, entry.find('_'));
    if (!names.contains(cls) || !names[cls].is_number_integer()) continue;
    const int id = names[cls].get<int>() - 1;  // 0 = <UNK>
    if (id >= 0 && id < 13 && index_of_class_[id] < 0 && i < 65536) index_of_class_[id] = static_cast<int>(i);
  }
  for (int c = 0; c < 13; ++c)
    check(index_of_class_[c] >= 0, "the Stanford2D3D label maps in '" + dir.string() + "' have no entry for class '" +
                                       class_set("stanford2d3d").class_names[c] + "'");
}

cv::Mat StanfordEncoder::encode(const cv::Mat& ids) const {
  cv::Mat out(ids.size(), CV_8UC3);
  for (int y = 0; y < ids.rows; ++y) {
    const uint8_t* in = ids.ptr<uint8_t>(y);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < ids.cols; ++x) {
      const int index = in[x] < 13 ? index_of_class_[in[x]] : 0;
      o[x] = cv::Vec3b(static_cast<uint8_t>(index & 255), static_cast<uint8_t>(index >> 8), 0);  // B, G, R
    }
  }
  return out;
}

bool is_room_view(double room_views, uint64_t i) {
  if (room_views <= 0.0) return false;
  if (room_views >= 1.0) return true;
  return std::floor(static_cast<double>(i + 1) * room_views) > std::floor(static_cast<double>(i) * room_views);
}

std::vector<int> select_preferred(const std::vector<bool>& shows_preferred, int keep) {
  std::vector<int> preferred, others;
  for (int i = 0; i < static_cast<int>(shows_preferred.size()); ++i) (shows_preferred[i] ? preferred : others).push_back(i);
  std::vector<int> kept(preferred.begin(), preferred.begin() + std::min<int>(keep, static_cast<int>(preferred.size())));
  for (size_t k = 0; k < others.size() && static_cast<int>(kept.size()) < keep; ++k) kept.push_back(others[k]);
  std::sort(kept.begin(), kept.end());
  return kept;
}

namespace {
bool shows_any(const cv::Mat& ids, const std::vector<int>& classes) {
  bool present[256] = {false};
  for (int c : classes) present[c & 255] = true;
  for (int y = 0; y < ids.rows; ++y) {
    const uint8_t* p = ids.ptr<uint8_t>(y);
    for (int x = 0; x < ids.cols; ++x)
      if (present[p[x]]) return true;
  }
  return false;
}

// with a selection the train split renders every candidate, then removes the ones not kept
int rendered_train_images(const DatasetOptions& o) { return o.prefer_classes.empty() ? o.train : o.candidates; }
}  // namespace

int rendered_images(const DatasetOptions& o) { return rendered_train_images(o) + o.val + o.test; }

void write_dataset(const DatasetOptions& o) {
  const bool trans10k = o.format == "trans10k";
  check(trans10k || o.format == "stanford2d3d",
        "--format: '" + o.format + "' is not a generated dataset format; expected trans10k or stanford2d3d");
  check(!o.out.empty(), "--out: an output folder is needed");
  check(o.train >= 0 && o.val >= 0 && o.test >= 0, "split sizes must be >= 0");
  check(o.train < static_cast<int>(kSplitIndexStride) && o.val < static_cast<int>(kSplitIndexStride) &&
            o.test < static_cast<int>(kSplitIndexStride),
        "split sizes must be below 1000000");
  check(o.height >= 8 && o.width >= 8 && o.height <= 4096 && o.width <= 4096,
        "--size: " + std::to_string(o.height) + "x" + std::to_string(o.width) + " is outside 8..4096");
  check(o.room_views >= 0.0 && o.room_views <= 1.0,
        "--room-views: " + std::to_string(o.room_views) + " is not a fraction; expected 0..1");
  check(o.walk_views >= 0.0 && o.walk_views <= 1.0,
        "--walk-views: " + std::to_string(o.walk_views) + " is not a fraction; expected 0..1");
  check(trans10k || o.room_views == 0.0, "--room-views applies to --format trans10k only (stanford2d3d images are all room views)");
  const bool select = !o.prefer_classes.empty();
  check(trans10k || !select, "--prefer applies to --format trans10k only");
  for (int c : o.prefer_classes)
    check(c > 0 && c < 12, "--prefer: class id " + std::to_string(c) + " is not a transparent Trans10K-v2 class; expected 1..11");
  check(!select || (o.candidates >= o.train && o.candidates < static_cast<int>(kSplitIndexStride)),
        "--candidates: " + std::to_string(o.candidates) + " must be at least --train (" + std::to_string(o.train) +
            ") and below 1000000 when --prefer is given");
  check(select || o.candidates == 0, "--candidates needs --prefer (the classes whose scenes are kept first)");
  std::unique_ptr<StanfordEncoder> encoder;
  if (!trans10k)
    encoder = std::make_unique<StanfordEncoder>(o.stanford_label_maps_dir.empty() ? stanford_label_maps_dir() : o.stanford_label_maps_dir);
  const std::vector<cv::Vec3b>& palette = class_set("trans10k").palette_rgb;
  const int counts[3] = {rendered_train_images(o), o.val, o.test};
  const char* trans_split_dirs[3] = {"train", "validation", "test"};
  const char* train_areas[5] = {"area_1", "area_2", "area_3", "area_4", "area_6"};
  const int total = rendered_images(o);
  std::vector<bool> shows_preferred;
  ensure_directory(o.out);
  int done = 0;
  for (int split = 0; split < 3; ++split) {
    for (int i = 0; i < counts[split]; ++i) {
      const uint64_t index = static_cast<uint64_t>(split) * kSplitIndexStride + static_cast<uint64_t>(i);
      const bool walk = is_room_view(o.walk_views, static_cast<uint64_t>(i));
      const bool room = !trans10k || is_room_view(o.room_views, static_cast<uint64_t>(i));
      const RenderedFrame frame =
          walk ? render_dataset_walk_view(o.seed, index, o.height, o.width, o.appearance, o.threads)
               : render_view(generate_view(o.seed, index, room ? ViewStyle::room : ViewStyle::closeup, o.height,
                                           o.width, -1, o.appearance),
                             o.threads);
      const std::string name = sim_image_name(o.seed, index);
      if (trans10k) {
        const fs::path dir = o.out / trans_split_dirs[split];
        ensure_directory(dir / "images");
        ensure_directory(dir / "masks_12");
        write_image(dir / "images" / (name + ".jpg"), frame.bgr);
        write_palette_png(dir / "masks_12" / (name + "_mask.png"), frame.trans_ids, palette);
        if (select && split == 0) shows_preferred.push_back(shows_any(frame.trans_ids, o.prefer_classes));
      } else {
        const std::string area = split == 0 ? train_areas[i % 5] : (split == 1 ? "area_5a" : "area_5b");
        const fs::path dir = o.out / area / "data";
        ensure_directory(dir / "rgb");
        ensure_directory(dir / "semantic");
        write_image(dir / "rgb" / (name + "_rgb.png"), frame.bgr);
        write_image(dir / "semantic" / (name + "_semantic.png"), encoder->encode(frame.general_ids));
      }
      ++done;
      if (o.progress) o.progress(done, total);
    }
  }
  int preferred_kept = 0;
  if (select) {
    const std::vector<int> kept = select_preferred(shows_preferred, o.train);
    std::vector<bool> keep(shows_preferred.size(), false);
    for (int i : kept) {
      keep[static_cast<size_t>(i)] = true;
      preferred_kept += shows_preferred[static_cast<size_t>(i)] ? 1 : 0;
    }
    const fs::path dir = o.out / "train";
    for (size_t i = 0; i < keep.size(); ++i) {
      if (keep[i]) continue;
      const std::string name = sim_image_name(o.seed, i);
      fs::remove(dir / "images" / (name + ".jpg"));
      fs::remove(dir / "masks_12" / (name + "_mask.png"));
    }
  }
  nlohmann::json info = {
      {"generator", "t4t sim dataset"},
      {"format", o.format},
      {"seed", o.seed},
      {"size", {o.height, o.width}},
      {"splits", {{"train", o.train}, {"validation", o.val}, {"test", o.test}}},
      {"room_views", trans10k ? o.room_views : 1.0},
      {"walk_views", o.walk_views},
      {"appearance", appearance_name(o.appearance)},
      {"scene_index_ranges", "train [0, 1e6), validation [1e6, 2e6), test [2e6, 3e6): never the same world"},
      {"labels", trans10k ? "masks_12: Trans10K-v2 ids 0..11 (255 = ignore)"
                          : "semantic: G*256+B = index into semantic_labels.json; class via name2label.json"},
      {"general_label_of_glass", "glass door -> door, window -> window, glass wall -> wall, shelf -> bookcase, "
                                 "jar/tank, freezer, eyeglass, cup, bowl, bottle, storage box -> clutter"}};
  if (select) {
    std::vector<std::string> names;
    for (int c : o.prefer_classes) names.push_back(class_set("trans10k").class_names[static_cast<size_t>(c)]);
    info["train_selection"] = {{"candidates", o.candidates},
                               {"prefer", names},
                               {"kept_showing_preferred", preferred_kept},
                               {"rule", "every candidate scene showing a preferred class first, then the others, "
                                        "each in scene order; kept images keep their scene's name"}};
  }
  write_file_atomically(o.out / (trans10k ? "sim_trans10k.json" : "sim_stanford2d3d.json"), info.dump(2) + "\n");
}

}  // namespace t4t::sim
