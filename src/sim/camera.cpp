#include "t4t/sim/camera.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "t4t/core/error.h"

namespace t4t::sim {

namespace {
float srgb_to_linear(float v) { return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f); }
float linear_to_srgb(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.0031308f ? v * 12.92f : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

// A streak of `length` pixels along (dx, dy) (a unit direction), centred, as a normalised kernel.
cv::Mat line_kernel(double length, double dx, double dy) {
  const int half = static_cast<int>(std::ceil(length / 2));
  cv::Mat k(2 * half + 1, 2 * half + 1, CV_32F, cv::Scalar(0));
  const int steps = std::max(2, static_cast<int>(std::ceil(length)) * 2);
  for (int i = 0; i <= steps; ++i) {
    const double t = (static_cast<double>(i) / steps - 0.5) * length;
    const int x = half + static_cast<int>(std::lround(t * dx)), y = half + static_cast<int>(std::lround(t * dy));
    k.at<float>(std::clamp(y, 0, 2 * half), std::clamp(x, 0, 2 * half)) += 1.0f;
  }
  return k / cv::sum(k)[0];
}
}  // namespace

CameraSensor::CameraSensor(CameraSensorOptions options) : options_(options) {
  const auto& o = options_;
  check(o.target_mean > 0 && o.target_mean < 1, "camera: target_mean must be in (0, 1)");
  check(o.min_gain > 0 && o.max_gain >= o.min_gain, "camera: gains must satisfy 0 < min_gain <= max_gain");
  check(o.ae_time_s >= 0 && o.base_exposure_s > 0 && o.max_exposure_s >= o.base_exposure_s,
        "camera: exposure times must satisfy 0 < base_exposure_s <= max_exposure_s, ae_time_s >= 0");
  check(o.shot >= 0 && o.read >= 0 && o.blur_depth_m > 0 && o.bob_px_per_mps >= 0, "camera: noise and blur settings must be >= 0");
  check(o.jpeg_quality >= 0 && o.jpeg_quality <= 100, "camera: jpeg_quality must be in 0..100 (0: none)");
  std::seed_seq seq{static_cast<uint32_t>(o.seed), static_cast<uint32_t>(o.seed >> 32), 0xCA3E7Au};
  rng_.seed(seq);
}

cv::Mat CameraSensor::capture(const cv::Mat& bgr, double speed_mps, double yaw_rate, double focal_px, double dt,
                              CameraFrameInfo* info) {
  check(bgr.type() == CV_8UC3 && !bgr.empty(), "camera: expected a non-empty CV_8UC3 BGR frame");
  const CameraSensorOptions& o = options_;
  // linear light
  static const cv::Mat to_linear = [] {
    cv::Mat lut(1, 256, CV_32F);
    for (int v = 0; v < 256; ++v) lut.at<float>(v) = srgb_to_linear(v / 255.0f);
    return lut;
  }();
  cv::Mat bytes3 = bgr.reshape(1), lin(bytes3.size(), CV_32F);
  for (int y = 0; y < bytes3.rows; ++y) {
    const uint8_t* s = bytes3.ptr<uint8_t>(y);
    float* d = lin.ptr<float>(y);
    for (int x = 0; x < bytes3.cols; ++x) d[x] = to_linear.at<float>(s[x]);
  }
  lin = lin.reshape(3, bgr.rows);

  // 1. auto exposure with lag
  const double mean = std::max(1e-4, cv::mean(lin.reshape(1))[0]);
  const double wanted = std::clamp(o.target_mean / mean, o.min_gain, o.max_gain);
  if (gain_ < 0 || o.ae_time_s == 0) {
    gain_ = wanted;
  } else {
    const double a = 1 - std::exp(-std::max(0.0, dt) / o.ae_time_s);
    gain_ = std::exp(std::log(gain_) + a * (std::log(wanted) - std::log(gain_)));
  }
  // 2. exposure time, the rest analogue gain
  const double exposure = std::min(o.max_exposure_s, o.base_exposure_s * gain_);
  const double analog = std::max(1.0, gain_ * o.base_exposure_s / exposure);

  // 3. motion blur during the exposure (in linear light)
  const double turn_px = std::abs(yaw_rate) * exposure * std::max(0.0, focal_px);
  const double bob_px = o.bob_px_per_mps * std::max(0.0, speed_mps) * exposure / o.max_exposure_s;
  const double zoom = std::max(0.0, speed_mps) * exposure / o.blur_depth_m;  // relative scale change
  const double radius = 0.5 * std::hypot(bgr.cols, bgr.rows);
  if (turn_px >= 1.0) cv::filter2D(lin, lin, -1, line_kernel(turn_px, 1, 0), cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  if (bob_px >= 1.0) cv::filter2D(lin, lin, -1, line_kernel(bob_px, 0, 1), cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  const double zoom_px = zoom * radius;
  if (zoom_px >= 1.0) {
    const int n = std::min(8, static_cast<int>(std::ceil(zoom_px)) + 1);
    cv::Mat acc = cv::Mat::zeros(lin.size(), CV_32FC3), warped;
    const cv::Point2f centre(0.5f * (bgr.cols - 1), 0.5f * (bgr.rows - 1));
    for (int i = 0; i < n; ++i) {
      const double s = 1 + zoom * i / (n - 1);
      cv::warpAffine(lin, warped, cv::getRotationMatrix2D(centre, 0, s), lin.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      acc += warped;
    }
    lin = acc / n;
  }

  // 4. gain and noise (Poisson-Gaussian, amplified by the analogue gain)
  lin *= gain_;
  cv::Mat noise(lin.size(), CV_32FC3);
  cv::RNG r((static_cast<uint64_t>(rng_()) << 32) | rng_());
  r.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
  const float shot = static_cast<float>(o.shot * analog), read2 = static_cast<float>(std::pow(o.read * analog, 2));
  cv::Mat out(bgr.size(), CV_8UC3);
  for (int y = 0; y < lin.rows; ++y) {
    const float* l = lin.ptr<float>(y);
    const float* n = noise.ptr<float>(y);
    uint8_t* d = out.ptr<uint8_t>(y);
    for (int x = 0; x < 3 * lin.cols; ++x) {
      const float v = std::max(0.0f, l[x]);
      const float noisy = v + n[x] * std::sqrt(shot * v + read2);
      d[x] = cv::saturate_cast<uint8_t>(255.0f * linear_to_srgb(noisy));
    }
  }
  // 5. MJPEG
  if (o.jpeg_quality > 0) {
    std::vector<uint8_t> buf;
    cv::imencode(".jpg", out, buf, {cv::IMWRITE_JPEG_QUALITY, o.jpeg_quality});
    out = cv::imdecode(buf, cv::IMREAD_COLOR);
  }
  if (info) {
    info->gain = gain_;
    info->exposure_s = exposure;
    info->analog_gain = analog;
    info->blur_px = std::max({turn_px, bob_px, zoom_px});
    const double m = std::min(1.0, mean * gain_);
    info->noise_std = std::sqrt(shot * m + read2);
  }
  return out;
}

}  // namespace t4t::sim
