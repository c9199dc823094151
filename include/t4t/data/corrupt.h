#pragma once
// Image corruptions in the manner of ImageNet-C / Cityscapes-C (Hendrycks & Dietterich 2019; Michaelis
// et al. 2019): what a real camera does to a frame, each at five severities, deterministic by the
// generator passed in. Used by the robustness benchmark (`t4t eval --corrupt`, `t4t robust`) and as
// training augmentation (AUG.CORRUPT_PROB).
//
// The suite (parameters per severity 1..5; pixel values on [0, 1]; the ImageNet-C values where it has
// the corruption, ours marked *):
//   noise    gaussian_noise  x + N(0, s), s = 0.08 0.12 0.18 0.26 0.38
//            shot_noise      Poisson(x * p) / p, p = 60 25 12 5 3 (photons at white)
//            impulse_noise   salt and pepper on a share a of the values, a = 0.03 0.06 0.09 0.17 0.27
//   blur     defocus_blur    disk of radius r, then Gaussian sigma b, (r, b) = (3,0.1) (4,0.5) (6,0.5) (8,0.5) (10,0.5)
//            motion_blur     one-sided Gaussian streak of length 2r+1 px, sigma s, angle U(-45, 45) deg,
//                            (r, s) = (10,3) (15,5) (15,8) (15,12) (20,15)
//            gaussian_blur   Gaussian sigma = 1 2 3 4 6 px
//   weather  fog             plasma fractal haze (diamond-square, decay d), x' = (x + t * haze) * max / (max + t),
//                            (t, d) = (1.5,2) (2,2) (2.5,1.7) (2.5,1.5) (3,1.4)
//            glare*          a light source at a random spot of the upper half, screen-blended:
//                            peak i = 0.35 0.5 0.65 0.8 0.95, radius 0.15..0.35 of the diagonal, veil 0.03..0.15
//            low_light*      exposure in linear light x f, f = 0.5 0.3 0.18 0.1 0.05 (-1 to -4.3 EV), 8-bit quantised
//   digital  jpeg            JPEG quality q = 25 18 15 10 7
//            pixelate        area down-sampling to a share z of the size, nearest up-sampling, z = 0.6 0.5 0.4 0.3 0.25
//            contrast        (x - mean) * c + mean per channel, c = 0.4 0.3 0.2 0.1 0.05
//            brightness      HSV value + v, v = 0.1 0.2 0.3 0.4 0.5
//            saturation      HSV saturation * a + b, (a, b) = (0.3,0) (0.1,0) (2,0) (5,0.1) (20,0.2)
//            color_cast*     white balance off: gains (1 + g/2, 1, 1 - g) warm or (1 - g, 1, 1 + g/2) cool (a coin),
//                            g = 0.1 0.2 0.3 0.4 0.5 (severity 5 about tungsten light under daylight balance)
// Every corruption works at the image's own size (the benchmark applies it at the model's input size,
// after the evaluation resize) and returns a CV_8UC3 image of the same size.
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

namespace t4t {

enum class CorruptionKind {
  gaussian_noise, shot_noise, impulse_noise,
  defocus_blur, motion_blur, gaussian_blur,
  fog, glare, low_light,
  jpeg, pixelate, contrast, brightness, saturation, color_cast,
};

constexpr int kCorruptionSeverities = 5;

struct CorruptionInfo {
  CorruptionKind kind;
  std::string name;   // e.g. "gaussian_noise"
  std::string group;  // noise, blur, weather, digital
  std::string parameters;  // the parameter per severity, in words (for tables and help)
};

// The whole suite in its fixed order (the order of CorruptionKind).
const std::vector<CorruptionInfo>& corruption_suite();
const CorruptionInfo& corruption_info(CorruptionKind kind);

// One corruption at one severity (1..5).
struct Corruption {
  CorruptionKind kind = CorruptionKind::gaussian_noise;
  int severity = 1;
  std::string name() const;  // "gaussian_noise:3"
};

// The kind named `name` (e.g. "jpeg"); t4t::Error listing the names otherwise.
CorruptionKind parse_corruption_kind(const std::string& name);
// Parses specs like "jpeg:3", "jpeg" (all five severities), "all" (the whole suite at every severity),
// "all:3" (every corruption at severity 3); repeated entries are kept once, in the order given.
// t4t::Error naming the spec, the value and what was expected.
std::vector<Corruption> parse_corruptions(const std::vector<std::string>& specs);

// Returns `bgr` (CV_8UC3) corrupted; random parts (noise, angles, positions) come from `rng`, so the same
// generator state gives the same image. t4t::Error on another image type or a severity outside 1..5.
cv::Mat corrupt(const cv::Mat& bgr, const Corruption& corruption, std::mt19937& rng);

// The generator the benchmark uses for image `index` under `corruption` with `seed`: the same image gets
// the same corruption whatever the thread count or order.
std::mt19937 corruption_rng(uint64_t seed, const Corruption& corruption, int64_t index);

// Photometric training augmentation (SegmenTron's AUG keys and ours); all off by default.
struct PhotometricAugmentation {
  double color_jitter = 0;      // AUG.COLOR_JITTER: brightness, contrast, saturation factors in [1-j, 1+j]
  double blur_prob = 0;         // AUG.BLUR_PROB: Gaussian blur with this probability...
  double blur_radius = 0;       // AUG.BLUR_RADIUS: ...of this sigma (0: U(0, 1) per image, as SegmenTron)
  double corrupt_prob = 0;      // AUG.CORRUPT_PROB: one corruption of the suite with this probability...
  int corrupt_max_severity = 3; // AUG.CORRUPT_MAX_SEVERITY: ...at a severity drawn from 1..this
  std::vector<CorruptionKind> corrupt_kinds;  // AUG.CORRUPT_NAMES: the kinds drawn from (empty: all)
  bool condition = false;       // AUG.CONDITION: then the input conditioning (t4t/data/condition.h; draws nothing)
  bool enabled() const { return color_jitter > 0 || blur_prob > 0 || corrupt_prob > 0 || condition; }
};

// Applies the augmentation to `bgr` in place, drawing from `rng` (nothing is drawn when disabled).
void photometric_augment(cv::Mat& bgr, const PhotometricAugmentation& options, std::mt19937& rng);

}  // namespace t4t
