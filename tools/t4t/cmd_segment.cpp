// t4t segment: segment images with every head of a model; per image and head a palette PNG mask
// at the image's own size and a colour overlay.
#include <iostream>

#include <spdlog/spdlog.h>

#include "command.h"
#include "model_args.h"
#include "t4t/core/error.h"
#include "t4t/core/image_io.h"
#include "t4t/core/progress.h"
#include "t4t/data/classes.h"
#include "t4t/runtime/inference.h"
#include "t4t/runtime/segmenter.h"

namespace t4t::cli {
namespace {
struct SegmentArgs {
  ModelArgs model;
  std::string checkpoint, input, out, size = "512x512", palette, device = "cpu", dtype = "float32";
  const CLI::Option* size_flag = nullptr;
  bool condition = false;
};

int run_segment(const SegmentArgs& a) {
  const std::string checkpoint = weights_for(a.model, a.checkpoint, "t4t segment");
  const auto [config, weights] = a.model.model_of(checkpoint);
  const auto [h, w] = parse_size(input_size_for(a.size_flag, a.size, checkpoint));
  check_input_size(h, w);
  std::vector<ClassSet> palettes;
  if (!a.palette.empty()) {
    for (const auto& name : split(a.palette, ',')) palettes.push_back(class_set(name));
    if (palettes.size() != config.classes.size())
      throw Error("--palette names " + std::to_string(palettes.size()) + " class sets for a model with " +
                  std::to_string(config.classes.size()) + " heads");
  } else {
    for (int n : config.classes) palettes.push_back(class_set_for(n));
  }
  std::vector<fs::path> images;
  const fs::path input(a.input);
  std::error_code ec;
  if (fs::is_directory(input, ec)) {
    images = list_files(input, {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp"});
    if (images.empty()) throw Error("no images (.jpg, .png, ...) in folder '" + a.input + "'");
  } else if (fs::exists(input, ec)) {
    images.push_back(input);
  } else {
    throw Error("--input: '" + a.input + "' does not exist");
  }
  SegmenterOptions opts = segmenter_options(config, checkpoint, weights);
  opts.height = static_cast<int>(h);
  opts.width = static_cast<int>(w);
  opts.device = a.device;
  opts.dtype = a.dtype;
  if (a.condition) opts.condition = ConditionOptions{};
  ModelSegmenter segmenter(opts);
  ensure_directory(a.out);
  ProgressBar bar("segment", static_cast<int64_t>(images.size()), "img");
  int failed = 0;
  for (const auto& path : images) {
    cv::Mat bgr;
    try {
      bgr = read_image(path);
    } catch (const Error& e) {
      spdlog::error("{}", e.what());
      ++failed;
      bar.advance();
      continue;
    }
    const std::vector<cv::Mat> ids = segmenter.segment_heads(bgr);
    if (a.condition) spdlog::info("{}: input conditioning: {}", path.filename().string(), segmenter.last_condition().describe());
    const std::string stem = path.stem().string();
    for (size_t k = 0; k < ids.size(); ++k) {
      const std::string tag = ids.size() == 1 ? "" : "_head" + std::to_string(k + 1);
      write_palette_png(fs::path(a.out) / (stem + tag + "_mask.png"), ids[k], palettes[k].palette_rgb);
      write_image(fs::path(a.out) / (stem + tag + "_overlay.jpg"), overlay_ids(bgr, ids[k], palettes[k].palette_rgb));
    }
    bar.advance();
  }
  bar.finish();
  std::cout << "wrote masks and overlays of " << images.size() - failed << " image(s) to '" << a.out << "'"
            << (checkpoint.empty() ? " (RANDOM weights: --random-weights)" : "") << "\n";
  if (failed) throw Error(std::to_string(failed) + " image(s) could not be read (see above)");
  return 0;
}
}  // namespace

T4T_COMMAND(segment) {
  static SegmentArgs args;
  CLI::App* cmd = app.add_subcommand("segment", "segment images: a palette mask and an overlay per image and head");
  add_model_options(cmd, args.model);
  add_weights_options(cmd, args.model, args.checkpoint);
  cmd->add_option("--input", args.input, "an image or a folder of images")->required();
  cmd->add_option("--out", args.out, "output folder")->required();
  args.size_flag = cmd->add_option("--size", args.size,
                                   "model input size HEIGHTxWIDTH, multiples of 32 (default: the size.txt beside the checkpoint, else this)")
                       ->capture_default_str();
  cmd->add_option("--palette", args.palette, "class set per head: trans10k, stanford2d3d, cityscapes (default: by class count)");
  cmd->add_option("--device", args.device, "cpu, cuda, cuda:N")->capture_default_str();
  cmd->add_option("--dtype", args.dtype, "float32, bfloat16 or int8 (int8: a checkpoint calibrated by t4t calibrate-int8)")->capture_default_str();
  cmd->add_flag("--condition", args.condition,
                "restore camera-degraded images before the model: salt and pepper replaced, sensor noise smoothed "
                "(t4t/data/condition.h, the condition: defaults of configs/assist.yaml)");
  cmd->callback([] { exit_code() = run_segment(args); });
}

}  // namespace t4t::cli
