#pragma once
// What `t4t eval`, `t4t calibrate` and `t4t robust` share (defined in cmd_eval.cpp): their options, and
// the split, the model with its checkpoint, the head and the evaluation options they set up.
#include <CLI/CLI.hpp>

#include <memory>
#include <string>
#include <vector>

#include "t4t/checkpoint/model_config.h"
#include "t4t/core/config.h"
#include "t4t/data/dataset.h"
#include "t4t/eval/evaluate.h"
#include "t4t/model/trans4trans.h"
#include "t4t/runtime/predict.h"

namespace t4t::cli {

struct EvalArgs {
  std::string config, dataset, data_root, split = "val", checkpoint, size, scales = "1", save_predictions;
  std::string confusion_plot;
  std::string dtype = "float32";  // --dtype (eval, robust)
  std::string model, classes;
  int emb = 0, head = 0, workers = 2, threads = 0;
  bool flip = false, json = false, original_resolution = false;
  std::vector<std::string> overrides;
  std::string command = "eval";  // which command runs (for messages)
  std::vector<std::string> corrupt;  // --corrupt NAME:SEVERITY ... (t4t/data/corrupt.h)
  uint64_t corrupt_seed = 0;         // --corrupt-seed
  bool condition = false;            // --condition (t4t/data/condition.h)
  std::string condition_denoise;     // --condition-denoise gaussian|nlm (implies --condition)
};

struct EvalSetup {
  Config cfg;
  std::string checkpoint;
  std::shared_ptr<const SegmentationDataset> ds;
  ModelConfig mc;
  Trans4Trans model{nullptr};
  Trans4Trans reference{nullptr};  // see prepare_eval: the same weights in float32, for the agreement
  size_t head = 0;
  EvalOptions eo;
  PredictOptions po;
};

// Reads the config, the split and the checkpoint (the model is the checkpoint's); throws t4t::Error.
// With a lower --dtype and `float32_reference`, also the same weights in float32 (EvalSetup::reference).
EvalSetup prepare_eval(const EvalArgs& args, bool float32_reference = false);

// The options eval, calibrate and robust share (the split's and the head's help differ).
void add_eval_options(CLI::App* cmd, EvalArgs& args, const std::string& split_help, const std::string& head_help);
// --dtype (eval and robust): the precision the model runs in.
void add_dtype_option(CLI::App* cmd, EvalArgs& args);
// --corrupt and --corrupt-seed (eval and robust).
void add_corrupt_options(CLI::App* cmd, EvalArgs& args);
// "gaussian_noise, shot_noise, ..." (the suite's names, for help texts).
std::string corruption_names();

}  // namespace t4t::cli
