// File-based sources: replay (masks instead of a network), TUM RGB-D, folder of colour/depth pairs.
#include <nlohmann/json.hpp>
#include <algorithm>
#include <cmath>
#include <map>

#include <opencv2/imgcodecs.hpp>

#include "assist/sources/common.h"
#include "t4t/assist/source.h"
#include "t4t/core/error.h"
#include "t4t/core/image_io.h"

namespace t4t {

namespace {

bool is_dir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}
bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

// Runs `read` and turns any error into the frame's error message: a bad frame never ends the stream.
template <typename F>
void guarded(Frame& frame, F&& read) {
  try {
    read();
  } catch (const Error& e) {
    frame.error = e.what();
  } catch (const cv::Exception& e) {
    frame.error = "frame " + frame.name + ": " + e.what();
  }
  if (!frame.ok()) {  // nothing of a failed frame may be used
    frame.bgr.release();
    frame.depth_m.release();
    frame.masks.reset();
  }
}

// Depth alone failing keeps the frame: glass, path and objects come from colour (or masks).
template <typename F>
void guarded_depth(Frame& frame, F&& read) {
  try {
    read();
  } catch (const Error& e) {
    frame.depth_error = e.what();
  } catch (const cv::Exception& e) {
    frame.depth_error = "frame " + frame.name + ": depth: " + e.what();
  }
  if (!frame.depth_error.empty()) frame.depth_m.release();
}

cv::Mat read_ids(const fs::path& path, int num_classes) {
  cv::Mat ids = read_label_png(path);
  if (ids.type() == CV_16UC1) {
    double max_v = 0;
    cv::minMaxLoc(ids, nullptr, &max_v);
    if (max_v > 255) throw Error("mask '" + path.string() + "' holds values above 255; expected class ids");
    ids.convertTo(ids, CV_8U);
  }
  if (ids.type() != CV_8UC1) throw Error("mask '" + path.string() + "' is not a single-channel class-id image");
  (void)num_classes;  // ids outside the head's range count as nothing (see measure_frame)
  return ids;
}

// ---------------------------------------------------------------------------------------------
class ReplaySource : public FrameSource {
 public:
  ReplaySource(fs::path dir, const AssistSettings& s) : dir_(std::move(dir)) {
    if (!is_dir(dir_)) throw Error("replay source: folder not found: '" + dir_.string() + "'");
    const fs::path list = dir_ / "frames.txt";
    if (!is_file(list))
      throw Error("replay source: '" + list.string() + "' not found (one line 'NNNNNN SECONDS' per frame)");
    frames_ = detail::read_name_time_list(list);
    for (const char* sub : {"t", "g"})
      if (!is_dir(dir_ / sub))
        throw Error("replay source: folder '" + (dir_ / sub).string() + "' not found (" +
                    (std::string(sub) == "t" ? "transparency masks" : "general masks") + ", NNNNNN.png)");
    has_depth_ = is_dir(dir_ / "depth");
    for (const char* sub : {"rgb", "color", "colour"})
      if (is_dir(dir_ / sub)) { colour_dir_ = dir_ / sub; break; }
    scale_ = s.depth_scale > 0 ? s.depth_scale : 1000.0;
  }
  std::optional<Frame> next() override {
    if (pos_ >= frames_.size()) return std::nullopt;
    // not a structured binding: the lambdas below capture them (C++17 compilers such as clang 14 refuse that)
    const std::string& name = frames_[pos_].first;
    const double t = frames_[pos_].second;
    Frame f;
    f.index = static_cast<int>(pos_++);
    f.name = name;
    f.t = t;
    guarded(f, [&] {
      FrameSegmentation seg;
      seg.transparency = read_ids(dir_ / "t" / (name + ".png"), 12);
      seg.general = read_ids(dir_ / "g" / (name + ".png"), 13);
      detail::check_same_size(seg.transparency, "transparency mask " + name, seg.general, "general mask " + name);
      if (has_depth_)
        guarded_depth(f, [&] {
          f.depth_m = detail::read_depth_metres(dir_ / "depth" / (name + ".png"), scale_);
          detail::check_same_size(f.depth_m, "depth " + name, seg.transparency, "the masks");
        });
      if (!colour_dir_.empty()) {
        const fs::path c = colour_dir_ / (name + ".png");
        if (is_file(c)) {
          f.bgr = detail::read_colour(c);
          detail::check_same_size(f.bgr, "colour " + name, seg.transparency, "the masks");
        }
      }
      f.masks = std::move(seg);
    });
    return f;
  }
  bool has_depth() const override { return has_depth_; }
  bool has_masks() const override { return true; }
  double depth_scale() const override { return has_depth_ ? scale_ : 0; }
  std::string describe() const override {
    return "replay '" + dir_.string() + "' (" + std::to_string(frames_.size()) + " frames, " +
           (has_depth_ ? "depth /" + std::to_string(static_cast<int>(scale_)) + " per metre" : "no depth") + ")";
  }
  int size() const override { return static_cast<int>(frames_.size()); }

