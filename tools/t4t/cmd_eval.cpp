// t4t eval: the published metrics (pixel accuracy, per-class IoU, mIoU) on a split, with optional
// multi-scale and flipped testing, a per-class table, JSON, prediction PNGs and a confusion-matrix image;
// with --corrupt, the same under the corruptions of the robustness benchmark (t4t/data/corrupt.h).
// t4t calibrate: the same pass over a split, keeping the logits, then the per-class logit offsets that
// maximise its mIoU (t4t/eval/calibrate.h), written into the head's last bias.
#include <cmath>
#include <iostream>
#include <mutex>

#include <fmt/format.h>

#include "command.h"
#include "eval_setup.h"
#include "model_args.h"
#include "t4t/core/config.h"
#include "t4t/core/error.h"
#include "t4t/core/fs.h"
#include "t4t/core/paths.h"
#include "t4t/data/dataset.h"
#include "t4t/data/from_config.h"
#include "t4t/checkpoint/checkpoint.h"
#include "t4t/checkpoint/model_config.h"
#include "t4t/eval/calibrate.h"
#include "t4t/eval/evaluate.h"
#include "t4t/eval/metrics.h"
#include "t4t/eval/plot.h"
#include "t4t/eval/robust.h"
#include "t4t/runtime/inference.h"
#include "t4t/kernels/resize.h"
#include "t4t/runtime/predict.h"

