#include "t4t/assist/view.h"

#include <cstdio>
#include <cstdlib>

#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <spdlog/spdlog.h>

#include "t4t/core/error.h"
#include "t4t/core/fs.h"
#include "t4t/core/image_io.h"
#include "t4t/data/classes.h"

namespace t4t {

namespace {

std::vector<cv::Vec3b> bgr_palette(const std::string& set) {
  std::vector<cv::Vec3b> out;
  for (const auto& rgb : class_set(set).palette_rgb) out.emplace_back(rgb[2], rgb[1], rgb[0]);
  return out;
}

void put_text(cv::Mat& img, const std::string& text, cv::Point at, double scale, cv::Scalar colour) {
  // dark outline first: readable on any background
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

cv::Mat base_image(const cv::Mat& bgr, cv::Size size) {
  if (!bgr.empty()) return bgr.clone();
  return cv::Mat(size, CV_8UC3, cv::Scalar(64, 64, 64));
}

// The augmented-reality panel: general classes lightly, transparent objects strongly on top.
cv::Mat overlay_panel(const cv::Mat& bgr, const FrameSegmentation& masks) {
  cv::Mat out = base_image(bgr, masks.general.size());
  static const auto gpal = bgr_palette("stanford2d3d"), tpal = bgr_palette("trans10k");
  for (int y = 0; y < out.rows; ++y) {
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    const uint8_t* g = masks.general.ptr<uint8_t>(y);
    const uint8_t* t = masks.transparency.ptr<uint8_t>(y);
    for (int x = 0; x < out.cols; ++x) {
      if (g[x] < gpal.size())
        for (int c = 0; c < 3; ++c) o[x][c] = static_cast<uint8_t>(0.65 * o[x][c] + 0.35 * gpal[g[x]][c]);
      if (t[x] > 0 && t[x] < tpal.size())
        for (int c = 0; c < 3; ++c) o[x][c] = static_cast<uint8_t>(0.4 * o[x][c] + 0.6 * tpal[t[x]][c]);
    }
  }
  return out;
}

int text_scale_height(int rows) { return std::max(1, rows / 240); }

cv::Mat walkable_panel(const cv::Mat& bgr, const FrameSegmentation& masks, const FrameMeasures& m,
                       const AssistSettings& s) {
  cv::Mat out = base_image(bgr, masks.general.size()) * 0.4;
  out.setTo(cv::Scalar(0, 200, 0), masks.general == kGeneralFloor);
  const int W = out.cols, H = out.rows;
  const double scale = 0.4 * text_scale_height(H);
  for (int i = 0; i < kNumThirds; ++i) {
    const int x0 = i * W / 3, x1 = (i + 1) * W / 3;
    if (i > 0) cv::line(out, {x0, 0}, {x0, H - 1}, cv::Scalar(255, 255, 255), 1);
    const bool walkable = m.walkable[i] > s.walkable;
    const bool blocked = m.stuff_in_third(i) > s.walkable_block_transparent;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", m.walkable[i]);
    const cv::Scalar colour = blocked ? cv::Scalar(255, 0, 255) : walkable ? cv::Scalar(0, 255, 0) : cv::Scalar(200, 200, 200);
    put_text(out, buf, {x0 + 3, std::max(12, H / 12)}, scale, colour);
    if (blocked) put_text(out, "glass", {x0 + 3, std::max(24, H / 6)}, scale, colour);
    (void)x1;
  }
  return out;
}

cv::Mat obstacle_panel(const cv::Mat& depth_m, const FrameSegmentation& masks, const AssistSettings& s) {
  const cv::Size size = masks.general.size();
  cv::Mat out(size, CV_8UC3, cv::Scalar(40, 40, 40));
  if (depth_m.empty()) {
    put_text(out, "no depth", {4, std::max(14, size.height / 2)}, 0.4 * text_scale_height(size.height),
             cv::Scalar(255, 255, 255));
    return out;
  }
  for (int y = 0; y < size.height; ++y) {
    const float* d = depth_m.ptr<float>(y);
    const uint8_t* g = masks.general.ptr<uint8_t>(y);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < size.width; ++x) {
      if (!(d[x] > 0)) o[x] = {120, 40, 0};  // no measurement: dark blue, never "close"
      else if (s.obstacle_exclude_path && g[x] == kGeneralFloor) o[x] = {0, 80, 0};
      else if (d[x] < s.obstacle_m) o[x] = {0, 0, 255};  // nearer than theta_obstacle
      else {
        const uint8_t v = static_cast<uint8_t>(std::clamp(255.0 - 40.0 * d[x], 40.0, 220.0));  // near = bright
        o[x] = {v, v, v};
      }
    }
  }
  return out;
}

}  // namespace

cv::Mat render_view(const cv::Mat& bgr, const FrameSegmentation& masks, const cv::Mat& depth_m,
                    const FrameMeasures& measures, const AssistSettings& settings, const std::string& last_message) {
  check(!masks.general.empty() && masks.general.size() == masks.transparency.size(),
        "render_view: both masks are needed, of one size");
  const cv::Size size = masks.general.size();
  cv::Mat colour = bgr;
  if (!colour.empty() && colour.size() != size) cv::resize(bgr, colour, size);
  const int bar = std::max(20, 14 * text_scale_height(size.height) + 8);
  cv::Mat view(size.height + bar, size.width * 3, CV_8UC3, cv::Scalar(0, 0, 0));
  overlay_panel(colour, masks).copyTo(view(cv::Rect(0, 0, size.width, size.height)));
  walkable_panel(colour, masks, measures, settings).copyTo(view(cv::Rect(size.width, 0, size.width, size.height)));
  obstacle_panel(depth_m, masks, settings).copyTo(view(cv::Rect(2 * size.width, 0, size.width, size.height)));
  char depth_text[64] = "depth: none";
  if (measures.obstacle_depth_m) std::snprintf(depth_text, sizeof depth_text, "depth %.2f m", *measures.obstacle_depth_m);
  const std::string line = std::string(depth_text) + (last_message.empty() ? "" : "  |  " + last_message);
  put_text(view, line, {4, size.height + bar - 6}, 0.4 * text_scale_height(size.height), cv::Scalar(255, 255, 255));
  return view;
}

bool display_available() {
  const char* x = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  return (x && *x) || (w && *w);
}

namespace {

class WindowView : public ViewSink {
 public:
  WindowView() {
    if (!display_available()) throw Error("--view window: no display here (DISPLAY is not set); use DIR or FILE.mp4");
  }
  ~WindowView() override {
    try {
      cv::destroyWindow(kName);
    } catch (...) {
    }
  }
  void show(const cv::Mat& view, int) override {
    cv::imshow(kName, view);
    cv::waitKey(1);
  }
  std::string describe() const override { return "window"; }

