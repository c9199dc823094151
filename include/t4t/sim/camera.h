#pragma once
// A small-sensor camera's degradation of the rendered walk frames (`t4t sim walk --camera`,
// `t4t sim-bench --camera`): what a head-mounted webcam does to a frame beyond the renderer's own mild
// noise and blur. Frame by frame, in this order:
//   1. auto exposure with lag: the gain that would bring the frame's mean linear brightness to
//      `target_mean` is approached in log gain with the time constant `ae_time_s`, within
//      [min_gain, max_gain]; a walker entering a dark corridor sees dark frames for a while, one
//      stepping into a bright room overexposed ones, and a scene darker than max_gain allows stays dark;
//   2. exposure time: longer in the dark, exposure_s = clamp(base_exposure_s * gain, .., max_exposure_s),
//      the rest of the gain analogue;
//   3. motion blur from the walker: a horizontal streak of yaw rate x exposure x focal length pixels
//      (turning), a zoom streak of speed x exposure / `blur_depth_m` of the radius (walking forward) and
//      a vertical one from the head's bob;
//   4. sensor noise that grows in the dark: Poisson-Gaussian in linear light, variance
//      shot * a * x + (read * a)^2 with a the analogue gain (it amplifies both);
//   5. 8-bit sRGB, then MJPEG compression at `jpeg_quality` (a webcam's USB stream).
// Deterministic by `seed` and the frame order.
#include <cstdint>
#include <opencv2/core.hpp>
#include <random>

namespace t4t::sim {

struct CameraSensorOptions {
  bool enabled = false;
  double target_mean = 0.18;       // auto exposure's target: mean linear brightness (middle grey)
  double ae_time_s = 0.5;          // auto exposure's time constant (log gain), seconds
  double min_gain = 0.25, max_gain = 16.0;
  double base_exposure_s = 1.0 / 120;  // exposure time at gain 1
  double max_exposure_s = 1.0 / 30;
  double shot = 0.0012;            // shot-noise variance per unit linear signal at gain 1
  double read = 0.004;             // read-noise std (linear) at gain 1
  double blur_depth_m = 2.5;       // typical depth of the scene for the zoom blur of walking forward
  double bob_px_per_mps = 1.5;     // vertical streak per m/s of walking speed (head bob), pixels
  int jpeg_quality = 60;           // MJPEG quality (0: no compression)
  uint64_t seed = 0;
};

// How a frame was taken (for logs and tests).
struct CameraFrameInfo {
  double gain = 1;          // total gain applied (exposure time x analogue gain, relative to base)
  double exposure_s = 0;    // exposure time
  double analog_gain = 1;   // the part of the gain that amplifies noise
  double blur_px = 0;       // longest streak in pixels
  double noise_std = 0;     // noise std at the frame's mean brightness (linear, after gain)
};

// The camera's state across the frames of one walk.
class CameraSensor {
 public:
  explicit CameraSensor(CameraSensorOptions options);
  // Degrades one rendered frame (CV_8UC3 BGR): the walker moves at `speed_mps` (m/s), turns at
  // `yaw_rate` (rad/s); `focal_px` is the camera's focal length in pixels, `dt` the time since the last
  // frame (seconds). Returns the frame the camera delivers (same size, CV_8UC3).
  cv::Mat capture(const cv::Mat& bgr, double speed_mps, double yaw_rate, double focal_px, double dt,
                  CameraFrameInfo* info = nullptr);
  const CameraSensorOptions& options() const { return options_; }

 private:
  CameraSensorOptions options_;
  double gain_ = -1;  // < 0: the first frame sets it without lag
  std::mt19937 rng_;
};

}  // namespace t4t::sim
