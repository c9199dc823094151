#include "model_args.h"

#include <iostream>

#include "command.h"
#include "t4t/core/error.h"

namespace t4t::cli {

void add_model_options(CLI::App* cmd, ModelArgs& args) {
  cmd->add_option("--model", args.model,
                  "encoder: pvt_tiny, pvt_small, pvt_medium, pvt_large, pvtv2_b1, pvtv2_b2, pvtv2_b3")
      ->capture_default_str();
  cmd->add_option("--classes", args.classes, "classes per head, comma-separated (12,13 = Trans10K-v2 + Stanford2D3D)")
      ->capture_default_str();
  cmd->add_option("--emb", args.emb, "decoder embedding width")->capture_default_str();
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
                                                         const std::string& random_note) {
  const ModelConfig config = model.config();
  if (config.classes.size() != 2)
    throw Error("--classes: the assistance system needs a dual-head model (transparency, general), got " +
                std::to_string(config.classes.size()) + " head(s)");
  const auto [h, w] = parse_size(size);
  check_input_size(h, w);
  SegmenterOptions so;
  so.model = config.encoder;
  so.classes = config.classes;
  so.emb = config.emb;
  so.checkpoint = checkpoint;
  so.height = h;
  so.width = w;
  so.device = device;
  so.dtype = dtype;
  so.threads = threads;
  auto segmenter = make_model_frame_segmenter(so);
  if (checkpoint.empty()) std::cerr << random_note << "\n";
  return segmenter;
}

}  // namespace t4t::cli
