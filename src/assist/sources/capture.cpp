// OpenCV capture sources: a live camera and a video file. Both are colour only, so the obstacle
// function is off (a standing fault, said). A camera that goes away is reopened with back-off.
#include <algorithm>
#include <chrono>
#include <thread>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "t4t/assist/source.h"
#include "t4t/core/error.h"

namespace t4t {

namespace {

class CaptureSource : public FrameSource {
 public:
  // camera: index >= 0; video: path
  CaptureSource(int camera_index, std::string path, const AssistSettings& s)
      : camera_(camera_index >= 0), path_(std::move(path)), fps_(s.source_fps) {
    index_arg_ = camera_index;
    bool opened = false;
    try {
      opened = camera_ ? cap_.open(camera_index) : cap_.open(path_);
    } catch (const cv::Exception& e) {
      opened = false;
    }
    if (!opened || !cap_.isOpened()) {
      if (camera_)
        throw Error("camera " + std::to_string(camera_index) +
                    " does not open (no such device, or in use by another program?)");
      throw Error("video '" + path_ + "' does not open (missing, or not a format OpenCV can read)");
    }
    if (!camera_) {
      const double f = cap_.get(cv::CAP_PROP_FPS);
      if (f > 0 && f < 1000) fps_ = f;
      frames_ = static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_COUNT));
    }
    start_ = std::chrono::steady_clock::now();
  }
  std::optional<Frame> next() override {
    Frame f;
    f.index = index_++;
    f.name = std::to_string(f.index);
    cv::Mat bgr;
    bool ok = false;
    try {
      ok = cap_.read(bgr);
    } catch (const cv::Exception& e) {
      ok = false;
    }
    if (camera_) {
      f.t = now();
      if (!ok || bgr.empty()) {
        // A live camera may drop a frame; after a run of failures it is gone: reopen it with
        // back-off (0.25 s doubling to 4 s) for as long as it takes. A camera never ends the stream.
        if (++failures_ >= 10) reopen();
        f.t = now();
        f.error = "camera " + std::to_string(index_arg_) + " frame " + f.name + " could not be read" +
                  (failures_ >= 10 ? " (camera lost; reopening)" : "");
        return f;
      }
      failures_ = 0;
      backoff_s_ = 0.25;
    } else {
      if (!ok || bgr.empty()) return std::nullopt;  // end of the video
      f.t = f.index / fps_;
    }
    if (bgr.type() == CV_8UC1) cv::cvtColor(bgr, f.bgr, cv::COLOR_GRAY2BGR);
    else f.bgr = bgr;
    return f;
  }
  bool has_depth() const override { return false; }
  bool has_timestamps() const override { return !camera_; }  // a video's frame times; a camera: our clock
  std::string describe() const override {
    return camera_ ? "camera (colour only: no obstacle warning)" : "video '" + path_ + "' (colour only)";
  }
  int size() const override { return camera_ ? -1 : frames_; }
  std::optional<double> clock() const override {
    if (!camera_) return std::nullopt;
    return now();
  }

 private:
  double now() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  void reopen() {
    std::this_thread::sleep_for(std::chrono::duration<double>(backoff_s_));
    backoff_s_ = std::min(4.0, backoff_s_ * 2);
    try {
      cap_.release();
      if (cap_.open(index_arg_) && cap_.isOpened()) failures_ = 5;  // a few more tries before the next reopen
    } catch (const cv::Exception&) {
    }
  }
  int index_arg_ = -1;
  double backoff_s_ = 0.25;
  bool camera_;
  std::string path_;
  double fps_;
  cv::VideoCapture cap_;
  int index_ = 0, failures_ = 0, frames_ = -1;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

std::unique_ptr<FrameSource> make_camera_source(int index, const AssistSettings& s) {
  return std::make_unique<CaptureSource>(index, "", s);
}
std::unique_ptr<FrameSource> make_video_source(const std::string& path, const AssistSettings& s) {
  return std::make_unique<CaptureSource>(-1, path, s);
}

}  // namespace t4t
