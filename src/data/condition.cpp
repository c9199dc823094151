#include "t4t/data/condition.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>
#include <string>
#include <tuple>

#include <fmt/format.h>

#include "t4t/core/error.h"

namespace t4t {

namespace {

bool extreme(uint8_t v) { return v <= 4 || v >= 251; }

// The value at quantile q (0..1) of a histogram of `total` counts.
double quantile(const std::vector<int64_t>& histogram, int64_t total, double q) {
  const auto target = static_cast<int64_t>(std::ceil(q * static_cast<double>(total)));
  int64_t seen = 0;
  for (size_t v = 0; v < histogram.size(); ++v) {
    seen += histogram[v];
    if (seen >= std::max<int64_t>(target, 1)) return static_cast<double>(v);
  }
  return static_cast<double>(histogram.size() - 1);
}

// Salt and pepper: the share of extreme values far from their 3x3 median; replaced by the median
// (of 5x5 where they are dense) when at least `min_share` of the values are such.
void remove_impulses(cv::Mat& bgr, double min_share, ConditionReport& r, bool apply) {
  cv::Mat med3;
  cv::medianBlur(bgr, med3, 3);
  const int64_t values = static_cast<int64_t>(bgr.total()) * 3;
  int64_t count = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* p = bgr.ptr<uint8_t>(y);
    const uint8_t* m = med3.ptr<uint8_t>(y);
    for (int i = 0; i < bgr.cols * 3; ++i) count += extreme(p[i]) && std::abs(int(p[i]) - int(m[i])) > 64;
  }
  r.impulse_share = values ? static_cast<double>(count) / static_cast<double>(values) : 0;
  if (!apply || r.impulse_share < min_share || count == 0) return;
  cv::Mat med = med3;
  if (r.impulse_share > 0.12) cv::medianBlur(bgr, med, 5);
  int64_t replaced = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    uint8_t* p = bgr.ptr<uint8_t>(y);
    const uint8_t* m3 = med3.ptr<uint8_t>(y);
    const uint8_t* m = med.ptr<uint8_t>(y);
    for (int i = 0; i < bgr.cols * 3; ++i)
      if (extreme(p[i]) && std::abs(int(p[i]) - int(m3[i])) > 64) {
        p[i] = m[i];
        ++replaced;
      }
  }
  r.impulse_replaced = static_cast<double>(replaced) / static_cast<double>(values);
}

// Immerkaer's fast noise estimate, with the median of the absolute responses (robust to edges).
double noise_sigma(const cv::Mat& bgr) {
  if (bgr.rows < 3 || bgr.cols < 3) return 0;
  // responses of [1 -2 1; -2 4 -2; 1 -2 1] lie in [-4080, 4080]
  std::array<std::vector<int64_t>, 3> hist;
  for (auto& h : hist) h.assign(4081, 0);
  for (int y = 1; y + 1 < bgr.rows; ++y) {
    const uint8_t* a = bgr.ptr<uint8_t>(y - 1);
    const uint8_t* b = bgr.ptr<uint8_t>(y);
    const uint8_t* c = bgr.ptr<uint8_t>(y + 1);
    for (int x = 1; x + 1 < bgr.cols; ++x)
      for (int k = 0; k < 3; ++k) {
        const int l = 3 * (x - 1) + k, m = 3 * x + k, n = 3 * (x + 1) + k;
        const int v = a[l] - 2 * a[m] + a[n] - 2 * (b[l] - 2 * b[m] + b[n]) + c[l] - 2 * c[m] + c[n];
        ++hist[static_cast<size_t>(k)][static_cast<size_t>(std::abs(v))];
      }
  }
  const int64_t total = static_cast<int64_t>(bgr.rows - 2) * (bgr.cols - 2);
  double sum = 0;
  for (const auto& h : hist) sum += quantile(h, total, 0.5) / 0.6745 / 6.0;
  return sum / 3;
}

// Channel means (B, G, R) and the largest ratio between two of them.
double colour_cast(const cv::Mat& bgr, cv::Scalar& means) {
  means = cv::mean(bgr);
  const double lo = std::min({means[0], means[1], means[2]}), hi = std::max({means[0], means[1], means[2]});
  return lo > 1 ? hi / lo : 1;
}

// Luminance histogram's 0.5th and 99.5th percentiles.
std::pair<double, double> luminance_range(const cv::Mat& bgr) {
  std::vector<int64_t> h(256, 0);
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* p = bgr.ptr<uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const int luma = (29 * p[3 * x] + 150 * p[3 * x + 1] + 77 * p[3 * x + 2] + 128) >> 8;
      ++h[static_cast<size_t>(luma)];
    }
  }
  const auto total = static_cast<int64_t>(bgr.total());
  return {quantile(h, total, 0.005), quantile(h, total, 0.995)};
}

}  // namespace

