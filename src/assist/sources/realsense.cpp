// An Intel RealSense camera through librealsense2, built only when CMake finds it
// (T4T_HAVE_REALSENSE). The paper's rig: R200 preset to 60 fps at 320x240, depth valid from 0.5 m;
// depth is aligned to the colour frame and converted with the sensor's own depth units.
#include <algorithm>
#include <chrono>
#include <thread>

#include "t4t/assist/source.h"
#include "t4t/core/error.h"

#ifdef T4T_HAVE_REALSENSE
#include <librealsense2/rs.hpp>
#endif

namespace t4t {

#ifdef T4T_HAVE_REALSENSE
namespace {
class RealSenseSource : public FrameSource {
 public:
  explicit RealSenseSource(const std::string& serial) : align_(RS2_STREAM_COLOR) {
    rs2::config cfg;
    if (!serial.empty()) cfg.enable_device(serial);
    cfg.enable_stream(RS2_STREAM_COLOR, 320, 240, RS2_FORMAT_BGR8, 60);
    cfg.enable_stream(RS2_STREAM_DEPTH, 320, 240, RS2_FORMAT_Z16, 60);
    try {
      cfg_ = cfg;
      auto profile = pipe_.start(cfg);
      auto sensor = profile.get_device().first<rs2::depth_sensor>();
      metres_per_unit_ = sensor.get_depth_scale();
    } catch (const rs2::error& e) {
      throw Error("RealSense camera" + (serial.empty() ? std::string() : " " + serial) +
                  " does not open: " + e.what());
    }
  }
  ~RealSenseSource() override {
    try {
      pipe_.stop();
    } catch (...) {
    }
  }
  std::optional<Frame> next() override {
    Frame f;
    f.index = index_++;
    f.name = std::to_string(f.index);
    f.t = now();  // the host's clock, so that a failed read has a time too
    try {
      rs2::frameset frames = pipe_.wait_for_frames(1000);
      frames = align_.process(frames);
      rs2::video_frame colour = frames.get_color_frame();
      rs2::depth_frame depth = frames.get_depth_frame();
      if (!colour) {
        f.error = "RealSense frame " + f.name + " has no colour";
        return failed(f);
      }
      f.bgr = cv::Mat(colour.get_height(), colour.get_width(), CV_8UC3, const_cast<void*>(colour.get_data())).clone();
      if (depth) {
        cv::Mat raw(depth.get_height(), depth.get_width(), CV_16UC1, const_cast<void*>(depth.get_data()));
        f.depth_m = depth_to_metres(raw, 1.0 / metres_per_unit_);
      } else {
        f.depth_error = "RealSense frame " + f.name + " has no depth";
      }
      failures_ = 0;
      backoff_s_ = 0.25;
    } catch (const rs2::error& e) {
      f.error = "RealSense frame " + f.name + ": " + e.what();
      return failed(f);
    }
    return f;
  }
  std::optional<double> clock() const override { return now(); }
  bool has_depth() const override { return true; }
  double depth_scale() const override { return 1.0 / metres_per_unit_; }
  std::string describe() const override { return "RealSense camera (320x240 at 60 fps)"; }

 private:
  double now() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  // After a run of failed reads the camera is gone (unplugged): restart the pipeline with back-off.
  Frame failed(Frame& f) {
    if (++failures_ >= 5) {
      std::this_thread::sleep_for(std::chrono::duration<double>(backoff_s_));
      backoff_s_ = std::min(4.0, backoff_s_ * 2);
      try {
        pipe_.stop();
      } catch (...) {
      }
      try {
        pipe_.start(cfg_);
        failures_ = 0;
      } catch (const rs2::error&) {
      }
      f.error += " (camera lost; reopening)";
    }
    f.t = now();
    return f;
  }
  rs2::config cfg_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  int failures_ = 0;
  double backoff_s_ = 0.25;
  rs2::pipeline pipe_;
  rs2::align align_;
  double metres_per_unit_ = 0.001;
  int index_ = 0;
};
}  // namespace

std::unique_ptr<FrameSource> make_realsense_source(const std::string& serial, const AssistSettings&) {
  return std::make_unique<RealSenseSource>(serial);
}
#else
std::unique_ptr<FrameSource> make_realsense_source(const std::string&, const AssistSettings&) {
  throw Error("this build has no RealSense support (librealsense2 was not found at build time); "
              "record with the RealSense tools and use tum:DIR or pairs:DIR");
}
#endif

}  // namespace t4t
