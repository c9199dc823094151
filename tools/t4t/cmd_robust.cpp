// t4t robust: the corruption benchmark (t4t/data/corrupt.h, t4t/eval/robust.h): a split scored clean and
// under each corruption of the suite at each severity, as a table (per corruption and severity, the
// suite mean, the mean relative robustness), JSON and a plot.
#include <iostream>

#include <fmt/format.h>

#include "command.h"
#include "eval_setup.h"
#include "t4t/core/error.h"
#include "t4t/eval/metrics.h"
#include "t4t/eval/robust.h"

namespace t4t::cli {
namespace {
struct RobustArgs {
  EvalArgs eval;
  std::string plot;
};

int run_robust(RobustArgs& r) {
  EvalArgs& a = r.eval;
  const std::vector<Corruption> corruptions = parse_corruptions(a.corrupt.empty() ? std::vector<std::string>{"all"} : a.corrupt);
  if (!r.plot.empty()) {  // fail before the long part, not after it
    const fs::path plot(r.plot);
    if (fs::is_directory(plot)) throw Error("--plot '" + r.plot + "' is a folder; give a .png file");
    if (plot.has_parent_path()) ensure_directory(plot.parent_path());
  }
  EvalSetup e = prepare_eval(a);
  const BatchPredictor predict = make_batch_predictor(e.model, e.head, e.po);
  RobustnessReport report;
  {
    const ConfusionMatrix m = evaluate(e.ds, predict, e.eo);
    report.clean_miou = m.mean_iou();
    report.clean_pixel_accuracy = m.pixel_accuracy();
  }
  for (const Corruption& c : corruptions) {
    EvalOptions o = e.eo;
    o.corruption = c;
    o.corruption_seed = a.corrupt_seed;
    const ConfusionMatrix m = evaluate(e.ds, predict, o);
    report.scores.push_back({c, m.mean_iou(), m.pixel_accuracy()});
  }
  const std::string title = fmt::format("{} {} ({} images), {} head {}, {}, corruption seed {}{}", e.ds->name(), a.split,
                                        e.ds->size(), e.mc.encoder, e.head + 1, protocol_name(e.eo), a.corrupt_seed,
                                        e.eo.condition ? ", input conditioning on (" + e.eo.condition->denoise_method + ")"
                                                       : std::string());
  if (!r.plot.empty())
    write_robustness_plot(r.plot, report, fmt::format("{} {}, clean {:.1f}%", e.ds->name(), a.split, 100 * report.clean_miou.value_or(0)));
  if (a.json) {
    const nlohmann::json extra = {{"dataset", e.ds->name()}, {"split", a.split}, {"checkpoint", e.checkpoint},
                                  {"model", e.mc.encoder}, {"head", e.head + 1}, {"protocol", protocol_name(e.eo)},
                                  {"images", e.ds->size()}, {"corruption_seed", a.corrupt_seed},
                                  {"condition", e.eo.condition.has_value()},
                                  {"condition_denoise", e.eo.condition.value_or(ConditionOptions{}).denoise_method}};
    std::cout << robustness_json(report, extra).dump(2) << "\n";
  } else {
    std::cout << robustness_table_markdown(report, title);
    if (!r.plot.empty()) std::cout << "plot: " << r.plot << "\n";
  }
  return 0;
}
}  // namespace

T4T_COMMAND(robust) {
  static RobustArgs args;
  CLI::App* cmd = app.add_subcommand(
      "robust", "corruption benchmark: mIoU clean and under noise, blur, weather and digital corruptions at 5 severities");
  args.eval.command = "robust";
  add_eval_options(cmd, args.eval, "val or test", "which head (1-based) to score (default: the one with the dataset's classes)");
  add_dtype_option(cmd, args.eval);
  add_corrupt_options(cmd, args.eval);
  cmd->add_option("--plot", args.plot, "write mIoU against severity per corruption as a PNG");
  cmd->callback([] { exit_code() = run_robust(args); });
}

}  // namespace t4t::cli
