#include "t4t/runtime/segmenter.h"

#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

#include "t4t/core/error.h"
#include "t4t/model/config.h"
#include "t4t/runtime/inference.h"

namespace t4t {

SegmenterOptions segmenter_options(const ModelConfig& config, const std::string& checkpoint,
                                   std::shared_ptr<const StateDict> weights) {
  SegmenterOptions o;
  o.model = config.encoder;
  o.classes = config.classes;
  o.emb = config.emb;
  o.checkpoint = checkpoint;
  o.weights = std::move(weights);
  return o;
}

struct ModelSegmenter::Impl {
  SegmenterOptions options;
  torch::Device device{torch::kCPU};
  torch::ScalarType dtype = torch::kFloat32;
  Trans4Trans model{nullptr};
  ConditionReport last_condition;
};

ModelSegmenter::ModelSegmenter(const SegmenterOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  check_input_size(options.height, options.width);
  if (options.condition) check_condition_options(*options.condition);
  if (options.threads > 0) torch::set_num_threads(options.threads);
  impl_->device = parse_device(options.device);
  impl_->dtype = inference_dtype(options.dtype, impl_->device);
  ModelConfig config;
  config.encoder = options.model;
  config.classes = options.classes;
  config.emb = options.emb;
  if (options.checkpoint.empty())
    spdlog::warn("no checkpoint given: {} runs with RANDOM weights, its masks mean nothing", config.describe());
  impl_->model = options.weights ? build_model(config, *options.weights, options.checkpoint, impl_->device)
                                 : build_model(config, options.checkpoint, impl_->device);
  to_precision(impl_->model, impl_->dtype, options.checkpoint);
}

ModelSegmenter::~ModelSegmenter() = default;

const SegmenterOptions& ModelSegmenter::options() const { return impl_->options; }

const ConditionReport& ModelSegmenter::last_condition() const { return impl_->last_condition; }

void ModelSegmenter::set_condition(const std::optional<ConditionOptions>& condition) {
  if (condition) check_condition_options(*condition);
  impl_->options.condition = condition;
}

std::vector<cv::Mat> ModelSegmenter::segment_heads(const cv::Mat& bgr) {
  torch::InferenceMode guard;
  const SegmenterOptions& o = impl_->options;
  cv::Mat frame = bgr;
  impl_->last_condition = ConditionReport{};
  if (o.condition) {
    // at the model's input size, as the robustness benchmark measures it (noise and levels are
    // measured on what the model sees)
    check(!bgr.empty() && bgr.type() == CV_8UC3, "expected an 8-bit colour image");
    if (frame.rows != o.height || frame.cols != o.width)
      cv::resize(bgr, frame, cv::Size(o.width, o.height), 0, 0, cv::INTER_LINEAR);
    frame = condition_image(frame, *o.condition, &impl_->last_condition);
  }
  torch::Tensor input = image_to_input(frame, o.height, o.width).to(impl_->device, activation_dtype(impl_->dtype));
  ModelOutput out = impl_->model->forward(input);
  std::vector<cv::Mat> ids;
  for (const auto& l : out.logits) ids.push_back(logits_to_ids(l, bgr.size()));
  return ids;
}

namespace {
class DualHeadFrameSegmenter : public FrameSegmenter {
 public:
  explicit DualHeadFrameSegmenter(const SegmenterOptions& o) : seg_(o) {
    check(o.classes.size() == 2, "the assistance system needs a dual-head model (transparency, general), e.g. "
                                 "--classes 12,13; got " + std::to_string(o.classes.size()) + " head(s)");
  }
  FrameSegmentation segment(const cv::Mat& bgr) override {
    auto ids = seg_.segment_heads(bgr);
    return {ids[0], ids[1]};
  }
  void set_condition(const std::optional<ConditionOptions>& condition) override { seg_.set_condition(condition); }

 private:
  ModelSegmenter seg_;
};
}  // namespace

std::unique_ptr<FrameSegmenter> make_model_frame_segmenter(const SegmenterOptions& options) {
  return std::make_unique<DualHeadFrameSegmenter>(options);
}

}  // namespace t4t
