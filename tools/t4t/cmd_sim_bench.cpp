// t4t sim-bench: the closed-loop benchmark. Generates walks no model has seen, runs the assistance
// system over each walk's TUM RGB-D sequence and scores its messages against the ground-truth
// messages of the walk (definitions: include/t4t/sim/bench.h).
//   t4t sim-bench --walks 20 --seed 1 --checkpoint demo.pth --model-size 256x256
//   t4t sim-bench --walks 2 --frames 40 --ground-truth        (sanity: must agree 100%)
#include <iostream>

#include <fmt/format.h>

#include "command.h"
#include "model_args.h"
#include "t4t/assist/settings.h"
#include "t4t/core/error.h"
#include "t4t/model/config.h"
#include "t4t/runtime/segmenter.h"
#include "t4t/sim/bench.h"

namespace t4t::cli {
namespace {

struct SimBenchArgs {
  ModelArgs model;
  int walks = 20, frames = 150, threads = 0, model_threads = 0;
  uint64_t seed = 0;
  double fps = 10;
  std::string size = "240x320", model_size = "512x512", checkpoint, device = "cpu", dtype = "float32";
  const CLI::Option* model_size_flag = nullptr;
  std::string config, out, faults;
  bool ground_truth = false, oracle_masks = false, json = false, reuse_walks = false;
  double distance_tolerance = 0.5, approach = 5.0, clear = 3.0;
  bool camera = false;  // --camera (t4t/sim/camera.h)
  bool condition = false;  // --condition (t4t/data/condition.h)
};

int run_sim_bench_command(const SimBenchArgs& a) {
  check(!(a.ground_truth && a.oracle_masks), "--ground-truth and --oracle-masks exclude each other");
  const auto [h, w] = parse_size(a.size);
  sim::SimBenchOptions o;
  o.walks = a.walks;
  o.seed = a.seed;
  o.frames = a.frames;
  o.fps = a.fps;
  o.height = h;
  o.width = w;
  o.threads = a.threads;
  o.out = a.out;
  check(!a.reuse_walks || !a.out.empty(), "--reuse-walks needs --out DIR (the walks to reuse)");
  o.reuse_walks = a.reuse_walks;
  o.camera.enabled = a.camera;
  o.score.settings = a.config.empty() ? AssistSettings{} : load_assist_settings(a.config);
  o.score.distance_tolerance_m = a.distance_tolerance;
  o.score.approach_m = a.approach;
  o.score.clear_m = a.clear;
  check(a.distance_tolerance >= 0, "--distance-tolerance must be >= 0");
  check(a.approach > 1.0, "--approach must be > 1 m (warnings count from there to 1 m)");
  check(a.clear > 0, "--clear must be > 0");
  o.oracle_masks = a.oracle_masks;
  o.faults = a.faults;
  if (!a.faults.empty()) parse_fault_plan(a.faults);  // a bad plan fails before any walk is rendered

  std::unique_ptr<FrameSegmenter> segmenter;
  if (!a.ground_truth && !a.oracle_masks) {
    const std::string checkpoint = weights_for(a.model, a.checkpoint, "t4t sim-bench");
    segmenter = make_dual_head_segmenter(a.model, checkpoint, input_size_for(a.model_size_flag, a.model_size, checkpoint), a.device, a.dtype, a.model_threads,
                                         "t4t sim-bench: RANDOM weights (--random-weights): expect poor scores",
                                         a.condition ? std::optional(o.score.settings.condition_options) : std::nullopt);
  }

  const sim::SimBenchResult r = sim::run_sim_bench(o, segmenter.get());
  if (a.json) {
    std::cout << r.to_json().dump(1) << "\n";
  } else {
    std::cout << r.table();
    if (!a.out.empty()) std::cout << fmt::format("\nwalks, sim_bench.json and sim_bench.md: {}\n", a.out);
  }
  return 0;
}

}  // namespace

T4T_COMMAND(sim_bench) {
  static SimBenchArgs args;
  CLI::App* cmd = app.add_subcommand(
      "sim-bench", "closed-loop benchmark: generated walks, the assistance system scored against ground truth");
  cmd->add_option("--walks", args.walks, "walks to generate")->capture_default_str();
  cmd->add_option("--seed", args.seed, "world seed (walk indices from 100000: never training data)")
      ->capture_default_str();
  cmd->add_option("--frames", args.frames, "frames per walk")->capture_default_str();
  cmd->add_option("--fps", args.fps, "frames per second of the walks")->capture_default_str();
  cmd->add_option("--size", args.size, "walk frame size HEIGHTxWIDTH")->capture_default_str();
  cmd->add_option("--threads", args.threads, "rendering threads (0 = all cores)")->capture_default_str();
  add_model_options(cmd, args.model);
  add_weights_options(cmd, args.model, args.checkpoint);
  args.model_size_flag = cmd->add_option("--model-size", args.model_size,
                                         "model input size HEIGHTxWIDTH, multiples of 32 (default: the size.txt beside the checkpoint, else this)")
      ->capture_default_str();
  cmd->add_option("--device", args.device, "cpu, cuda, cuda:N")->capture_default_str();
  cmd->add_option("--dtype", args.dtype, "float32, bfloat16 or int8 (int8: a checkpoint calibrated by t4t calibrate-int8)")->capture_default_str();
  cmd->add_option("--model-threads", args.model_threads, "CPU threads for the model (0: one per available core)");
  cmd->add_flag("--ground-truth", args.ground_truth,
                "no model: the system runs on the ground-truth replay (a sanity check: 100% agreement)");
  cmd->add_flag("--oracle-masks", args.oracle_masks,
                "no model: the exact masks with the sensor depth of the TUM sequence (what depth alone changes)");
  cmd->add_option("--config", args.config, "assistance settings (YAML, see configs/assist.yaml); default: its defaults");
  cmd->add_option("--faults", args.faults,
                  "inject faults into every walk, KIND:FROM-TO[,...] (drop, stall, gone, black, nodepth, slow, nohaptic; seconds), "
                  "and report whether each was said within 1 s (with --ground-truth or no model: the exact masks)");
  cmd->add_option("--distance-tolerance", args.distance_tolerance,
                  "metres a spoken distance may differ and still agree")
      ->capture_default_str();
  cmd->add_option("--approach", args.approach, "metres from which a warning about a glass obstacle counts")
      ->capture_default_str();
  cmd->add_option("--clear", args.clear, "a glass message with no glass ahead within this many metres is false")
      ->capture_default_str();
  cmd->add_option("--out", args.out, "keep the walks and write sim_bench.json / sim_bench.md here (default: temporary)");
  cmd->add_flag("--reuse-walks", args.reuse_walks,
                "with --out: score the walks already rendered there (same seed, frames, fps, size) instead of rendering them again");
  cmd->add_flag("--json", args.json, "print the result as JSON instead of the table");
  cmd->add_flag("--condition", args.condition,
                "put the input conditioning before the model, with the condition: settings of --config (t4t assist "
                "does by default; off here so that the published tables stay comparable)");
  cmd->add_flag("--camera", args.camera,
                "render the walks through a small-sensor webcam: auto-exposure lag, noise growing in the dark, motion "
                "blur from the walker's speed, MJPEG compression (t4t/sim/camera.h)");
  cmd->callback([] { exit_code() = run_sim_bench_command(args); });
}

}  // namespace t4t::cli
