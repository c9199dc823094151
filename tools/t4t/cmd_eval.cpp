// t4t eval: the published metrics (pixel accuracy, per-class IoU, mIoU) on a split, with optional
// multi-scale and flipped testing, a per-class table, JSON, prediction PNGs and a confusion-matrix image.
#include <iostream>

#include <fmt/format.h>

#include "command.h"
#include "model_args.h"
#include "t4t/core/config.h"
#include "t4t/core/error.h"
#include "t4t/core/fs.h"
#include "t4t/data/dataset.h"
#include "t4t/data/from_config.h"
#include "t4t/eval/evaluate.h"
#include "t4t/eval/metrics.h"
#include "t4t/eval/plot.h"
#include "t4t/runtime/inference.h"
#include "t4t/runtime/predict.h"

namespace t4t::cli {
namespace {
struct EvalArgs {
  std::string config, dataset, data_root, split = "val", checkpoint, size, scales = "1", save_predictions;
  std::string confusion_plot;
  std::string model, classes;
  int emb = 0, head = 0, workers = 2, threads = 0;
  bool flip = false, json = false, original_resolution = false;
  std::vector<std::string> overrides;
};

int run_eval(const EvalArgs& a) {
  Config cfg = a.config.empty() ? Config{} : load_config(a.config);
  apply_overrides(cfg, a.overrides);
  if (!a.dataset.empty()) cfg.dataset.name = a.dataset;
  if (!a.data_root.empty()) cfg.dataset.root = a.data_root;
  if (cfg.dataset.name.empty()) throw Error("no dataset given (--dataset or DATASET.NAME)");
  if (cfg.dataset.root.empty()) throw Error("no data root given (--data-root or DATASET.ROOT)");
  const std::string checkpoint = !a.checkpoint.empty() ? a.checkpoint : cfg.test.test_model_path;
  if (checkpoint.empty()) throw Error("no checkpoint given (--checkpoint or TEST.TEST_MODEL_PATH)");
  if (!a.confusion_plot.empty()) {  // fail before the evaluation, not after it
    const fs::path plot(a.confusion_plot);
    if (fs::is_directory(plot)) throw Error("--confusion-plot '" + a.confusion_plot + "' is a folder; give a .png file");
    if (plot.has_parent_path()) ensure_directory(plot.parent_path());
  }
  if (a.threads > 0) torch::set_num_threads(a.threads);
  std::shared_ptr<const SegmentationDataset> ds(make_dataset(cfg.dataset, a.split));

  ModelConfig mc;
  mc.encoder = encoder_from(a.model, cfg);
  mc.classes = !a.classes.empty() ? parse_int_list(a.classes, "--classes") : std::vector<int>{ds->num_classes()};
  mc.emb = a.emb > 0 ? a.emb : cfg.model.emb_channels;
  Trans4Trans model = build_model(mc, checkpoint, torch::kCPU, /*strict=*/true);
  // which head scores this dataset: --head, else the one with the dataset's class count
  size_t head = 0;
  if (a.head > 0) {
    head = static_cast<size_t>(a.head - 1);
    if (head >= mc.classes.size()) throw Error("--head " + std::to_string(a.head) + ": the model has " + std::to_string(mc.classes.size()) + " head(s)");
  } else {
    bool found = false;
    for (size_t k = 0; k < mc.classes.size() && !found; ++k)
      if (mc.classes[k] == ds->num_classes()) head = k, found = true;
    if (!found) throw Error(fmt::format("no head of the model has the {} classes of '{}'; give --head", ds->num_classes(), ds->name()));
  }
  if (mc.classes[head] != ds->num_classes())
    throw Error(fmt::format("head {} has {} classes, dataset '{}' has {}", head + 1, mc.classes[head], ds->name(), ds->num_classes()));

  EvalOptions eo;
  if (!a.size.empty()) {
    const auto [h, w] = parse_size(a.size);
    check_input_size(h, w);
    eo.size = cv::Size(static_cast<int>(w), static_cast<int>(h));
  } else if (!cfg.test.crop_size.empty()) {
    eo.size = cv::Size(cfg.test.crop_size.width, cfg.test.crop_size.height);
  }
  eo.original_resolution = a.original_resolution || cfg.test.original_resolution;
  eo.num_workers = a.workers;
  eo.save_predictions_dir = a.save_predictions;
  eo.progress = !a.json;
  eo.normalization = normalization(cfg.dataset);
  PredictOptions po;
  po.scales = parse_double_list(a.scales, "--scales");
  po.flip = a.flip || cfg.test.flip;
  const ConfusionMatrix m = evaluate(ds, make_batch_predictor(model, head, po), eo);
  const std::string protocol = protocol_name(eo);
  if (!a.confusion_plot.empty())
    write_confusion_plot(a.confusion_plot, m, ds->classes().class_names,
                         fmt::format("{} {}, {} head {}: mIoU {:.2f}% (each row: % of the class's labelled pixels)",
                                     ds->name(), a.split, mc.encoder, head + 1, 100.0 * m.mean_iou()));
  if (a.json) {
    nlohmann::json extra = {{"dataset", ds->name()}, {"split", a.split}, {"checkpoint", checkpoint},
                            {"model", mc.encoder}, {"head", head + 1}, {"protocol", protocol},
                            {"scales", po.scales}, {"flip", po.flip}, {"images", ds->size()}};
    std::cout << results_json(m, ds->classes().class_names, extra).dump(2) << "\n";
  } else {
    std::cout << results_table_markdown(m, ds->classes().class_names,
                                        fmt::format("{} {} ({} images), {}, head {}, {}{}", ds->name(), a.split, ds->size(),
                                                    mc.encoder, head + 1, protocol,
                                                    po.scales.size() > 1 || po.flip ? ", multi-scale/flip" : ""));
    if (!a.confusion_plot.empty()) std::cout << "confusion matrix: " << a.confusion_plot << "\n";
  }
  return 0;
}
}  // namespace

T4T_COMMAND(eval) {
  static EvalArgs args;
  CLI::App* cmd = app.add_subcommand("eval", "pixel accuracy, per-class IoU and mIoU of a checkpoint on a split");
  cmd->add_option("--config", args.config, "YAML settings (the reference project's config files are accepted)");
  cmd->add_option("--dataset", args.dataset, "dataset name (see t4t train --help)");
  cmd->add_option("--data-root", args.data_root, "the dataset's root folder");
  cmd->add_option("--split", args.split, "val or test")->capture_default_str();
  cmd->add_option("--checkpoint", args.checkpoint, "model checkpoint (.pth)");
  cmd->add_option("--model", args.model, "encoder (default: the config's MODEL.BACKBONE, else pvt_tiny)");
  cmd->add_option("--classes", args.classes, "classes per head of the checkpoint (default: the dataset's, one head)");
  cmd->add_option("--emb", args.emb, "decoder embedding width");
  cmd->add_option("--head", args.head, "which head (1-based) to score (default: the one with the dataset's classes)");
  cmd->add_option("--size", args.size, "evaluation size HEIGHTxWIDTH (reference protocol: 512x512)");
  cmd->add_option("--scales", args.scales, "test scales, e.g. 0.75,1,1.25")->capture_default_str();
  cmd->add_flag("--flip", args.flip, "also average the mirrored image");
  cmd->add_flag("--original-resolution", args.original_resolution, "score at the label's own resolution");
  cmd->add_option("--save-predictions", args.save_predictions, "write prediction PNGs here");
  cmd->add_option("--confusion-plot", args.confusion_plot,
                  "write the confusion matrix as a PNG heat map (row: labelled class, column: predicted)");
  cmd->add_option("--workers", args.workers, "data-loading threads")->capture_default_str();
  cmd->add_option("--threads", args.threads, "intra-op threads (0: one per available core)");
  cmd->add_option("--set", args.overrides, "override a setting, e.g. --set TEST.FLIP=True");
  cmd->add_flag("--json", args.json, "print JSON");
  cmd->callback([] { exit_code() = run_eval(args); });
}

}  // namespace t4t::cli
