#pragma once
// Views for sighted helpers and partially sighted users: the colour frame with both masks overlaid
// (the augmented-reality view), the walkable thirds (path mask with each R_i) and the obstacle
// mask (valid depth nearer than theta_obstacle in red, no measurement in blue), side by side with
// the last message underneath. Shown in a window when a display exists, else written to a video
// file (.mp4/.avi) or a folder of PNGs.
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "t4t/assist/decision.h"
#include "t4t/assist/measures.h"
#include "t4t/assist/segmenter.h"
#include "t4t/assist/settings.h"

namespace t4t {

// The three panels side by side (each the frame's size) above a text bar. `bgr` may be empty.
cv::Mat render_view(const cv::Mat& bgr, const FrameSegmentation& masks, const cv::Mat& depth_m,
                    const FrameMeasures& measures, const AssistSettings& settings, const std::string& last_message);

class ViewSink {
 public:
  virtual ~ViewSink() = default;
  virtual void show(const cv::Mat& view, int frame_index) = 0;
  virtual std::string describe() const = 0;
};
// "window" (throws t4t::Error when no display exists) | FILE.mp4 | FILE.avi | DIR (PNG files
// DIR/NNNNNN.png) | "off"/"" (nullptr).
std::unique_ptr<ViewSink> make_view_sink(const std::string& spec, double fps);
bool display_available();

}  // namespace t4t