std::string ConditionReport::describe() const {
  std::string s;
  auto add = [&](const std::string& part) { s += (s.empty() ? "" : ", ") + part; };
  if (impulse_replaced > 0) add(fmt::format("impulses {:.1f}% replaced", 100 * impulse_replaced));
  if (blur_sigma > 0) add(fmt::format("noise {:.1f} -> blur {:.2f} px", noise_sigma, blur_sigma));
  if (nlm) add(fmt::format("noise {:.1f} -> non-local means", noise_sigma));
  if (balanced) add(fmt::format("cast {:.2f} balanced", cast));
  if (gain > 1) add(fmt::format("range {:.0f} -> x{:.2f}", range, gain));
  return s.empty() ? fmt::format("unchanged (noise {:.1f}, range {:.0f}, cast {:.2f})", noise_sigma, range, cast) : s;
}

bool is_denoise_method(const std::string& method) { return method == "gaussian" || method == "nlm"; }

std::string denoise_method_names() { return "gaussian or nlm"; }

std::optional<ConditionOptionError> condition_option_error(const ConditionOptions& o) {
  if (!is_denoise_method(o.denoise_method))
    return ConditionOptionError{"denoise_method", "is '" + o.denoise_method + "', expected " + denoise_method_names()};
  const std::tuple<const char*, double, double, double> ranges[] = {
      {"impulse_min_share", o.impulse_min_share, 0, 1}, {"noise_threshold", o.noise_threshold, 0, 255},
      {"blur_per_sqrt_noise", o.blur_per_sqrt_noise, 0, 10}, {"max_blur", o.max_blur, 0, 20},
      {"min_range", o.min_range, 1, 255}, {"max_gain", o.max_gain, 1, 100}, {"max_cast", o.max_cast, 1, 100}};
  for (const auto& [name, v, lo, hi] : ranges)
    if (!(v >= lo && v <= hi)) return ConditionOptionError{name, fmt::format("is {}, expected a number in [{}, {}]", v, lo, hi)};
  return std::nullopt;
}

void check_condition_options(const ConditionOptions& o) {
  if (const auto e = condition_option_error(o)) throw Error("input conditioning: " + e->option + " " + e->problem);
}

cv::Mat condition_image(const cv::Mat& bgr, const ConditionOptions& o, ConditionReport* report) {
  check(bgr.type() == CV_8UC3, "input conditioning needs an 8-bit BGR image (CV_8UC3), got type " + std::to_string(bgr.type()));
  check_condition_options(o);
  ConditionReport r;
  cv::Mat out = bgr.clone();
  if (out.empty()) {
    if (report) *report = r;
    return out;
  }
  remove_impulses(out, o.impulse_min_share, r, o.impulse);

  r.noise_sigma = noise_sigma(out);
  if (o.denoise && r.noise_sigma > o.noise_threshold) {
    if (o.denoise_method == "nlm") {
      // non-local means (OpenCV's), filter strength the estimated noise sigma
      cv::Mat smoothed;
      const auto h = static_cast<float>(r.noise_sigma);
      cv::fastNlMeansDenoisingColored(out, smoothed, h, h, 5, 11);
      out = smoothed;
      r.nlm = true;
    } else {
      r.blur_sigma = std::min(o.max_blur, o.blur_per_sqrt_noise * std::sqrt(r.noise_sigma - o.noise_threshold / 2));
      if (r.blur_sigma > 0) cv::GaussianBlur(out, out, cv::Size(0, 0), r.blur_sigma, r.blur_sigma, cv::BORDER_REFLECT_101);
    }
  }

  cv::Scalar means;
  r.cast = colour_cast(out, means);
  if (o.white_balance && r.cast > o.max_cast) {
    // grey world, part of the way: the channel ratios are raised to the power that leaves max_cast
    const double alpha = 1 - std::log(o.max_cast) / std::log(r.cast);
    const double m = (means[0] + means[1] + means[2]) / 3;
    std::vector<cv::Mat> ch;
    cv::split(out, ch);
    for (int k = 0; k < 3; ++k) ch[static_cast<size_t>(k)].convertTo(ch[static_cast<size_t>(k)], CV_8U, std::pow(m / means[k], alpha));
    cv::merge(ch, out);
    r.balanced = true;
  }

  const auto [lo, hi] = luminance_range(out);
  r.range = hi - lo;
  if (o.levels && r.range < o.min_range) {
    r.gain = std::min(o.max_gain, o.min_range / std::max(r.range, 1.0));
    const double half = r.gain * r.range / 2;
    const double centre = (lo + hi) / 2;
    const double target = std::clamp(centre, std::min(half, 127.5), std::max(255 - half, 127.5));
    out.convertTo(out, CV_8UC3, r.gain, target - r.gain * centre);  // rounds and saturates
  }
  if (report) *report = r;
  return out;
}

}  // namespace t4t
