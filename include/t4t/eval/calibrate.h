#pragma once
// Per-class logit offsets that maximise the mean IoU on a labelled split: post-hoc calibration of a
// trained head, as one tunes a detector's score threshold on validation data. Cross-entropy training
// makes the head pick the most probable class per pixel, which is not the choice that maximises the
// mean IoU when the classes differ in size: thin and small things (eyeglass frames, shelf edges, cup
// rims) lose their edge pixels to the background. Adding offset_c to class c's logits moves those
// boundaries; in a Trans4Trans head it is exactly a change of the last 1x1 convolution's bias, since
// that convolution commutes with the bilinear upsampling after it (its weights sum to 1), so a
// calibrated checkpoint is an ordinary checkpoint of the same model.
//
// The search is coordinate ascent over the classes on samples of the head's logits with their labels:
// for one class at a time, every candidate offset on a grid is scored exactly from one pass over the
// pixels (each pixel switches to the class above a threshold of its own; a histogram of those
// thresholds per (label, other class) gives every candidate's confusion matrix), the best kept, until a
// whole round changes nothing. Class 0 (background) keeps offset 0, since a common shift changes nothing.
#include <cstdint>
#include <vector>

#include "t4t/eval/metrics.h"

namespace t4t {

// Labelled pixels with their logits, pixel-major (size() x num_classes()).
class LogitSamples {
 public:
  explicit LogitSamples(int num_classes);

  // Adds one image: `logits` planar C x pixels (float), `labels` (< 0: ignored). Keeps every
  // `stride`-th pixel (stride >= 1). Labels must be below num_classes() (t4t::Error otherwise).
  void add_image(const float* logits, const int64_t* labels, int64_t pixels, int stride = 1);

  int num_classes() const { return num_classes_; }
  int64_t size() const { return static_cast<int64_t>(labels_.size()); }
  const float* logits(int64_t pixel) const { return logits_.data() + pixel * num_classes_; }
  int label(int64_t pixel) const { return labels_[static_cast<size_t>(pixel)]; }

  // The confusion matrix of argmax(logit_c + offsets[c]) (ties go to the lower class id, as the
  // model's argmax does).
  ConfusionMatrix confusion(const std::vector<double>& offsets) const;

 private:
  int num_classes_;
  std::vector<float> logits_;
  std::vector<int16_t> labels_;
};

struct OffsetSearchOptions {
  double max_offset = 4.0;  // candidates in [-max_offset, max_offset]
  double step = 0.05;       // grid spacing (offset 0 is on the grid)
  int max_rounds = 8;       // rounds over all classes; it stops earlier when a round changes nothing
};

struct OffsetSearchResult {
  std::vector<double> offsets;  // per class, offsets[0] = 0
  double miou_before = 0, miou_after = 0;
  ConfusionMatrix before{1}, after{1};
  int rounds = 0;
};

// Throws t4t::Error for empty samples or bad options.
OffsetSearchResult search_class_offsets(const LogitSamples& samples, const OffsetSearchOptions& options = {});

}  // namespace t4t
