#include "t4t/data/corrupt.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fmt/format.h>

#include "t4t/core/error.h"
#include "t4t/data/condition.h"

namespace t4t {

namespace {

constexpr double kPi = 3.14159265358979323846;

// splitmix64 (as transforms.cpp): unrelated seeds from nearby integers
uint64_t mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

cv::Mat to_float(const cv::Mat& bgr) {
  cv::Mat f;
  bgr.convertTo(f, CV_32FC3, 1.0 / 255.0);
  return f;
}

cv::Mat to_bytes(const cv::Mat& f) {
  cv::Mat out;
  f.convertTo(out, CV_8UC3, 255.0);  // rounds and saturates to 0..255
  return out;
}

cv::Mat clip01(cv::Mat f) {
  cv::min(f, 1.0, f);
  cv::max(f, 0.0, f);
  return f;
}

// A cv::RNG seeded from the generator: fast bulk fills, still determined by `rng`.
cv::RNG cv_rng(std::mt19937& rng) {
  const uint64_t s = (static_cast<uint64_t>(rng()) << 32) | rng();
  return cv::RNG(s == 0 ? 1 : s);
}

float srgb_to_linear(float v) { return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f); }
float linear_to_srgb(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.0031308f ? v * 12.92f : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

// ImageNet-C's plasma_fractal: diamond-square on a periodic map of `size` (a power of 2), in [0, 1].
cv::Mat plasma_fractal(int size, double wibble_decay, std::mt19937& rng) {
  cv::Mat m(size, size, CV_64F, cv::Scalar(0));
  double wibble = 100;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto at = [&](int y, int x) -> double& { return m.at<double>(((y % size) + size) % size, ((x % size) + size) % size); };
  for (int step = size; step >= 2; step /= 2) {
    const int half = step / 2;
    // squares: the centre of each square from its four corners
    for (int y = 0; y < size; y += step)
      for (int x = 0; x < size; x += step) {
        const double sum = at(y, x) + at(y + step, x) + at(y, x + step) + at(y + step, x + step);
        at(y + half, x + half) = sum / 4 + wibble * wibble * u(rng);
      }
    // diamonds: the edge midpoints from their two corners and two centres
    for (int y = 0; y < size; y += step)
      for (int x = 0; x < size; x += step) {
        const double top = at(y, x) + at(y, x + step) + at(y + half, x + half) + at(y - half, x + half);
        at(y, x + half) = top / 4 + wibble * wibble * u(rng);
        const double left = at(y, x) + at(y + step, x) + at(y + half, x + half) + at(y + half, x - half);
        at(y + half, x) = left / 4 + wibble * wibble * u(rng);
      }
    wibble /= wibble_decay;
  }
  double lo, hi;
  cv::minMaxLoc(m, &lo, &hi);
  m = (m - lo) / std::max(hi - lo, 1e-12);
  return m;
}

cv::Mat hsv_adjust(const cv::Mat& f, int channel, double scale, double add) {
  cv::Mat hsv;
  cv::cvtColor(f, hsv, cv::COLOR_BGR2HSV);  // float: H 0..360, S and V 0..1
  std::vector<cv::Mat> ch;
  cv::split(hsv, ch);
  ch[channel] = ch[channel] * scale + add;
  cv::min(ch[channel], 1.0, ch[channel]);
  cv::max(ch[channel], 0.0, ch[channel]);
  cv::merge(ch, hsv);
  cv::Mat out;
  cv::cvtColor(hsv, out, cv::COLOR_HSV2BGR);
  return out;
}

template <typename T>
T level(const std::array<T, kCorruptionSeverities>& values, int severity) { return values[static_cast<size_t>(severity - 1)]; }

}  // namespace

const std::vector<CorruptionInfo>& corruption_suite() {
  static const std::vector<CorruptionInfo> suite = {
      {CorruptionKind::gaussian_noise, "gaussian_noise", "noise", "sigma 0.08 0.12 0.18 0.26 0.38 (of 1)"},
      {CorruptionKind::shot_noise, "shot_noise", "noise", "photons at white 60 25 12 5 3"},
      {CorruptionKind::impulse_noise, "impulse_noise", "noise", "salt-and-pepper share 0.03 0.06 0.09 0.17 0.27"},
      {CorruptionKind::defocus_blur, "defocus_blur", "blur", "disk radius 3 4 6 8 10 px"},
      {CorruptionKind::motion_blur, "motion_blur", "blur", "streak radius 10 15 15 15 20 px, sigma 3 5 8 12 15"},
      {CorruptionKind::gaussian_blur, "gaussian_blur", "blur", "sigma 1 2 3 4 6 px"},
      {CorruptionKind::fog, "fog", "weather", "haze thickness 1.5 2 2.5 2.5 3, decay 2 2 1.7 1.5 1.4"},
      {CorruptionKind::glare, "glare", "weather", "light peak 0.35 0.5 0.65 0.8 0.95, radius 0.15-0.35 diagonal"},
      {CorruptionKind::low_light, "low_light", "weather", "exposure x0.5 0.3 0.18 0.1 0.05 (linear light)"},
      {CorruptionKind::jpeg, "jpeg", "digital", "quality 25 18 15 10 7"},
      {CorruptionKind::pixelate, "pixelate", "digital", "resolution x0.6 0.5 0.4 0.3 0.25"},
      {CorruptionKind::contrast, "contrast", "digital", "contrast x0.4 0.3 0.2 0.1 0.05"},
      {CorruptionKind::brightness, "brightness", "digital", "HSV value +0.1 0.2 0.3 0.4 0.5"},
      {CorruptionKind::saturation, "saturation", "digital", "HSV saturation x0.3 0.1 2 5 20 (+0 0 0 0.1 0.2)"},
      {CorruptionKind::color_cast, "color_cast", "digital", "white-balance gain 0.1 0.2 0.3 0.4 0.5, warm or cool"},
  };
  return suite;
}

const CorruptionInfo& corruption_info(CorruptionKind kind) {
  const auto& s = corruption_suite();
  const size_t i = static_cast<size_t>(kind);
  check(i < s.size(), "corruption_info: unknown corruption kind " + std::to_string(i));
  return s[i];
}

std::string Corruption::name() const { return corruption_info(kind).name + ":" + std::to_string(severity); }

CorruptionKind parse_corruption_kind(const std::string& name) {
  std::string names;
  for (const auto& c : corruption_suite()) {
    if (c.name == name) return c.kind;
    names += (names.empty() ? "" : ", ") + c.name;
  }
  throw Error("corruption '" + name + "' is not one of the suite: " + names + " (or all)");
}

std::vector<Corruption> parse_corruptions(const std::vector<std::string>& specs) {
  std::vector<Corruption> out;
  auto add = [&out](CorruptionKind k, int s) {
    for (const auto& c : out)
      if (c.kind == k && c.severity == s) return;
    out.push_back({k, s});
  };
  for (const std::string& spec : specs) {
    const auto colon = spec.find(':');
    const std::string name = spec.substr(0, colon);
    std::vector<int> severities;
    if (colon == std::string::npos) {
      for (int s = 1; s <= kCorruptionSeverities; ++s) severities.push_back(s);
    } else {
      const std::string sev = spec.substr(colon + 1);
      int s = 0;
      size_t used = 0;
      try {
        s = std::stoi(sev, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != sev.size() || s < 1 || s > kCorruptionSeverities)
        throw Error("--corrupt '" + spec + "': severity '" + sev + "' is not an integer in 1..5 (NAME:SEVERITY, e.g. jpeg:3)");
      severities.push_back(s);
    }
    if (name == "all") {
      for (int s : severities)
        for (const auto& c : corruption_suite()) add(c.kind, s);
    } else {
      CorruptionKind k;
      try {
        k = parse_corruption_kind(name);
      } catch (const Error& e) {
        throw Error("--corrupt '" + spec + "': " + e.what());
      }
      for (int s : severities) add(k, s);
    }
  }
  // "all" with every severity reads best grouped by corruption: keep the suite order, severities rising
  return out;
}

std::mt19937 corruption_rng(uint64_t seed, const Corruption& c, int64_t index) {
  const uint64_t s = mix(mix(seed) ^ mix(static_cast<uint64_t>(c.kind) * 16 + static_cast<uint64_t>(c.severity)) ^
                         mix(static_cast<uint64_t>(index) + 0x51ED270B1ull));
  std::seed_seq seq{static_cast<uint32_t>(s), static_cast<uint32_t>(s >> 32)};
  return std::mt19937(seq);
}

cv::Mat corrupt(const cv::Mat& bgr, const Corruption& c, std::mt19937& rng) {
  check(bgr.type() == CV_8UC3 && !bgr.empty(), "corrupt: expected a non-empty CV_8UC3 BGR image");
  const int sev = c.severity;
  check(sev >= 1 && sev <= kCorruptionSeverities,
        fmt::format("corrupt: severity {} of '{}' is outside 1..5", sev, corruption_info(c.kind).name));
  const int h = bgr.rows, w = bgr.cols;
  switch (c.kind) {
    case CorruptionKind::gaussian_noise: {
      const double s = level<double>({0.08, 0.12, 0.18, 0.26, 0.38}, sev);
      cv::Mat f = to_float(bgr), n(f.size(), CV_32FC3);
      cv::RNG r = cv_rng(rng);
      r.fill(n, cv::RNG::NORMAL, 0.0, s);
      return to_bytes(clip01(f + n));
    }
    case CorruptionKind::shot_noise: {
      const double p = level<double>({60, 25, 12, 5, 3}, sev);
      std::vector<std::poisson_distribution<int>> dist;  // one per grey level (built once, not per pixel)
      for (int v = 0; v < 256; ++v) dist.emplace_back(std::max(1e-9, v / 255.0 * p));
      cv::Mat out(bgr.size(), CV_8UC3);
      for (int y = 0; y < h; ++y) {
        const uint8_t* src = bgr.ptr<uint8_t>(y);
        uint8_t* dst = out.ptr<uint8_t>(y);
        for (int k = 0; k < 3 * w; ++k)
          dst[k] = src[k] == 0 ? 0 : cv::saturate_cast<uint8_t>(dist[src[k]](rng) / p * 255.0);
      }
      return out;
    }
    case CorruptionKind::impulse_noise: {
      const double a = level<double>({0.03, 0.06, 0.09, 0.17, 0.27}, sev);
      cv::Mat out = bgr.clone();
      std::uniform_real_distribution<double> u(0.0, 1.0);
      for (int y = 0; y < h; ++y) {
        uint8_t* p = out.ptr<uint8_t>(y);
        for (int k = 0; k < 3 * w; ++k)
          if (u(rng) < a) p[k] = u(rng) < 0.5 ? 0 : 255;
      }
      return out;
    }
    case CorruptionKind::defocus_blur: {
      const int r = level<int>({3, 4, 6, 8, 10}, sev);
      const double alias = level<double>({0.1, 0.5, 0.5, 0.5, 0.5}, sev);
      const int R = std::max(8, r);
      cv::Mat k(2 * R + 1, 2 * R + 1, CV_32F, cv::Scalar(0));
      for (int y = -R; y <= R; ++y)
        for (int x = -R; x <= R; ++x)
          if (x * x + y * y <= r * r) k.at<float>(y + R, x + R) = 1;
      k /= cv::sum(k)[0];
      cv::GaussianBlur(k, k, cv::Size(3, 3), alias);
      cv::Mat f = to_float(bgr), out;
      cv::filter2D(f, out, -1, k, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
      return to_bytes(clip01(out));
    }
    case CorruptionKind::motion_blur: {
      const int r = level<int>({10, 15, 15, 15, 20}, sev);
      const double sigma = level<double>({3, 5, 8, 12, 15}, sev);
      const double angle = std::uniform_real_distribution<double>(-45.0, 45.0)(rng) * kPi / 180.0;
      const int width = 2 * r + 1;
      cv::Mat k(2 * width + 1, 2 * width + 1, CV_32F, cv::Scalar(0));
      // ImageNet-C's _motion_blur: the image shifted by 0..width-1 px along the angle, weighted by a
      // one-sided Gaussian
      for (int i = 0; i < width; ++i) {
        const double wgt = std::exp(-(i * i) / (2 * sigma * sigma));
        const int dy = -static_cast<int>(std::ceil(i * std::sin(angle) - 0.5));
        const int dx = -static_cast<int>(std::ceil(i * std::cos(angle) - 0.5));
        k.at<float>(width - dy, width - dx) += static_cast<float>(wgt);  // filter2D correlates: x(p - d)
      }
      k /= cv::sum(k)[0];
      cv::Mat f = to_float(bgr), out;
      cv::filter2D(f, out, -1, k, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
      return to_bytes(clip01(out));
    }
    case CorruptionKind::gaussian_blur: {
      const double s = level<double>({1, 2, 3, 4, 6}, sev);
      cv::Mat out;
      cv::GaussianBlur(to_float(bgr), out, cv::Size(0, 0), s, s, cv::BORDER_REFLECT);
      return to_bytes(clip01(out));
    }
    case CorruptionKind::fog: {
      const double t = level<double>({1.5, 2.0, 2.5, 2.5, 3.0}, sev);
      const double decay = level<double>({2.0, 2.0, 1.7, 1.5, 1.4}, sev);
      int size = 256;
      while (size < std::max(h, w)) size *= 2;
      cv::Mat haze = plasma_fractal(size, decay, rng)(cv::Rect(0, 0, w, h));
      cv::Mat haze3;
      haze.convertTo(haze, CV_32F);
      cv::merge(std::vector<cv::Mat>{haze, haze, haze}, haze3);
      cv::Mat f = to_float(bgr);
      double lo, mx;
      cv::minMaxLoc(f.reshape(1), &lo, &mx);
      cv::Mat out = (f + t * haze3) * (mx / (mx + t));
      return to_bytes(clip01(out));
    }
    case CorruptionKind::glare: {
      const double peak = level<double>({0.35, 0.5, 0.65, 0.8, 0.95}, sev);
      const double radius = level<double>({0.15, 0.2, 0.25, 0.3, 0.35}, sev) * std::hypot(h, w);
      const double veil = level<double>({0.03, 0.06, 0.09, 0.12, 0.15}, sev);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      const double cx = u(rng) * w, cy = u(rng) * 0.5 * h;
      const cv::Vec3f tint(0.85f, 0.95f, 1.0f);  // BGR: a warm white lamp
      cv::Mat f = to_float(bgr);
      for (int y = 0; y < h; ++y) {
        cv::Vec3f* p = f.ptr<cv::Vec3f>(y);
        for (int x = 0; x < w; ++x) {
          const double d = std::hypot(x - cx, y - cy) / radius;
          const float g = static_cast<float>(std::min(1.0, peak * std::exp(-d * d) + veil));
          for (int ch = 0; ch < 3; ++ch) p[x][ch] = 1.0f - (1.0f - p[x][ch]) * (1.0f - g * tint[ch]);  // screen blend
        }
      }
      return to_bytes(clip01(f));
    }
    case CorruptionKind::low_light: {
      const float e = static_cast<float>(level<double>({0.5, 0.3, 0.18, 0.1, 0.05}, sev));
      uint8_t lut[256];
      for (int v = 0; v < 256; ++v) lut[v] = cv::saturate_cast<uint8_t>(255.0f * linear_to_srgb(srgb_to_linear(v / 255.0f) * e));
      cv::Mat out;
      cv::LUT(bgr, cv::Mat(1, 256, CV_8U, lut), out);
      return out;
    }
    case CorruptionKind::jpeg: {
      const int q = level<int>({25, 18, 15, 10, 7}, sev);
      std::vector<uint8_t> bytes;
      cv::imencode(".jpg", bgr, bytes, {cv::IMWRITE_JPEG_QUALITY, q});
      return cv::imdecode(bytes, cv::IMREAD_COLOR);
    }
    case CorruptionKind::pixelate: {
      const double z = level<double>({0.6, 0.5, 0.4, 0.3, 0.25}, sev);
      cv::Mat small, out;
      cv::resize(bgr, small, cv::Size(std::max(1, static_cast<int>(w * z)), std::max(1, static_cast<int>(h * z))), 0, 0,
                 cv::INTER_AREA);
      cv::resize(small, out, bgr.size(), 0, 0, cv::INTER_NEAREST);
      return out;
    }
    case CorruptionKind::contrast: {
      const double k = level<double>({0.4, 0.3, 0.2, 0.1, 0.05}, sev);
      cv::Mat f = to_float(bgr);
      const cv::Scalar m = cv::mean(f);
      cv::Mat out;
      cv::subtract(f, m, out);  // per channel (cv::Scalar arithmetic in MatExpr is ambiguous on 3 channels)
      out *= k;
      cv::add(out, m, out);
      return to_bytes(clip01(out));
    }
    case CorruptionKind::brightness:
      return to_bytes(clip01(hsv_adjust(to_float(bgr), 2, 1.0, level<double>({0.1, 0.2, 0.3, 0.4, 0.5}, sev))));
    case CorruptionKind::saturation:
      return to_bytes(clip01(hsv_adjust(to_float(bgr), 1, level<double>({0.3, 0.1, 2, 5, 20}, sev),
                                        level<double>({0, 0, 0, 0.1, 0.2}, sev))));
    case CorruptionKind::color_cast: {
      const double g = level<double>({0.1, 0.2, 0.3, 0.4, 0.5}, sev);
      const bool warm = std::uniform_real_distribution<double>(0.0, 1.0)(rng) < 0.5;
      const cv::Scalar gains = warm ? cv::Scalar(1 - g, 1, 1 + g / 2) : cv::Scalar(1 + g / 2, 1, 1 - g);  // BGR
      cv::Mat f = to_float(bgr);
      cv::multiply(f, gains, f);
      return to_bytes(clip01(f));
    }
  }
  throw Error("corrupt: unknown corruption kind " + std::to_string(static_cast<int>(c.kind)));
}

void photometric_augment(cv::Mat& bgr, const PhotometricAugmentation& o, std::mt19937& rng) {
  if (!o.enabled()) return;
  check(bgr.type() == CV_8UC3, "photometric_augment: expected a CV_8UC3 BGR image");
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  if (o.color_jitter > 0) {
    // torchvision's ColorJitter(b, c, s) in a fixed order: brightness, contrast, saturation
    const double j = o.color_jitter;
    std::uniform_real_distribution<double> factor(std::max(0.0, 1 - j), 1 + j);
    const double fb = factor(rng), fc = factor(rng), fs = factor(rng);
    cv::Mat f = to_float(bgr) * fb;
    cv::Mat gray;
    cv::cvtColor(clip01(f), gray, cv::COLOR_BGR2GRAY);
    const double m = cv::mean(gray)[0];
    f.convertTo(f, -1, fc);
    cv::add(f, cv::Scalar::all((1 - fc) * m), f);  // every channel (a bare double in MatExpr reaches the first only)
    f = clip01(f);
    cv::cvtColor(f, gray, cv::COLOR_BGR2GRAY);
    cv::Mat gray3;
    cv::merge(std::vector<cv::Mat>{gray, gray, gray}, gray3);
    f = clip01(f * fs + gray3 * (1 - fs));
    bgr = to_bytes(f);
  }
  if (o.blur_prob > 0 && coin(rng) < o.blur_prob) {
    const double sigma = o.blur_radius > 0 ? o.blur_radius : coin(rng);
    if (sigma > 0.05) cv::GaussianBlur(bgr, bgr, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
  }
  if (o.corrupt_prob > 0 && coin(rng) < o.corrupt_prob) {
    check(o.corrupt_max_severity >= 1 && o.corrupt_max_severity <= kCorruptionSeverities,
          fmt::format("AUG.CORRUPT_MAX_SEVERITY: {} is outside 1..5", o.corrupt_max_severity));
    const size_t n = o.corrupt_kinds.empty() ? corruption_suite().size() : o.corrupt_kinds.size();
    const size_t pick = std::uniform_int_distribution<size_t>(0, n - 1)(rng);
    Corruption c;
    c.kind = o.corrupt_kinds.empty() ? corruption_suite()[pick].kind : o.corrupt_kinds[pick];
    c.severity = std::uniform_int_distribution<int>(1, o.corrupt_max_severity)(rng);
    bgr = corrupt(bgr, c, rng);
  }
  if (o.condition) bgr = condition_image(bgr);
}

}  // namespace t4t
