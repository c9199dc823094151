// t4t check: run a checkpoint on the input of a reference I/O file and compare every stored tensor
// (encoder features c1..c4 and head logits out1, out2, ...) with what we compute.
#include <iostream>

#include <fmt/format.h>

#include "command.h"
#include "model_args.h"
#include "t4t/core/error.h"
#include "t4t/runtime/inference.h"

namespace t4t::cli {
namespace {
struct CheckArgs {
  ModelArgs model;
  std::string checkpoint, io;
  double tolerance = 1e-4;
};

int run_check(const CheckArgs& a) {
  const StateDict weights = load_state_dict(a.checkpoint);
  const ModelConfig config = a.model.config_for(weights, a.checkpoint);
  Trans4Trans model = build_model(config, weights, a.checkpoint, torch::kCPU, /*strict=*/true);
  const StateDict io = state_dict_from(read_torch_file(a.io), a.io);
  const at::Tensor* input = io.find("input");
  if (!input) throw Error("'" + a.io + "' has no 'input' tensor");
  torch::InferenceMode guard;
  ModelOutput out = model->forward(input->to(torch::kFloat32), /*return_features=*/true);
  std::vector<std::pair<std::string, torch::Tensor>> ours;
  for (size_t k = 0; k < out.features.size(); ++k) ours.emplace_back("c" + std::to_string(k + 1), out.features[k]);
  for (size_t k = 0; k < out.logits.size(); ++k) ours.emplace_back("out" + std::to_string(k + 1), out.logits[k]);
  bool all_ok = true;
  int compared = 0;
  std::cout << fmt::format("{} on '{}', input {}\n", config.describe(), a.io, c10::str(input->sizes()));
  std::cout << "| tensor | shape | max abs diff | ok |\n|---|---|---|---|\n";
  for (const auto& [name, t] : ours) {
    const at::Tensor* ref = io.find(name);
    if (!ref) continue;
    ++compared;
    if (ref->sizes() != t.sizes()) {
      std::cout << fmt::format("| {} | ours {} vs reference {} | - | NO |\n", name, c10::str(t.sizes()), c10::str(ref->sizes()));
      all_ok = false;
      continue;
    }
    const double diff = (t - ref->to(torch::kFloat32)).abs().max().item<double>();
    const bool ok = diff <= a.tolerance;
    all_ok = all_ok && ok;
    std::cout << fmt::format("| {} | {} | {:.3g} | {} |\n", name, c10::str(t.sizes()), diff, ok ? "yes" : "NO");
  }
  for (const auto& [name, t] : io.entries) {
    bool known = name == "input";
    for (const auto& o : ours) known = known || o.first == name;
    if (!known) std::cout << fmt::format("(not compared: '{}' has no counterpart in this model)\n", name);
  }
  if (compared == 0) throw Error("'" + a.io + "' holds none of c1..c4, out1.. to compare with");
  std::cout << (all_ok ? fmt::format("all {} tensors within {:g}\n", compared, a.tolerance)
                       : fmt::format("MISMATCH: some tensors differ by more than {:g}\n", a.tolerance));
  return all_ok ? 0 : 2;
}
}  // namespace

T4T_COMMAND(check) {
  static CheckArgs args;
  CLI::App* cmd = app.add_subcommand("check", "compare a checkpoint's outputs with reference tensors written by PyTorch");
  add_model_options(cmd, args.model);
  cmd->add_option("--checkpoint", args.checkpoint, "the model's checkpoint (.pth)")->required();
  cmd->add_option("--io", args.io, "reference tensors: input, c1..c4, out1, out2, ... (.pth)")->required();
  cmd->add_option("--tolerance", args.tolerance, "largest allowed absolute difference")->capture_default_str();
  cmd->callback([] { exit_code() = run_check(args); });
}

}  // namespace t4t::cli
