#pragma once
// The C++ API of t4t: a trained Trans4Trans model and the assistance system's decision engine for
// a program of your own (a robot, an app's native part). Link the CMake target t4t::t4t:
//   find_package(t4t REQUIRED)
//   target_link_libraries(app PRIVATE t4t::t4t)
//
//   auto model = t4t::load_segmenter("t4t_demo.pth");  // encoder, heads and input size from the file
//   t4t::Assistant assistant;                            // the default settings (configs/assist.yaml)
//   for (each frame at source time t, colour `bgr`, depth `depth_m` in metres or empty)
//     for (const t4t::Message& m : assistant.add_frame(t, model->segment(bgr), depth_m))
//       std::cout << assistant.text(m) << "\n";             // "glass door", "left", "chair, left, 1.5 metres"
//
// Errors are t4t::Error exceptions whose message names the file or value and what was expected. The
// headers below it are the full interface (segmentation, measures, settings, the message values).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "t4t/assist/decision.h"
#include "t4t/assist/measures.h"
#include "t4t/assist/message.h"
#include "t4t/assist/segmenter.h"
#include "t4t/assist/settings.h"
#include "t4t/core/error.h"
#include "t4t/core/paths.h"

namespace t4t {

struct LoadOptions {
  int height = 0, width = 0;    // model input size (multiples of 32); 0: the size.txt beside the checkpoint, else 512x512
  std::string device = "cpu";   // torch device string: cpu, cuda, cuda:N
  std::string dtype = "float32";  // float32 | bfloat16
  int threads = 0;              // intra-op threads; 0: as set
};

// A dual-head model (transparency head, general head) from a checkpoint (.pth, PyTorch's zip
// format or ours): its encoder, classes and decoder width come from the file's keys and shapes.
// segment(bgr) takes a CV_8UC3 BGR frame and returns both class-id maps at the frame's size.
std::unique_ptr<FrameSegmenter> load_segmenter(const std::filesystem::path& checkpoint, const LoadOptions& options = {});

// The assistance system's decisions over a stream of segmented frames: per-frame measures
// (t4t/assist/measures.h), then the decision engine's cycles (t4t/assist/decision.h).
class Assistant {
 public:
  // has_depth false: a colour-only camera (the obstacle function is off).
  explicit Assistant(const AssistSettings& settings = {}, bool has_depth = true);
  // One frame at source time `t` seconds (never decreasing): its masks and its depth (CV_32FC1
  // metres of the masks' size, 0 = no measurement; empty: none). Returns the messages due now.
  std::vector<Message> add_frame(double t, const FrameSegmentation& masks, const cv::Mat& depth_m = cv::Mat());
  // The end of the stream at time t: the open cycles close.
  std::vector<Message> flush(double t);
  // The words the system says for a message (in the settings' language).
  std::string text(const Message& message) const;
  DecisionEngine& engine() { return engine_; }  // user requests: mute, search, count, switches

 private:
  DecisionEngine engine_;
};

}  // namespace t4t
