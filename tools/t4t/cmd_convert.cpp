// t4t convert: read a checkpoint and write it again in the zip format PyTorch's torch.load reads,
// optionally averaged with further checkpoints of the same model, validated against a model, reduced
// to the state dict, or stored in float16.
#include <iostream>

#include <torch/torch.h>

#include "command.h"
#include "model_args.h"
#include "t4t/checkpoint/model_config.h"
#include "t4t/core/error.h"
#include "t4t/runtime/inference.h"

namespace t4t::cli {
namespace {
struct ConvertArgs {
  ModelArgs model;
  std::string checkpoint, out, dtype = "keep";
  std::vector<std::string> average;
  std::vector<double> weights;
  bool validate = false, state_dict_only = false;
};

int run_convert(const ConvertArgs& a, bool model_given) {
  if (!a.weights.empty() && a.average.empty())
    throw Error("--weights: " + std::to_string(a.weights.size()) +
                " given but no --average: weights are for averaging checkpoints");
  pickle::ValuePtr root = read_torch_file(a.checkpoint);
  StateDict sd = state_dict_from(root, a.checkpoint);
  if (!a.average.empty()) {
    std::vector<StateDict> dicts{std::move(sd)};
    std::vector<std::string> sources{a.checkpoint};
    for (const std::string& path : a.average) {
      dicts.push_back(state_dict_from(read_torch_file(path), path));
      sources.push_back(path);
    }
    sd = average_state_dicts(dicts, sources, a.weights);
    std::cout << "averaged " << dicts.size() << " checkpoints" << (a.weights.empty() ? "" : ", weighted") << "\n";
  }
  if (model_given || a.validate) {
    // --validate alone checks the file against the model its own keys and shapes describe
    Trans4Trans model(model_given ? a.model.config() : model_config_of(sd, a.checkpoint));
    const LoadReport report = load_into(*model, sd, /*strict=*/true, a.checkpoint);
    std::cout << "validated against " << model->config.describe() << ": " << report.summary();
  }
  if (a.dtype != "keep") {
    torch::ScalarType target;
    if (a.dtype == "float16" || a.dtype == "fp16" || a.dtype == "half") target = torch::kFloat16;
    else if (a.dtype == "float32" || a.dtype == "fp32") target = torch::kFloat32;
    else if (a.dtype == "bfloat16" || a.dtype == "bf16") target = torch::kBFloat16;
    else throw Error("--dtype: '" + a.dtype + "' is not one of keep, float32, float16, bfloat16");
    for (auto& [k, t] : sd.entries)
      if (t.is_floating_point()) t = t.to(target).contiguous();
  }
  save_state_dict_in_place(a.out, root, sd, a.state_dict_only, a.checkpoint);
  std::cout << "wrote " << sd.size() << " tensors to '" << a.out << "'\n";
  return 0;
}
}  // namespace

T4T_COMMAND(convert) {
  static ConvertArgs args;
  CLI::App* cmd = app.add_subcommand("convert", "read a checkpoint and write it again so that PyTorch loads it");
  CLI::Option* model_opt = cmd->add_option("--model", args.model.model, "validate against this encoder (see t4t info)");
  cmd->add_option("--classes", args.model.classes, "classes per head for validation")->capture_default_str();
  cmd->add_option("--emb", args.model.emb, "decoder embedding width for validation")->capture_default_str();
  cmd->add_option("--checkpoint", args.checkpoint, "input checkpoint (.pth, torch.save zip format)")->required();
  cmd->add_option("--out", args.out, "output checkpoint (.pth)")->required();
  cmd->add_option("--average", args.average,
                  "further checkpoints of the same model: write the element-wise mean of all of them "
                  "(the first one's other contents are kept)");
  cmd->add_option("--weights", args.weights,
                  "with --average: one weight per checkpoint, --checkpoint's first (a weighted mean: an "
                  "average of n endpoints can count as n; a negative weight extrapolates, e.g. --weights=1.5,-0.5)")
      ->delimiter(',');
  cmd->add_option("--dtype", args.dtype, "floating tensors as: keep, float32, float16, bfloat16")->capture_default_str();
  cmd->add_flag("--state-dict-only", args.state_dict_only, "write only the bare state dict");
  cmd->add_flag("--validate", args.validate,
                "load the result into the model (--model/--classes/--emb, else the one its keys and shapes describe)");
  cmd->callback([model_opt] { exit_code() = run_convert(args, model_opt->count() > 0); });
}

}  // namespace t4t::cli
