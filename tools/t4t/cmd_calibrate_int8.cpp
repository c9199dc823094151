// t4t calibrate-int8: the input scales of the int8 mode's products, measured on a labelled split's
// images in float32 and written into a copy of the checkpoint (its "int8_input_scales" entry).
#include <algorithm>
#include <filesystem>
#include <iostream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "command.h"
#include "eval_setup.h"
#include "t4t/core/error.h"
#include "t4t/core/progress.h"
#include "t4t/data/dataset.h"
#include "t4t/model/int8.h"
#include "t4t/runtime/inference.h"

namespace t4t::cli {
namespace {

struct CalibrateInt8Args {
  EvalArgs eval;
  std::string out;
  int images = 32;
  double percentile = 100.0;
};

int run_calibrate_int8(CalibrateInt8Args& a) {
  if (a.images < 1) throw Error("--images must be at least 1, got " + std::to_string(a.images));
  if (a.eval.dtype != "float32") throw Error("calibrate-int8 measures the float32 model; leave --dtype out");
  EvalSetup e = prepare_eval(a.eval);
  const size_t count = std::min(static_cast<size_t>(a.images), e.ds->size());
  if (count == 0) throw Error("the split '" + a.eval.split + "' of '" + a.eval.data_root + "' has no images");
  // images spread evenly over the split, at the evaluation size (each its own when none is set)
  std::vector<torch::Tensor> inputs;
  for (size_t j = 0; j < count; ++j) {
    const size_t i = j * e.ds->size() / count;
    const cv::Mat image = e.ds->read_image(i);
    const cv::Size size = e.eo.size.empty() ? image.size() : e.eo.size;
    inputs.push_back(image_to_input(image, size.height, size.width));
  }
  ProgressBar bar("calibrate-int8", static_cast<int64_t>(count), "img");
  const std::map<std::string, float> scales = calibrate_int8(e.model, inputs, [&](size_t) { bar.advance(); }, a.percentile);
  bar.finish();
  write_int8_scales(e.checkpoint, a.out, scales);
  // the model's input size (size.txt beside a checkpoint) travels with it, unless one is there already
  namespace fs = std::filesystem;
  const fs::path size_in = fs::path(e.checkpoint).parent_path() / "size.txt";
  const fs::path size_out = fs::absolute(a.out).parent_path() / "size.txt";
  std::error_code ec;
  if (fs::exists(size_in) && !fs::exists(size_out)) {
    fs::copy_file(size_in, size_out, ec);
    if (!ec) std::cerr << "calibrate-int8: copied the model's input size to '" << size_out.string() << "'\n";
  }
  std::cerr << fmt::format("calibrate-int8: {} products' input scales from {} images of {} {}, written with the weights to '{}'\n",
                           scales.size(), count, e.ds->name(), a.eval.split, a.out);
  if (a.eval.json) {  // add_eval_options' --json
    nlohmann::json j = {{"checkpoint", e.checkpoint}, {"out", a.out},         {"images", count},
                        {"split", a.eval.split},   {"percentile", a.percentile}};
    for (const auto& [name, s] : scales) j["input_scales"][name] = s;
    std::cout << j.dump(2) << "\n";
  }
  return 0;
}

}  // namespace

T4T_COMMAND(calibrate_int8) {
  static CalibrateInt8Args args;
  CLI::App* cmd = app.add_subcommand(
      "calibrate-int8", "input scales for --dtype int8 from a labelled split, written into a copy of the checkpoint");
  args.eval.command = "calibrate-int8";
  add_eval_options(cmd, args.eval, "the split whose images calibrate (val or test); score another one",
                   "unused (every head's products are calibrated)");
  cmd->add_option("--out", args.out, "the calibrated checkpoint (.pth): the input's contents and the scales")->required();
  cmd->add_option("--percentile", args.percentile,
                  "scale each input by this percentile of |value| per image (100: the largest; 99.99 lets the rarest saturate)")
      ->capture_default_str();
  cmd->add_option("--images", args.images, "images of the split to calibrate on, spread evenly over it")->capture_default_str();
  cmd->callback([] { exit_code() = run_calibrate_int8(args); });
}

}  // namespace t4t::cli
