#pragma once
// The model options shared by commands: --model, --classes, --emb, and the model input size. With a
// checkpoint, what the flags leave out comes from the file (t4t/checkpoint/model_config.h).
#include <CLI/CLI.hpp>

#include <memory>
#include <string>

#include "t4t/core/config.h"
#include "t4t/model/config.h"
#include "t4t/runtime/segmenter.h"

namespace t4t {
struct StateDict;
}

namespace t4t::cli {

// The model a command runs and the checkpoint's weights it was read from (null: no checkpoint),
// handed on so that the checkpoint is read once.
struct CheckpointModel {
  ModelConfig config;
  std::shared_ptr<const StateDict> weights;
};

struct ModelArgs {
  std::string model = "pvt_tiny";
  std::string classes = "12,13";
  int emb = 64;
  // set by add_model_options, to tell a flag given from its default
  const CLI::Option* model_flag = nullptr;
  const CLI::Option* classes_flag = nullptr;
  const CLI::Option* emb_flag = nullptr;
  // --random-weights (add_weights_options): run the model with random weights instead of the demo model's
  bool random_weights = false;
  ModelConfig config() const;  // the flags as given or defaulted; validates (throws t4t::Error)
  // The model `checkpoint` holds (its state dict's keys and shapes) where no flag was given; a given
  // flag that disagrees with the file throws t4t::Error naming both. Without a checkpoint: config().
  ModelConfig config_for(const std::string& checkpoint) const;
  // The same from the checkpoint's weights already read (`source` names them in messages).
  ModelConfig config_for(const StateDict& weights, const std::string& source) const;
  // config_for(checkpoint) with the weights it read.
  CheckpointModel model_of(const std::string& checkpoint) const;
};

void add_model_options(CLI::App* cmd, ModelArgs& args);

// --checkpoint and --random-weights of a command that runs the model (segment, assist, bench, sim-bench).
void add_weights_options(CLI::App* cmd, ModelArgs& args, std::string& checkpoint);

// The checkpoint a model-running command uses: `checkpoint` when given; else "" (random weights) with
// --random-weights; else the shipped demo model (demo_checkpoint(), t4t/core/paths.h), noted on stderr
// as `command`. Throws t4t::Error for --checkpoint with --random-weights, for model flags (--model,
// --classes, --emb) with neither (they describe a model the demo is not), and when the demo model is
// not installed.
std::string weights_for(const ModelArgs& model, const std::string& checkpoint, const std::string& command);

// The model input size HEIGHTxWIDTH: `size` when its flag was given (or there is no checkpoint),
// else the size.txt beside the checkpoint (noted on stderr), else `size` (the flag's default).
std::string input_size_for(const CLI::Option* size_flag, const std::string& size, const std::string& checkpoint);

// The encoder of train/eval: --model when given, else the config's MODEL.BACKBONE, else pvt_tiny.
std::string encoder_from(const std::string& model_flag, const Config& config);

// The dual-head segmenter of the assistance commands (transparency head, general head) at the model
// input size `size` (HEIGHTxWIDTH); without a checkpoint it warns `random_note` on stderr.
std::unique_ptr<FrameSegmenter> make_dual_head_segmenter(const ModelArgs& model, const std::string& checkpoint,
                                                         const std::string& size, const std::string& device,
                                                         const std::string& dtype, int threads,
                                                         const std::string& random_note,
                                                         std::optional<ConditionOptions> condition = std::nullopt);

}  // namespace t4t::cli
