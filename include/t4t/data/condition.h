#pragma once
// Input conditioning: the camera front end that restores a frame before the model sees it, for what a
// small sensor does to it (t4t/data/corrupt.h measures those): isolated salt-and-pepper values
// replaced by their neighbourhood's median, sensor noise smoothed in proportion to its estimated
// level; on request, a washed-out frame's levels stretched back and a strong colour cast balanced.
// Each step acts only when its measure says the frame needs it, so a clean frame passes unchanged
// (ConditionReport says what was measured and done); deterministic, no state between frames.
//
// The measures (8-bit levels, 0..255):
//   impulse share  the share of channel values at 0..4 or 251..255 that differ from the median of their
//                  3x3 neighbourhood by more than 64 (salt and pepper; clipped heavy noise too)
//   noise sigma    a robust estimate of white noise: the median absolute response of each channel to
//                  the Laplacian difference [1 -2 1; -2 4 -2; 1 -2 1] / 0.6745 / 6 (Immerkaer 1996, with a
//                  median instead of a mean so that edges and texture do not count), the channels' mean
//   range          the luminance's 99.5th percentile minus its 0.5th
//   cast           the largest ratio between a channel's mean and the mean of the three (1: grey on average)
#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace t4t {

struct ConditionOptions {
  bool impulse = true;               // replace isolated extreme values ...
  double impulse_min_share = 0.004;  // ... when at least this share of the values is one
  bool denoise = true;                      // smoothing ...
  double noise_threshold = 6.0;             // ... when the noise sigma is above this (levels)
  std::string denoise_method = "gaussian";  // ... gaussian (about 0.5 ms at 256x256) or nlm (non-local
                                            // means of strength sigma, about 40 ms: better, for offline use)
  double blur_per_sqrt_noise = 0.55;        // gaussian: sigma this x sqrt(noise sigma - threshold / 2), px
  double max_blur = 3.5;                    // ... at most this, px
  bool levels = false;               // stretch the levels (off: it also stretches clean views of a
                                     // plain wall, which cost the general head up to 1.4 points) ...
  double min_range = 50;             // ... when the range is under this, to this range (levels)
  double max_gain = 6;               // ... by at most this factor
  bool white_balance = false;        // grey-world balance ...
  double max_cast = 1.25;            // ... of a cast above this, down to it
};

struct ConditionReport {
  double impulse_share = 0, noise_sigma = 0, range = 0, cast = 1;  // measured (see above)
  double impulse_replaced = 0;  // share of values replaced by their median
  double blur_sigma = 0;        // px; 0: not smoothed by a Gaussian
  bool nlm = false;             // smoothed by non-local means
  double gain = 1;              // levels stretched by this factor; 1: not
  bool balanced = false;        // colour cast balanced
  bool changed() const { return impulse_replaced > 0 || blur_sigma > 0 || nlm || gain > 1 || balanced; }
  std::string describe() const;  // "noise 12.3 -> blur 1.0 px, range 80 -> x1.9" or "unchanged"
};

// What is wrong with the options, if anything: the option's name ("max_blur") and the problem ("is -1,
// expected a number in [0, 20]"), for callers that name it their own way (a settings key, a flag).
struct ConditionOptionError {
  std::string option, problem;
};
std::optional<ConditionOptionError> condition_option_error(const ConditionOptions& options);
// Validates the options: t4t::Error "input conditioning: OPTION PROBLEM".
void check_condition_options(const ConditionOptions& options);

// Whether `method` is a denoise_method (gaussian, nlm), and their names for messages.
bool is_denoise_method(const std::string& method);
std::string denoise_method_names();  // "gaussian or nlm"

// Returns `bgr` (CV_8UC3) conditioned; `report`, when given, gets the measures and what was done.
// t4t::Error on another image type.
cv::Mat condition_image(const cv::Mat& bgr, const ConditionOptions& options = {}, ConditionReport* report = nullptr);

}  // namespace t4t
