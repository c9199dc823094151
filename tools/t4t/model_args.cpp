#include "model_args.h"

#include <iostream>

#include "command.h"
#include "t4t/checkpoint/model_config.h"
#include "t4t/core/error.h"
#include "t4t/core/paths.h"

namespace t4t::cli {

void add_model_options(CLI::App* cmd, ModelArgs& args) {
  args.model_flag = cmd->add_option("--model", args.model,
                                    "encoder: pvt_tiny, pvt_small, pvt_medium, pvt_large, pvtv2_b1, pvtv2_b2, pvtv2_b3 "
                                    "(default: the checkpoint's, else pvt_tiny)")
                        ->capture_default_str();
  args.classes_flag = cmd->add_option("--classes", args.classes,
                                      "classes per head, comma-separated (12,13 = Trans10K-v2 + Stanford2D3D; "
                                      "default: the checkpoint's)")
                          ->capture_default_str();
  args.emb_flag = cmd->add_option("--emb", args.emb, "decoder embedding width (default: the checkpoint's)")->capture_default_str();
}

void add_weights_options(CLI::App* cmd, ModelArgs& args, std::string& checkpoint) {
  cmd->add_option("--checkpoint", checkpoint, "model checkpoint (.pth); default: the shipped demo model");
  cmd->add_flag("--random-weights", args.random_weights,
                "no checkpoint: the model the flags describe (--model, --classes, --emb) with random weights");
}

std::string weights_for(const ModelArgs& model, const std::string& checkpoint, const std::string& command) {
  if (!checkpoint.empty()) {
    if (model.random_weights) throw Error("--checkpoint '" + checkpoint + "' and --random-weights exclude each other");
    return checkpoint;
  }
  if (model.random_weights) return "";
  for (const CLI::Option* flag : {model.model_flag, model.classes_flag, model.emb_flag})
    if (flag && flag->count() > 0)
      throw Error(flag->get_name() + " " + flag->as<std::string>() +
                  " without --checkpoint: give that model's --checkpoint, or --random-weights to run it with random "
                  "weights (with none of them, " + command + " runs the shipped demo model)");
  const std::filesystem::path demo = demo_checkpoint();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(demo, ec))
    throw Error("no --checkpoint given, and the shipped demo model is not at '" + demo.string() +
                "' (the data folder: $T4T_DATA_DIR, else <t4t's folder>/../share/t4t, else the source tree): give "
                "--checkpoint, or --random-weights for random weights");
  std::cerr << command << ": the shipped demo model '" << demo.string()
            << "' (no --checkpoint given; --random-weights for random weights)\n";
  return demo.string();
}

ModelConfig ModelArgs::config_for(const std::string& checkpoint) const { return model_of(checkpoint).config; }

CheckpointModel ModelArgs::model_of(const std::string& checkpoint) const {
  if (checkpoint.empty()) return {config(), nullptr};
  auto weights = std::make_shared<const StateDict>(load_state_dict(checkpoint));
  return {config_for(*weights, checkpoint), weights};
}

ModelConfig ModelArgs::config_for(const StateDict& weights, const std::string& checkpoint) const {
  ModelConfig c = config();
  const ModelConfig file = model_config_of(weights, checkpoint);
  auto given = [](const CLI::Option* o) { return o && o->count() > 0; };
  auto disagree = [&](const std::string& flag, const std::string& value, const std::string& held) {
    throw Error("'" + checkpoint + "' holds " + file.describe() + ", but " + flag + " " + value + " asks for " + held +
                ": leave " + flag + " out to take the checkpoint's");
  };
  if (!given(model_flag)) c.encoder = file.encoder;
  else if (c.encoder != file.encoder) disagree("--model", model, "a " + c.encoder + " encoder");
  if (!given(classes_flag)) c.classes = file.classes;
  else if (c.classes != file.classes) disagree("--classes", classes, "heads of " + classes + " classes");
  if (!given(emb_flag)) c.emb = file.emb;
  else if (c.emb != file.emb) disagree("--emb", std::to_string(emb), "a decoder of width " + std::to_string(emb));
  return c;
}

std::string input_size_for(const CLI::Option* size_flag, const std::string& size, const std::string& checkpoint) {
  if ((size_flag && size_flag->count() > 0) || checkpoint.empty()) return size;
  const auto beside = input_size_beside(checkpoint);
  if (!beside) return size;
  const std::string s = std::to_string(beside->first) + "x" + std::to_string(beside->second);
  std::cerr << "model input size " << s << " (the size.txt beside '" << checkpoint << "'; "
            << (size_flag ? size_flag->get_name() : std::string("--size")) << " overrides it)\n";
  return s;
}

ModelConfig ModelArgs::config() const {
  ModelConfig c;
  encoder_spec(model);  // validates the name
  c.encoder = model;
  c.classes = parse_int_list(classes, "--classes");
  for (int n : c.classes)
    if (n <= 0 || n > 1024) throw Error("--classes: " + std::to_string(n) + " is not a valid class count (1..1024)");
  if (emb <= 0 || emb % 2 != 0) throw Error("--emb: " + std::to_string(emb) + " must be a positive even number (e.g. 64)");
  c.emb = emb;
  return c;
}

std::string encoder_from(const std::string& model_flag, const Config& config) {
  const std::string name = !model_flag.empty()             ? model_flag
                           : !config.model.backbone.empty() ? model_architecture(config)
                                                            : "pvt_tiny";
  encoder_spec(name);  // validates
  return name;
}

std::unique_ptr<FrameSegmenter> make_dual_head_segmenter(const ModelArgs& model, const std::string& checkpoint,
                                                         const std::string& size, const std::string& device,
                                                         const std::string& dtype, int threads,
                                                         const std::string& random_note,
                                                         std::optional<ConditionOptions> condition) {
  const auto [config, weights] = model.model_of(checkpoint);
  if (config.classes.size() != 2)
    throw Error("--classes: the assistance system needs a dual-head model (transparency, general), got " +
                std::to_string(config.classes.size()) + " head(s)");
  const auto [h, w] = parse_size(size);
  check_input_size(h, w);
  SegmenterOptions so = segmenter_options(config, checkpoint, weights);
  so.height = h;
  so.width = w;
  so.device = device;
  so.dtype = dtype;
  so.threads = threads;
  so.condition = std::move(condition);
  auto segmenter = make_model_frame_segmenter(so);
  if (checkpoint.empty()) std::cerr << random_note << "\n";  // only with --random-weights (weights_for)
  return segmenter;
}

}  // namespace t4t::cli
