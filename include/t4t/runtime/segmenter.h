#pragma once
// The torch-backed segmenter: loads a model and its checkpoint, preprocesses a BGR frame
// (resize to the model size, RGB, ImageNet normalisation), runs all heads and returns the arg-max
// class maps at the frame's own size. Torch is kept out of this header.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "t4t/assist/segmenter.h"
#include "t4t/data/condition.h"

namespace t4t {

struct StateDict;
struct ModelConfig;

struct SegmenterOptions {
  std::string model = "pvt_tiny";      // encoder name (model zoo)
  std::vector<int> classes = {12, 13}; // classes per head
  int emb = 64;                        // decoder embedding width
  std::string checkpoint;              // empty: random weights (a warning is printed)
  // `checkpoint`'s state dict when the caller has read it already (to take the model from it), so
  // that it is not read twice; null: read here.
  std::shared_ptr<const StateDict> weights;
  int height = 512, width = 512;       // model input size, multiples of 32
  std::string device = "cpu";          // torch device string
  std::string dtype = "float32";       // float32 | bfloat16
  int threads = 0;                     // 0: as set (the CLI: one per available core)
  // The camera front end (t4t/data/condition.h), applied to the frame resized to the model's input
  // size, before the model; unset: none.
  std::optional<ConditionOptions> condition;
};

// The options for a checkpoint whose model `config` was read from its `weights`
// (model_config_of): model, heads, width, path and weights set, everything else as above.
SegmenterOptions segmenter_options(const ModelConfig& config, const std::string& checkpoint,
                                   std::shared_ptr<const StateDict> weights);

class ModelSegmenter {
 public:
  explicit ModelSegmenter(const SegmenterOptions& options);
  ~ModelSegmenter();
  // One class-id map (CV_8UC1) per head at the frame's size.
  std::vector<cv::Mat> segment_heads(const cv::Mat& bgr);
  // The front end for the next frames (unset: none); t4t::Error on bad options.
  void set_condition(const std::optional<ConditionOptions>& condition);
  // What the input conditioning measured and did to the last frame (unchanged when it is off).
  const ConditionReport& last_condition() const;
  // Per-head logits at the model input size are not exposed here; see t4t/runtime/inference.h.
  const SegmenterOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A FrameSegmenter over a dual-head model (head 0 transparency, head 1 general).
std::unique_ptr<FrameSegmenter> make_model_frame_segmenter(const SegmenterOptions& options);

}  // namespace t4t
