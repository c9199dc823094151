// t4t info: parameters and multiply-accumulates of a model, in the paper's convention and in full.
#include <nlohmann/json.hpp>

#include <iostream>

#include <fmt/format.h>

#include "command.h"
#include "model_args.h"
#include "t4t/model/complexity.h"

namespace t4t::cli {
namespace {
struct InfoArgs {
  ModelArgs model;
  std::string size = "512x512", checkpoint;
  const CLI::Option* size_flag = nullptr;
  bool json = false;
};

int run_info(const InfoArgs& a) {
  const ModelConfig config = a.model.config_for(a.checkpoint);
  const auto [h, w] = parse_size(input_size_for(a.size_flag, a.size, a.checkpoint));
  check_input_size(h, w);
  const Complexity c = count_complexity(config, h, w);
  if (a.json) {
    nlohmann::json j;
    j["model"] = config.encoder;
    j["classes"] = config.classes;
    j["emb"] = config.emb;
    j["size"] = {h, w};
    j["paper"] = {{"gmacs", c.macs / 1e9}, {"mparams", c.params / 1e6}};
    j["full"] = {{"gmacs", c.full_macs() / 1e9}, {"attention_gmacs", c.attention_macs / 1e9}, {"mparams", c.params_full / 1e6}};
    nlohmann::json parts = nlohmann::json::array();
    for (const auto& p : c.parts)
      parts.push_back({{"name", p.name}, {"gmacs", p.macs / 1e9}, {"attention_gmacs", p.attention_macs / 1e9},
                       {"mparams", p.params / 1e6}});
    j["parts"] = parts;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << fmt::format("{} at {}x{}\n\n", config.describe(), h, w);
  std::cout << "| convention | GMACs (paper: \"GFLOPs\") | MParams |\n|---|---|---|\n";
  std::cout << fmt::format("| paper (Conv2d + Linear; no pos. embeddings, no LayerNorms) | {:.2f} | {:.2f} |\n", c.macs / 1e9,
                           c.params / 1e6);
  std::cout << fmt::format("| full (+ attention products; all parameters) | {:.2f} | {:.2f} |\n\n", c.full_macs() / 1e9,
                           c.params_full / 1e6);
  std::cout << "| part | GMACs | attention GMACs | MParams |\n|---|---|---|---|\n";
  for (const auto& p : c.parts)
    std::cout << fmt::format("| {} | {:.3f} | {:.3f} | {:.3f} |\n", p.name, p.macs / 1e9, p.attention_macs / 1e9, p.params / 1e6);
  return 0;
}
}  // namespace

T4T_COMMAND(info) {
  static InfoArgs args;
  CLI::App* cmd = app.add_subcommand("info", "parameters and multiply-accumulates of a model (paper convention and full)");
  add_model_options(cmd, args.model);
  cmd->add_option("--checkpoint", args.checkpoint, "describe the model this checkpoint holds (read from its keys and shapes)");
  args.size_flag = cmd->add_option("--size", args.size,
                                   "input size HEIGHTxWIDTH, multiples of 32 (default: the size.txt beside the checkpoint, else this)")
                       ->capture_default_str();
  cmd->add_flag("--json", args.json, "print JSON");
  cmd->callback([] { exit_code() = run_info(args); });
}

}  // namespace t4t::cli