namespace t4t::cli {

EvalSetup prepare_eval(const EvalArgs& a, bool float32_reference) {
  EvalSetup e;
  Config& cfg = e.cfg;
  cfg = a.config.empty() ? Config{} : load_config(a.config);
  apply_overrides(cfg, a.overrides);
  if (!a.dataset.empty()) cfg.dataset.name = a.dataset;
  if (!a.data_root.empty()) cfg.dataset.root = a.data_root;
  if (cfg.dataset.name.empty()) throw Error("no dataset given (--dataset or DATASET.NAME)");
  if (cfg.dataset.root.empty()) throw Error("no data root given (--data-root or DATASET.ROOT)");
  std::string& checkpoint = e.checkpoint;
  checkpoint = !a.checkpoint.empty() ? a.checkpoint : cfg.test.test_model_path;
  if (checkpoint.empty()) {  // the shipped demo model
    const fs::path demo = demo_checkpoint();
    std::error_code ec;
    if (!fs::is_regular_file(demo, ec))
      throw Error("no checkpoint given (--checkpoint or TEST.TEST_MODEL_PATH), and the shipped demo model is not at '" +
                  demo.string() + "'");
    checkpoint = demo.string();
    std::cerr << "t4t " << a.command << ": the shipped demo model '" << checkpoint << "' (no --checkpoint or TEST.TEST_MODEL_PATH)\n";
  }
  if (!a.confusion_plot.empty()) {  // fail before the evaluation, not after it
    const fs::path plot(a.confusion_plot);
    if (fs::is_directory(plot)) throw Error("--confusion-plot '" + a.confusion_plot + "' is a folder; give a .png file");
    if (plot.has_parent_path()) ensure_directory(plot.parent_path());
  }
  if (a.threads > 0) torch::set_num_threads(a.threads);
  e.ds = make_dataset(cfg.dataset, a.split);
  const auto& ds = e.ds;

  // The model is the checkpoint's (its keys and shapes); a flag or config that names another is an error
  // here, before any weight is loaded.
  ModelConfig& mc = e.mc;
  const StateDict weights = load_state_dict(checkpoint);
  const ModelConfig held = model_config_of(weights, checkpoint);
  auto disagree = [&](const std::string& what, const std::string& value) {
    throw Error("'" + checkpoint + "' holds " + held.describe() + ", but " + what + " says " + value +
                ": leave it out to take the checkpoint's");
  };
  mc = held;
  if (!a.model.empty() || !cfg.model.backbone.empty()) {
    const std::string named = encoder_from(a.model, cfg);
    if (named != held.encoder) disagree(!a.model.empty() ? "--model" : "the config's MODEL.BACKBONE", named);
  }
  if (!a.classes.empty() && parse_int_list(a.classes, "--classes") != held.classes) disagree("--classes", a.classes);
  if (a.emb > 0 && a.emb != held.emb) disagree("--emb", std::to_string(a.emb));
  e.model = build_model(mc, weights, checkpoint, torch::kCPU, /*strict=*/true);
  e.po.dtype = inference_dtype(a.dtype, torch::kCPU);
  if (e.po.dtype != torch::kFloat32) {
    if (float32_reference) e.reference = build_model(mc, weights, checkpoint, torch::kCPU, /*strict=*/true);
    to_precision(e.model, e.po.dtype, checkpoint);
  }
  // which head scores this dataset: --head, else the one with the dataset's class count
  size_t& head = e.head;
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

  EvalOptions& eo = e.eo;
  if (!a.size.empty()) {
    const auto [h, w] = parse_size(a.size);
    check_input_size(h, w);
    eo.size = cv::Size(static_cast<int>(w), static_cast<int>(h));
  } else if (!cfg.test.crop_size.empty()) {
    eo.size = cv::Size(cfg.test.crop_size.width, cfg.test.crop_size.height);
  } else if (const auto own = input_size_beside(checkpoint)) {  // the model's own input size
    check_input_size(own->first, own->second);
    eo.size = cv::Size(static_cast<int>(own->second), static_cast<int>(own->first));
    if (!a.json) std::cerr << fmt::format("evaluation size {}x{} (the size.txt beside '{}')\n", own->first, own->second, checkpoint);
  }
  eo.original_resolution = a.original_resolution || cfg.test.original_resolution;
  eo.num_workers = a.workers;
  eo.save_predictions_dir = a.save_predictions;
  eo.progress = !a.json;
  eo.normalization = normalization(cfg.dataset);
  if (a.condition || !a.condition_denoise.empty()) {
    ConditionOptions c;
    if (!a.condition_denoise.empty()) c.denoise_method = a.condition_denoise;
    if (!is_denoise_method(c.denoise_method))
      throw Error("--condition-denoise: '" + c.denoise_method + "' is not a method; expected " + denoise_method_names());
    eo.condition = c;
  }
  PredictOptions& po = e.po;
  po.scales = parse_double_list(a.scales, "--scales");
  po.flip = a.flip || cfg.test.flip;
  return e;
}

namespace {
// eval --corrupt: the per-class results of each corruption, then the benchmark's summary (t4t/eval/robust.h).
int run_eval_corrupted(const EvalArgs& a, const std::vector<Corruption>& corruptions) {
  if (corruptions.size() > 1 && !a.confusion_plot.empty())
    throw Error("--confusion-plot draws one matrix: give one --corrupt NAME:SEVERITY with it, not " +
                std::to_string(corruptions.size()));
  EvalSetup e = prepare_eval(a);
  const auto& [cfg, checkpoint, ds, mc, model, reference, head, eo, po] = e;
  const BatchPredictor predict = make_batch_predictor(model, head, po);
  RobustnessReport report;
  nlohmann::json results = nlohmann::json::array();
  std::string tables;
  for (const Corruption& c : corruptions) {
    EvalOptions o = eo;
    o.corruption = c;
    o.corruption_seed = a.corrupt_seed;
    if (!eo.save_predictions_dir.empty() && corruptions.size() > 1)
      o.save_predictions_dir = eo.save_predictions_dir / (corruption_info(c.kind).name + "_" + std::to_string(c.severity));
    const ConfusionMatrix m = evaluate(ds, predict, o);
    report.scores.push_back({c, m.mean_iou(), m.pixel_accuracy()});
    if (!a.confusion_plot.empty())
      write_confusion_plot(a.confusion_plot, m, ds->classes().class_names,
                           fmt::format("{} {} corrupted by {}, {} head {}: mIoU {:.2f}%", ds->name(), a.split, c.name(),
                                       mc.encoder, head + 1, 100.0 * m.mean_iou()));
    if (a.json)
      results.push_back(results_json(m, ds->classes().class_names, {{"corruption", c.name()}}));
    else
      tables += results_table_markdown(m, ds->classes().class_names,
                                       fmt::format("{} {} ({} images) corrupted by {} (seed {}), {}, head {}, {}", ds->name(),
                                                   a.split, ds->size(), c.name(), a.corrupt_seed, mc.encoder, head + 1,
                                                   protocol_name(eo))) +
                "\n";
  }
  if (a.json) {
    nlohmann::json extra = {{"dataset", ds->name()}, {"split", a.split}, {"checkpoint", checkpoint},
                            {"model", mc.encoder}, {"head", head + 1}, {"protocol", protocol_name(eo)},
                            {"images", ds->size()}, {"corruption_seed", a.corrupt_seed}, {"results", results}};
    std::cout << robustness_json(report, extra).dump(2) << "\n";
  } else {
    std::cout << tables << robustness_table_markdown(report, "corrupted (no clean score: see t4t robust)");
  }
  return 0;
}

// With a lower precision: the model's predictor, counting the pixels whose class agrees with the
// float32 model's on the same input (`agree` of `pixels`).
BatchPredictor agreement_counting(const EvalSetup& e, std::shared_ptr<std::pair<int64_t, int64_t>> counts) {
  PredictOptions reference_options = e.po;
  reference_options.dtype = torch::kFloat32;
  const BatchPredictor low = make_batch_predictor(e.model, e.head, e.po);
  const BatchPredictor reference = make_batch_predictor(e.reference, e.head, reference_options);
  auto mutex = std::make_shared<std::mutex>();
  return [low, reference, counts, mutex](const Batch& batch, const std::vector<cv::Size>& sizes) {
    std::vector<cv::Mat> ids = low(batch, sizes);
    const std::vector<cv::Mat> ref = reference(batch, sizes);
    int64_t agree = 0, pixels = 0;
    for (size_t i = 0; i < ids.size(); ++i) {
      agree += static_cast<int64_t>(ids[i].total()) - cv::countNonZero(ids[i] != ref[i]);
      pixels += static_cast<int64_t>(ids[i].total());
    }
    std::lock_guard<std::mutex> lock(*mutex);
    counts->first += agree;
    counts->second += pixels;
    return ids;
  };
}

int run_eval(const EvalArgs& a) {
  if (!a.corrupt.empty()) return run_eval_corrupted(a, parse_corruptions(a.corrupt));
  EvalSetup e = prepare_eval(a, /*float32_reference=*/true);
  const auto& [cfg, checkpoint, ds, mc, model, reference, head, eo, po] = e;
  auto counts = std::make_shared<std::pair<int64_t, int64_t>>(0, 0);
  const ConfusionMatrix m =
      evaluate(ds, reference ? agreement_counting(e, counts) : make_batch_predictor(model, head, po), eo);
  const double agreement = counts->second > 0 ? static_cast<double>(counts->first) / counts->second : 1.0;
  const std::string protocol = protocol_name(eo);
  if (!a.confusion_plot.empty())
    write_confusion_plot(a.confusion_plot, m, ds->classes().class_names,
                         fmt::format("{} {}, {} head {}: mIoU {:.2f}% (each row: % of the class's labelled pixels)",
                                     ds->name(), a.split, mc.encoder, head + 1, 100.0 * m.mean_iou()));
  if (a.json) {
    nlohmann::json extra = {{"dataset", ds->name()}, {"split", a.split}, {"checkpoint", checkpoint},
                            {"model", mc.encoder}, {"head", head + 1}, {"protocol", protocol},
                            {"scales", po.scales}, {"flip", po.flip}, {"images", ds->size()},
                            {"dtype", dtype_name(po.dtype)}, {"activations", dtype_name(activation_dtype(po.dtype))}};
    if (reference) extra["argmax_agreement_vs_float32"] = agreement;
    std::cout << results_json(m, ds->classes().class_names, extra).dump(2) << "\n";
  } else {
    std::cout << results_table_markdown(m, ds->classes().class_names,
                                        fmt::format("{} {} ({} images), {}, head {}, {}{}{}", ds->name(), a.split, ds->size(),
                                                    mc.encoder, head + 1, protocol,
                                                    po.scales.size() > 1 || po.flip ? ", multi-scale/flip" : "",
                                                    po.dtype != torch::kFloat32 ? ", " + dtype_name(po.dtype) : ""));
    if (reference)
      std::cout << fmt::format("arg-max agreement with the float32 model: {:.3f}% of {} pixels\n", 100 * agreement,
                               counts->second);
    if (!a.confusion_plot.empty()) std::cout << "confusion matrix: " << a.confusion_plot << "\n";
  }
  return 0;
}

struct CalibrateArgs {
  EvalArgs eval;
  std::string out;
  OffsetSearchOptions search;
  double max_pixels = 4e7;  // logits kept in memory: 4 bytes x classes each
  bool state_dict_only = false;
};

int run_calibrate(const CalibrateArgs& c) {
  const EvalArgs& a = c.eval;
  // the options before the long part, by their flags (search_class_offsets checks them again, unnamed)
  check(c.max_pixels >= 1, fmt::format("--max-pixels: {} is not a pixel count; expected >= 1", c.max_pixels));
  check(c.search.step > 0, fmt::format("--step: {} is not a step; expected > 0", c.search.step));
  check(c.search.max_offset >= 0 && c.search.max_offset <= 100,
        fmt::format("--max-offset: {} is outside 0..100", c.search.max_offset));
  EvalSetup e = prepare_eval(a);
  const int C = e.ds->num_classes();
  // find the tensor to change before the long part
  pickle::ValuePtr root = read_torch_file(e.checkpoint);
  StateDict sd = state_dict_from(root, e.checkpoint);
  // the model loaded the file strictly, so the head's last bias is there under its own name
  const std::string key = e.model->head_name(e.head) + ".pred.bias";
  const at::Tensor* found = sd.find(key);
  if (!found) throw Error("'" + e.checkpoint + "' has no tensor '" + key + "' (the bias of head " + std::to_string(e.head + 1) + "'s last convolution)");
  const at::Tensor old_bias = *found;
  if (old_bias.dim() != 1 || old_bias.size(0) != C || !old_bias.is_floating_point())
    throw Error(fmt::format("'{}': '{}' has shape {} ({}); expected {} floating values", e.checkpoint, key,
                            fmt::join(old_bias.sizes(), "x"), c10::toString(old_bias.scalar_type()), C));

  LogitSamples samples(C);
  std::mutex samples_mutex;
  Trans4Trans model = e.model;  // build_model left it in eval mode
  const double images = static_cast<double>(e.ds->size());
  const size_t head = e.head;
  const PredictOptions po = e.po;
  BatchPredictor predict = [&](const Batch& batch, const std::vector<cv::Size>& sizes) {
    check(!batch.pixels.empty(), "the calibration needs batches of equal-sized images");
    torch::InferenceMode guard;
    const torch::Tensor input = torch::from_blob(const_cast<float*>(batch.pixels.data()),
                                                 {batch.size(), 3, batch.height, batch.width}, torch::kFloat32);
    const torch::Tensor logits = predict_logits(model, head, input, po);
    std::vector<cv::Mat> ids;
    for (int i = 0; i < batch.size(); ++i) {
      const cv::Size size = sizes[i];
      torch::Tensor l = logits[i];
      if (l.size(1) != size.height || l.size(2) != size.width)
        l = kernels::resize_bilinear(l.unsqueeze(0), size.height, size.width, /*align_corners=*/true).squeeze(0);
      l = l.to(torch::kFloat32).contiguous();
      const cv::Mat& label = batch.labels.at(i);
      check(label.size() == size && label.type() == CV_32S, "the calibration needs each image's label at its output size");
      const int64_t area = size.area();
      std::vector<int64_t> labels(static_cast<size_t>(area));
      for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x) labels[static_cast<size_t>(y) * size.width + x] = label.at<int32_t>(y, x);
      const int stride = static_cast<int>(std::max(1.0, std::ceil(images * static_cast<double>(area) / c.max_pixels)));
      {
        std::lock_guard<std::mutex> lock(samples_mutex);
        samples.add_image(l.data_ptr<float>(), labels.data(), area, stride);
      }
      ids.push_back(logits_to_ids(l, size));  // the evaluator's own argmax
    }
    return ids;
  };
  evaluate(e.ds, predict, e.eo);
  const OffsetSearchResult r = search_class_offsets(samples, c.search);