 private:
  fs::path dir_, colour_dir_;
  std::vector<std::pair<std::string, double>> frames_;
  bool has_depth_ = false;
  double scale_ = 1000;
  size_t pos_ = 0;
};

// ---------------------------------------------------------------------------------------------
class TumSource : public FrameSource {
 public:
  TumSource(fs::path dir, const AssistSettings& s) : dir_(std::move(dir)), max_dt_(s.tum_max_difference_s) {
    if (!is_dir(dir_)) throw Error("tum source: folder not found: '" + dir_.string() + "'");
    rgb_ = detail::read_tum_list(dir_ / "rgb.txt");
    depth_ = detail::read_tum_list(dir_ / "depth.txt");
    std::sort(depth_.begin(), depth_.end());
    scale_ = s.depth_scale > 0 ? s.depth_scale : 5000.0;  // TUM RGB-D stores depth * 5000
    // walks written by `t4t sim walk` store millimetres and say so in walk.json
    if (s.depth_scale <= 0 && fs::exists(dir_ / "walk.json")) {
      try {
        const auto j = nlohmann::json::parse(read_file(dir_ / "walk.json"));
        if (j.contains("depth_scale") && j["depth_scale"].is_number() && j["depth_scale"].get<double>() > 0)
          scale_ = j["depth_scale"].get<double>();
      } catch (const std::exception& e) {
        throw Error("tum source: cannot read '" + (dir_ / "walk.json").string() + "': " + e.what());
      }
    }
  }
  std::optional<Frame> next() override {
    if (pos_ >= rgb_.size()) return std::nullopt;
    const double t = rgb_[pos_].first;  // not a structured binding: captured below
    const std::string& file = rgb_[pos_].second;
    Frame f;
    f.index = static_cast<int>(pos_++);
    f.name = fs::path(file).stem().string();
    f.t = t;
    guarded(f, [&] {
      // nearest depth timestamp (TUM's associate.py, max difference 0.02 s by default)
      auto it = std::lower_bound(depth_.begin(), depth_.end(), std::make_pair(t, std::string()));
      const std::pair<double, std::string>* best = nullptr;
      if (it != depth_.end()) best = &*it;
      if (it != depth_.begin() && (!best || std::fabs(std::prev(it)->first - t) <= std::fabs(best->first - t)))
        best = &*std::prev(it);
      f.bgr = detail::read_colour(dir_ / file);
      guarded_depth(f, [&] {
        if (!best || std::fabs(best->first - t) > max_dt_)
          throw Error("tum frame " + f.name + ": no depth image within " + std::to_string(max_dt_) +
                      " s of colour timestamp " + std::to_string(t));
        f.depth_m = detail::read_depth_metres(dir_ / best->second, scale_);
        detail::check_same_size(f.depth_m, "depth '" + best->second + "'", f.bgr, "colour '" + file + "'");
      });
    });
    return f;
  }
  bool has_depth() const override { return true; }
  double depth_scale() const override { return scale_; }
  std::string describe() const override {
    return "TUM RGB-D '" + dir_.string() + "' (" + std::to_string(rgb_.size()) + " colour frames, depth /" +
           std::to_string(static_cast<int>(scale_)) + " per metre)";
  }
  int size() const override { return static_cast<int>(rgb_.size()); }

