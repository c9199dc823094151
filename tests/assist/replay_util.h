#pragma once
// Builds replay sequences (DIR/t, DIR/g, DIR/depth, DIR/frames.txt) for the assistance tests, and
// runs the pipeline over them.
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "t4t/assist/measures.h"
#include "t4t/assist/pipeline.h"
#include "test_util.h"

namespace t4t::testing {

// One synthetic frame: class ids of both heads and depth in millimetres (0 = no measurement).
struct Scene {
  cv::Mat t, g, depth_mm;
  Scene(int width = 90, int height = 60, int general_id = 11 /* wall */, int depth = 3000)
      : t(height, width, CV_8UC1, cv::Scalar(0)),
        g(height, width, CV_8UC1, cv::Scalar(general_id)),
        depth_mm(height, width, CV_16UC1, cv::Scalar(depth)) {}
  int width() const { return t.cols; }
  int height() const { return t.rows; }
  cv::Rect third(int i) const { return cv::Rect(i * width() / 3, 0, (i + 1) * width() / 3 - i * width() / 3, height()); }
  Scene& general(cv::Rect r, int id) { g(r & cv::Rect(0, 0, width(), height())).setTo(id); return *this; }
  Scene& trans(cv::Rect r, int id) { t(r & cv::Rect(0, 0, width(), height())).setTo(id); return *this; }
  Scene& depth(cv::Rect r, int mm) { depth_mm(r & cv::Rect(0, 0, width(), height())).setTo(mm); return *this; }
  Scene& depth_all(int mm) { depth_mm.setTo(mm); return *this; }
  // Floor over the lowest `rows` rows of third i.
  Scene& floor_in_third(int i, int rows) {
    const cv::Rect r = third(i);
    return general(cv::Rect(r.x, height() - rows, r.width, rows), kGeneralFloor);
  }
  Scene& floor_everywhere(int rows) { return general(cv::Rect(0, height() - rows, width(), rows), kGeneralFloor); }
};

class ReplayWriter {
 public:
  explicit ReplayWriter(std::filesystem::path dir, bool with_depth = true) : dir_(std::move(dir)), with_depth_(with_depth) {
    std::filesystem::create_directories(dir_ / "t");
    std::filesystem::create_directories(dir_ / "g");
    if (with_depth_) std::filesystem::create_directories(dir_ / "depth");
  }
  ~ReplayWriter() { finish(); }
  std::string add(const Scene& s, double t) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d", n_++);
    cv::imwrite((dir_ / "t" / (std::string(name) + ".png")).string(), s.t);
    cv::imwrite((dir_ / "g" / (std::string(name) + ".png")).string(), s.g);
    if (with_depth_) cv::imwrite((dir_ / "depth" / (std::string(name) + ".png")).string(), s.depth_mm);
    lines_ += std::string(name) + " " + std::to_string(t) + "\n";
    finish();
    return name;
  }
  // `count` frames at `fps` from t0.
  void add_many(const Scene& s, int count, double fps = 10, double t0 = 0) {
    for (int i = 0; i < count; ++i) add(s, t0 + i / fps);
  }
  // Frames from `t0` to `t1` (exclusive) at `fps`, the scene chosen per time.
  void add_span(const std::function<Scene(double)>& scene_at, double t0, double t1, double fps = 10) {
    const int n = static_cast<int>((t1 - t0) * fps + 0.5);
    for (int i = 0; i < n; ++i) add(scene_at(t0 + i / fps), t0 + i / fps);
  }
  void add_line(const std::string& line) { lines_ += line + "\n"; finish(); }
  void finish() { std::ofstream(dir_ / "frames.txt") << lines_; }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  bool with_depth_;
  std::string lines_;
  int n_ = 0;
};

// Paper settings without the early warning, so that cycle edges are tested alone.
inline AssistSettings cycle_settings() {
  AssistSettings s;
  s.obstacle_early_frames = 0;  // the paper's rules: messages only at cycle ends
  s.transparency_early_frames = 0;
  return s;
}

inline AssistSummary run_replay(const std::filesystem::path& dir, const AssistSettings& s,
                                std::vector<UserCommand> commands = {}, const std::string& events = "",
                                const std::string& view = "off") {
  AssistOptions o;
  o.source = "replay:" + dir.string();
  o.settings = s;
  o.commands = std::move(commands);
  o.events_path = events;
  o.view = view;
  o.speech = "off";
  o.haptic = "log";
  return run_assist(o, nullptr);
}

inline std::vector<Message> of_function(const AssistSummary& s, AssistFunction f) {
  std::vector<Message> out;
  for (const auto& m : s.messages)
    if (m.function == f) out.push_back(m);
  return out;
}

inline std::string texts(const AssistSummary& s) {
  std::string out;
  for (const auto& m : s.messages)
    out += std::to_string(m.t).substr(0, 4) + " " + function_name(m.function) + ": " + m.text + "\n";
  return out;
}

}  // namespace t4t::testing