  // the new bias in the file's dtype; the offsets it really holds (after rounding) are the ones scored
  const at::Tensor offsets = torch::tensor(r.offsets, torch::kFloat64);
  const at::Tensor new_bias = (old_bias.to(torch::kFloat64) + offsets).to(old_bias.scalar_type()).contiguous();
  const at::Tensor held = new_bias.to(torch::kFloat64) - old_bias.to(torch::kFloat64);
  std::vector<double> applied(held.data_ptr<double>(), held.data_ptr<double>() + C);
  const ConfusionMatrix after = samples.confusion(applied);
  sd.insert(key, new_bias);
  save_state_dict_in_place(c.out, root, sd, c.state_dict_only, e.checkpoint);

  const auto& names = e.ds->classes().class_names;
  const std::vector<double> iou_before = r.before.iou(), iou_after = after.iou();
  if (a.json) {
    nlohmann::json classes = nlohmann::json::array();
    for (int k = 0; k < C; ++k)
      classes.push_back({{"name", k < static_cast<int>(names.size()) ? names[k] : "class " + std::to_string(k)},
                         {"offset", applied[k]}, {"iou_before", iou_before[k]}, {"iou_after", iou_after[k]}});
    const nlohmann::json j = {{"dataset", e.ds->name()}, {"split", a.split}, {"images", e.ds->size()},
                              {"checkpoint", e.checkpoint}, {"out", c.out}, {"tensor", key},
                              {"model", e.mc.encoder}, {"head", head + 1}, {"protocol", protocol_name(e.eo)},
                              {"pixels", samples.size()}, {"rounds", r.rounds}, {"mIoU_before", r.miou_before},
                              {"mIoU_after", after.mean_iou()}, {"offsets", applied}, {"classes", classes}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format("{} {} ({} images, {} labelled pixels kept), {} head {}, {}\n\n", e.ds->name(), a.split,
                             e.ds->size(), samples.size(), e.mc.encoder, head + 1, protocol_name(e.eo));
    std::cout << "| class | logit offset | IoU before (%) | IoU after (%) |\n|---|---|---|---|\n";
    for (int k = 0; k < C; ++k)
      std::cout << fmt::format("| {} | {:+.3f} | {:.2f} | {:.2f} |\n", k < static_cast<int>(names.size()) ? names[k] : "class " + std::to_string(k),
                               applied[k], 100 * iou_before[k], 100 * iou_after[k]);
    std::cout << fmt::format("| **mean** | | **{:.2f}** | **{:.2f}** |\n\n", 100 * r.miou_before, 100 * after.mean_iou());
    std::cout << fmt::format("wrote '{}' ({} with the offsets added; {} search rounds). These scores are on the split "
                             "the offsets were chosen on: score another split with t4t eval.\n",
                             c.out, key, r.rounds);
  }
  return 0;
}
}  // namespace

// The options eval and calibrate share (the split's and the head's help differ).
void add_eval_options(CLI::App* cmd, EvalArgs& args, const std::string& split_help, const std::string& head_help) {
  cmd->add_option("--config", args.config, "YAML settings (the reference project's config files are accepted)");
  cmd->add_option("--dataset", args.dataset, "dataset name (see t4t train --help)");
  cmd->add_option("--data-root", args.data_root, "the dataset's root folder");
  cmd->add_option("--split", args.split, split_help)->capture_default_str();
  cmd->add_option("--checkpoint", args.checkpoint, "model checkpoint (.pth); default: TEST.TEST_MODEL_PATH, else the shipped demo model");
  cmd->add_option("--model", args.model, "encoder (default: the checkpoint's; checked against it)");
  cmd->add_option("--classes", args.classes, "classes per head (default: the checkpoint's; checked against it)");
  cmd->add_option("--emb", args.emb, "decoder embedding width (default: the checkpoint's; checked against it)");
  cmd->add_option("--head", args.head, head_help);
  cmd->add_option("--size", args.size,
                  "evaluation size HEIGHTxWIDTH (reference protocol: 512x512; default: the config's TEST.CROP_SIZE, "
                  "else the size.txt beside the checkpoint, else each image's own)");
  cmd->add_option("--scales", args.scales, "test scales, e.g. 0.75,1,1.25")->capture_default_str();
  cmd->add_flag("--flip", args.flip, "also average the mirrored image");
  cmd->add_flag("--original-resolution", args.original_resolution, "score at the label's own resolution");
  cmd->add_option("--workers", args.workers, "data-loading threads")->capture_default_str();
  cmd->add_option("--threads", args.threads, "intra-op threads (0: one per available core)");
  cmd->add_option("--set", args.overrides, "override a setting, e.g. --set TEST.FLIP=True");
  cmd->add_flag("--json", args.json, "print JSON");
}

std::string corruption_names() {
  std::string names;
  for (const auto& c : corruption_suite()) names += (names.empty() ? "" : ", ") + c.name;
  return names;
}

void add_dtype_option(CLI::App* cmd, EvalArgs& args) {
  cmd->add_option("--dtype", args.dtype,
                  "float32, bfloat16 (the model in bfloat16; float32 where the CPU lacks AVX512-BF16) or int8 (int8 products, "
                  "a checkpoint calibrated by t4t calibrate-int8; float32 where the CPU lacks VNNI)")
      ->capture_default_str();
}

void add_corrupt_options(CLI::App* cmd, EvalArgs& args) {
  cmd->add_option("--corrupt", args.corrupt,
                  "score the images corrupted, NAME:SEVERITY (1..5), NAME (all five), all or all:SEVERITY; repeatable. "
                  "Names: " + corruption_names());
  cmd->add_option("--corrupt-seed", args.corrupt_seed, "seed of the corruptions' random parts")->capture_default_str();
  cmd->add_flag("--condition", args.condition,
                "put the camera front end of t4t assist before the model: salt and pepper replaced, sensor noise "
                "smoothed (t4t/data/condition.h, the condition: defaults of configs/assist.yaml)");
  cmd->add_option("--condition-denoise", args.condition_denoise,
                  "with the front end: gaussian (the default, about 0.5 ms a frame) or nlm (non-local means, about "
                  "40 ms a frame, better on strong noise)");
}

T4T_COMMAND(eval) {
  static EvalArgs args;
  CLI::App* cmd = app.add_subcommand("eval", "pixel accuracy, per-class IoU and mIoU of a checkpoint on a split");
  add_eval_options(cmd, args, "val or test", "which head (1-based) to score (default: the one with the dataset's classes)");
  cmd->add_option("--save-predictions", args.save_predictions, "write prediction PNGs here");
  cmd->add_option("--confusion-plot", args.confusion_plot,
                  "write the confusion matrix as a PNG heat map (row: labelled class, column: predicted)");
  add_dtype_option(cmd, args);
  add_corrupt_options(cmd, args);
  cmd->callback([] { exit_code() = run_eval(args); });
}

T4T_COMMAND(calibrate) {
  static CalibrateArgs args;
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "per-class logit offsets that maximise mIoU on a labelled split, written into the head's last bias");
  args.eval.command = "calibrate";
  add_eval_options(cmd, args.eval, "the split to choose the offsets on (val or test); score another one",
                   "which head (1-based) to calibrate (default: the one with the dataset's classes)");
  cmd->add_option("--out", args.out, "the calibrated checkpoint (.pth); the input's other contents are kept")->required();
  cmd->add_option("--max-offset", args.search.max_offset, "largest offset tried, in logits")->capture_default_str();
  cmd->add_option("--step", args.search.step, "spacing of the offsets tried")->capture_default_str();
  cmd->add_option("--max-pixels", args.max_pixels, "labelled pixels kept (every n-th pixel of each image above this)")->capture_default_str();
  cmd->add_flag("--state-dict-only", args.state_dict_only, "write only the bare state dict");
  cmd->callback([] { exit_code() = run_calibrate(args); });
}

}  // namespace t4t::cli