 private:
  static constexpr const char* kName = "t4t assist";
};

// Written to FILE.tmp.EXT and renamed to FILE when the stream ends, so an interrupted run never
// leaves a broken video under the final name.
class VideoView : public ViewSink {
 public:
  VideoView(fs::path path, double fps) : path_(std::move(path)), fps_(fps > 0 ? fps : 10) {
    if (path_.has_parent_path()) ensure_directory(path_.parent_path());
    tmp_ = path_.parent_path() / (path_.stem().string() + ".tmp" + path_.extension().string());
  }
  ~VideoView() override {
    if (!writer_.isOpened()) return;
    writer_.release();
    std::error_code ec;
    fs::rename(tmp_, path_, ec);
    if (ec) spdlog::error("cannot write the view video '{}': {}", path_.string(), ec.message());
  }
  void show(const cv::Mat& view, int) override {
    if (!writer_.isOpened()) {
      const std::string ext = path_.extension().string();
      const int fourcc = ext == ".avi" ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G') : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
      size_ = view.size();
      if (!writer_.open(tmp_.string(), fourcc, fps_, size_))
        throw Error("cannot write the view video '" + path_.string() + "' (no encoder for " + ext + "? try .avi)");
    }
    if (view.size() != size_) {
      cv::Mat resized;
      cv::resize(view, resized, size_);
      writer_.write(resized);
    } else {
      writer_.write(view);
    }
  }
  std::string describe() const override { return "video '" + path_.string() + "'"; }

 private:
  fs::path path_, tmp_;
  double fps_;
  cv::VideoWriter writer_;
  cv::Size size_;
};

class PngFolderView : public ViewSink {
 public:
  explicit PngFolderView(fs::path dir) : dir_(std::move(dir)) { ensure_directory(dir_); }
  void show(const cv::Mat& view, int frame_index) override {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", frame_index);
    write_image(dir_ / name, view);
  }
  std::string describe() const override { return "PNG files in '" + dir_.string() + "'"; }

 private:
  fs::path dir_;
};

}  // namespace

std::unique_ptr<ViewSink> make_view_sink(const std::string& spec, double fps) {
  if (spec.empty() || spec == "off") return nullptr;
  if (spec == "window") return std::make_unique<WindowView>();
  const fs::path p(spec);
  std::error_code ec;
  if (fs::is_directory(p, ec)) return std::make_unique<PngFolderView>(p);
  std::string ext = p.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".mp4" || ext == ".avi") return std::make_unique<VideoView>(p, fps);
  if (!ext.empty())
    throw Error("--view: '" + spec + "' is neither window, a folder, nor a .mp4/.avi file");
  return std::make_unique<PngFolderView>(p);
}

}  // namespace t4t
