#include "t4t/t4t.h"

#include "t4t/assist/feedback.h"
#include "t4t/checkpoint/checkpoint.h"
#include "t4t/checkpoint/model_config.h"
#include "t4t/runtime/segmenter.h"

namespace t4t {

std::unique_ptr<FrameSegmenter> load_segmenter(const std::filesystem::path& checkpoint, const LoadOptions& options) {
  const std::string path = checkpoint.string();
  auto weights = std::make_shared<const StateDict>(load_state_dict(path));
  const ModelConfig config = model_config_of(*weights, path);
  check(config.classes.size() == 2, "'" + path + "' holds a model with " + std::to_string(config.classes.size()) +
                                        " head(s); the assistance system needs two (transparency, general)");
  SegmenterOptions so = segmenter_options(config, path, weights);
  if (options.height > 0 || options.width > 0) {
    so.height = options.height;
    so.width = options.width;
  } else if (const auto own = input_size_beside(path)) {
    so.height = static_cast<int>(own->first);
    so.width = static_cast<int>(own->second);
  }
  check(so.height > 0 && so.width > 0 && so.height % 32 == 0 && so.width % 32 == 0,
        "LoadOptions: the input size " + std::to_string(so.height) + "x" + std::to_string(so.width) +
            " must be positive multiples of 32");
  so.device = options.device;
  so.dtype = options.dtype;
  so.threads = options.threads;
  return make_model_frame_segmenter(so);
}

Assistant::Assistant(const AssistSettings& settings, bool has_depth) : engine_(settings, has_depth) {}

std::vector<Message> Assistant::add_frame(double t, const FrameSegmentation& masks, const cv::Mat& depth_m) {
  const AssistSettings& s = engine_.settings();
  const FrameMeasures m = measure_frame(masks, depth_m, s.obstacle_exclude_path, engine_.count_keys(), s.object_min_area);
  return engine_.add_frame(t, m);
}

std::vector<Message> Assistant::flush(double t) { return engine_.flush(t); }

std::string Assistant::text(const Message& message) const { return message_text(message, engine_.settings()); }

}  // namespace t4t
