#pragma once
// Ray-casting renderer of a sim::Scene: colour with glass (tinted transmission with a refraction
// offset, reflections, highlights), exact labels of both heads, exact depth, and a depth image as a
// stereo RGB-D sensor gives it (R200-like).
//
// Multi-threaded over rows; the result depends only on the scene, the camera and the options (the
// noise comes from `noise_seed`), never on the number of threads.
#include <cstdint>
#include <opencv2/core.hpp>

#include "t4t/sim/scene.h"

namespace t4t::sim {

struct RenderOptions {
  int threads = 0;  // 0 = std::thread::hardware_concurrency()
  uint64_t noise_seed = 0;
  // camera effects
  double exposure = 1.0;
  Vec3 white_balance{1, 1, 1};  // gains of the linear R, G, B channels before exposure (white balance off)
  double color_noise = 2.0;   // std of Gaussian noise on 0..255 colour values
  double blur_sigma = 0.0;    // Gaussian blur of the colour image, pixels (0 = none)
  double motion_blur = 0.0;   // horizontal motion-blur length, pixels (0 = none)
  // depth sensor
  double min_range = 0.5;        // closer -> 0 (no measurement)
  double max_range = 10.0;       // farther -> 0
  double depth_noise_a = 0.002;  // std = a + b * z^2, metres
  double depth_noise_b = 0.0025;
  double stereo_baseline = 0.07;  // metres; occlusion shadows beside near objects have no depth
  double dropout = 0.003;         // fraction of pixels without a measurement
  // How a glass object looks to the depth sensor, chosen per object from noise_seed:
  // no measurement (0), the surface behind the glass, or the glass itself. Probabilities:
  double glass_missing = 0.55, glass_behind = 0.35;  // rest: the glass surface
  uint64_t glass_seed = 0;  // the same for all frames of a walk, so a glass door behaves consistently
};

struct RenderedFrame {
  cv::Mat bgr;           // CV_8UC3, with camera noise and blur
  cv::Mat trans_ids;     // CV_8UC1, Trans10K-v2 ids (255 where the ray hits nothing)
  cv::Mat general_ids;   // CV_8UC1, Stanford2D3D ids (255 where the ray hits nothing)
  cv::Mat depth;         // CV_32FC1, exact depth along the optical axis in metres (glass included), 0 = no hit
  cv::Mat sensor_depth;  // CV_16UC1, millimetres, as a stereo RGB-D sensor measures it (0 = none)
  cv::Mat object_ids;    // CV_32SC1, scene object index of the first hit, -1 = none
};

RenderedFrame render(const Scene& scene, const Camera& camera, const RenderOptions& options = {});

// Exact depth in millimetres as a 16-bit image (0 = no hit; clamped to 65535).
cv::Mat depth_to_millimetres(const cv::Mat& depth_m);

// A colour picture of a label map with the class set's palette (BGR), for previews.
cv::Mat colorize_labels(const cv::Mat& ids, const std::vector<cv::Vec3b>& palette_rgb);
// Depth (16-bit mm or float m) as a colour map (BGR), black where 0.
cv::Mat colorize_depth(const cv::Mat& depth, double max_m = 8.0);

}  // namespace t4t::sim
