// t4t export: the model as an ONNX graph for deployment runtimes (ONNX Runtime, TensorRT, OpenVINO).
#include <torch/torch.h>

#include <iostream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "command.h"
#include "model_args.h"
#include "t4t/core/error.h"
#include "t4t/export/onnx.h"
#include "t4t/runtime/inference.h"

namespace t4t::cli {
namespace {
struct ExportArgs {
  ModelArgs model;
  std::string checkpoint, format = "onnx", out, size = "512x512";
  const CLI::Option* size_flag = nullptr;
  bool dynamic = false, json = false;
};

int run_export(const ExportArgs& a) {
  if (a.format != "onnx") throw Error("--format '" + a.format + "' is not supported; expected: onnx");
  const std::string checkpoint = weights_for(a.model, a.checkpoint, "t4t export");
  const CheckpointModel cm = a.model.model_of(checkpoint);
  const auto [h, w] = parse_size(input_size_for(a.size_flag, a.size, checkpoint));
  OnnxExportOptions options;
  options.height = h;
  options.width = w;
  options.dynamic = a.dynamic;
  check_input_size(h, w);
  Trans4Trans model = cm.weights ? build_model(cm.config, *cm.weights, checkpoint, torch::kCPU)
                                 : build_model(cm.config, "", torch::kCPU);
  const OnnxExportSummary s = write_onnx(model, options, a.out);
  const std::string shape = a.dynamic ? "batch x 3 x height x width" : fmt::format("1 x 3 x {} x {}", h, w);
  if (a.json) {
    nlohmann::json j;
    j["out"] = a.out;
    j["format"] = "onnx";
    j["opset"] = 17;
    j["model"] = cm.config.encoder;
    j["classes"] = cm.config.classes;
    j["dynamic"] = a.dynamic;
    j["size"] = {h, w};
    j["input"] = "image";
    j["outputs"] = s.outputs;
    j["nodes"] = s.nodes;
    j["initializers"] = s.initializers;
    j["bytes"] = s.bytes;
    std::cout << j.dump(2) << "\n";
  } else {
    std::string outputs;
    for (size_t k = 0; k < s.outputs.size(); ++k)
      outputs += fmt::format("{}{} ({} classes)", k ? ", " : "", s.outputs[k], cm.config.classes[k]);
    std::cerr << fmt::format("t4t export: wrote '{}' ({:.1f} MB, opset 17, {} nodes): input image [{}], outputs {}\n", a.out,
                             s.bytes / 1e6, s.nodes, shape, outputs);
  }
  return 0;
}
}  // namespace

T4T_COMMAND(export) {
  static ExportArgs args;
  CLI::App* cmd = app.add_subcommand("export", "write the model as an ONNX graph (opset 17; both heads' logits as outputs)");
  add_model_options(cmd, args.model);
  add_weights_options(cmd, args.model, args.checkpoint);
  cmd->add_option("--format", args.format, "onnx (the only format)")->capture_default_str();
  cmd->add_option("--out", args.out, "the file to write (model.onnx)")->required();
  args.size_flag = cmd->add_option("--size", args.size,
                                   "input size HEIGHTxWIDTH, multiples of 32 (default: the size.txt beside the checkpoint, "
                                   "else this)")
                       ->capture_default_str();
  cmd->add_flag("--dynamic", args.dynamic,
                "symbolic batch, height and width (any multiples of 32, at least 64; --size is not used then)");
  cmd->add_flag("--json", args.json, "print a JSON summary on stdout");
  cmd->callback([] { exit_code() = run_export(args); });
}

}  // namespace t4t::cli
