#pragma once
// The model options shared by commands: --model, --classes, --emb.
#include <CLI/CLI.hpp>

#include <memory>
#include <string>

#include "t4t/core/config.h"
#include "t4t/model/config.h"
#include "t4t/runtime/segmenter.h"

namespace t4t::cli {

struct ModelArgs {
  std::string model = "pvt_tiny";
  std::string classes = "12,13";
  int emb = 64;
  ModelConfig config() const;  // validates (throws t4t::Error)
};

void add_model_options(CLI::App* cmd, ModelArgs& args);

// The encoder of train/eval: --model when given, else the config's MODEL.BACKBONE, else pvt_tiny.
std::string encoder_from(const std::string& model_flag, const Config& config);

// The dual-head segmenter of the assistance commands (transparency head, general head) at the model
// input size `size` (HEIGHTxWIDTH); without a checkpoint it warns `random_note` on stderr.
std::unique_ptr<FrameSegmenter> make_dual_head_segmenter(const ModelArgs& model, const std::string& checkpoint,
                                                         const std::string& size, const std::string& device,
                                                         const std::string& dtype, int threads,
                                                         const std::string& random_note);

}  // namespace t4t::cli