 private:
  fs::path dir_;
  double max_dt_;
  std::vector<std::pair<double, std::string>> rgb_, depth_;
  double scale_ = 5000;
  size_t pos_ = 0;
};

// ---------------------------------------------------------------------------------------------
class PairsSource : public FrameSource {
 public:
  PairsSource(fs::path dir, const AssistSettings& s) : dir_(std::move(dir)), fps_(s.source_fps) {
    if (!is_dir(dir_)) throw Error("pairs source: folder not found: '" + dir_.string() + "'");
    scale_ = s.depth_scale > 0 ? s.depth_scale : 1000.0;
    fs::path colour_dir;
    for (const char* sub : {"color", "colour", "rgb"})
      if (is_dir(dir_ / sub)) { colour_dir = dir_ / sub; break; }
    if (!colour_dir.empty()) {
      if (!is_dir(dir_ / "depth"))
        throw Error("pairs source: '" + (dir_ / "depth").string() + "' not found beside '" + colour_dir.string() + "'");
      for (const auto& p : list_files(colour_dir, {".png", ".jpg", ".jpeg"}))
        pairs_.push_back({p.stem().string(), p, dir_ / "depth" / (p.stem().string() + ".png")});
    } else {
      // flat layout: NAME_color.png + NAME_depth.png
      for (const auto& p : list_files(dir_, {".png", ".jpg", ".jpeg"})) {
        const std::string stem = p.stem().string();
        const std::string suffix = "_color";
        if (stem.size() > suffix.size() && stem.compare(stem.size() - suffix.size(), suffix.size(), suffix) == 0) {
          const std::string name = stem.substr(0, stem.size() - suffix.size());
          pairs_.push_back({name, p, dir_ / (name + "_depth.png")});
        }
      }
    }
    if (pairs_.empty())
      throw Error("pairs source: no colour images in '" + dir_.string() +
                  "' (expected color/NAME.png + depth/NAME.png, or NAME_color.png + NAME_depth.png)");
    if (is_file(dir_ / "frames.txt")) {
      for (const auto& [name, t] : detail::read_name_time_list(dir_ / "frames.txt")) times_[name] = t;
      has_times_ = true;
    }
  }
  std::optional<Frame> next() override {
    if (pos_ >= pairs_.size()) return std::nullopt;
    const Pair& p = pairs_[pos_];
    Frame f;
    f.index = static_cast<int>(pos_++);
    f.name = p.name;
    f.t = f.index / fps_;
    guarded(f, [&] {
      if (has_times_) {
        auto it = times_.find(p.name);
        if (it == times_.end()) throw Error("pairs frame " + p.name + ": no line for it in frames.txt");
        f.t = it->second;
      }
      f.bgr = detail::read_colour(p.colour);
      guarded_depth(f, [&] {
        f.depth_m = detail::read_depth_metres(p.depth, scale_);
        detail::check_same_size(f.depth_m, "depth '" + p.depth.string() + "'", f.bgr,
                                "colour '" + p.colour.string() + "'");
      });
    });
    return f;
  }
  bool has_depth() const override { return true; }
  bool has_timestamps() const override { return has_times_; }
  double depth_scale() const override { return scale_; }
  std::string describe() const override {
    return "colour/depth pairs '" + dir_.string() + "' (" + std::to_string(pairs_.size()) + " frames, depth /" +
           std::to_string(static_cast<int>(scale_)) + " per metre)";
  }
  int size() const override { return static_cast<int>(pairs_.size()); }

 private:
  struct Pair {
    std::string name;
    fs::path colour, depth;
  };
  fs::path dir_;
  double fps_;
  double scale_ = 1000;
  std::vector<Pair> pairs_;
  std::map<std::string, double> times_;
  bool has_times_ = false;
  size_t pos_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> make_replay_source(const fs::path& dir, const AssistSettings& s) {
  return std::make_unique<ReplaySource>(dir, s);
}
std::unique_ptr<FrameSource> make_tum_source(const fs::path& dir, const AssistSettings& s) {
  return std::make_unique<TumSource>(dir, s);
}
std::unique_ptr<FrameSource> make_pairs_source(const fs::path& dir, const AssistSettings& s) {
  return std::make_unique<PairsSource>(dir, s);
}

}  // namespace t4t
