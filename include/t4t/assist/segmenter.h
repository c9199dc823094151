#pragma once
// What the assistance system needs from a segmentation model: a colour frame in, one class-id map
// per head out. The torch model implements it (t4t/runtime/segmenter.h); tests and the replay
// source drive the engine without any network.
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "t4t/data/condition.h"

namespace t4t {

struct FrameSegmentation {
  cv::Mat transparency;  // CV_8UC1, Trans10K-v2 ids (0..11), frame size
  cv::Mat general;       // CV_8UC1, Stanford2D3D ids (0..12), frame size
};

class FrameSegmenter {
 public:
  virtual ~FrameSegmenter() = default;
  // `bgr`: CV_8UC3 colour frame as OpenCV reads it.
  virtual FrameSegmentation segment(const cv::Mat& bgr) = 0;
  // Called before segment() with the frame's position in its stream: a segmenter that replays
  // recorded results (the sim-bench oracle) follows it when frames are skipped or dropped.
  virtual void seek(int frame_index) {}
  // New camera front end settings (t4t/data/condition.h; unset: none) for the next frames: the phone
  // page's settings change them mid-session. A segmenter without a front end ignores them.
  virtual void set_condition(const std::optional<ConditionOptions>& condition) {}
};

}  // namespace t4t
