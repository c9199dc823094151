// t4t bench: latency of a model per frame as the paper measures it (batch 1, 300 samples), the
// achieved arithmetic rate on the full multiply-accumulate count, the machine's own matrix-product
// rate for comparison, and optionally the same for the eager reference path side by side.
#include <torch/csrc/autograd/profiler_legacy.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <map>
#include <optional>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "command.h"
#include "model_args.h"
#include "t4t/core/error.h"
#include "t4t/core/fs.h"
#include "t4t/core/image_io.h"
#include "t4t/core/progress.h"
#include "t4t/kernels/attention.h"
#include "t4t/kernels/linear.h"
#include "t4t/model/complexity.h"
#include "t4t/runtime/inference.h"

namespace t4t::cli {
namespace {
struct BenchArgs {
  ModelArgs model;
  std::string size = "512x512", dtype = "float32", checkpoint, profile, image;
  const CLI::Option* size_flag = nullptr;
  int runs = 300, warmup = 10, threads = 0;
  bool json = false, stages = false, baseline = false, paired = false;
};

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

struct LatencyStats {
  double median = 0, min = 0, max = 0, mean = 0;
};
// The q-quantile of sorted values, linearly interpolated (0.5: the median)
double quantile(const std::vector<double>& sorted, double q) {
  const double at = q * static_cast<double>(sorted.size() - 1);
  const auto i = static_cast<size_t>(at);
  const double f = at - static_cast<double>(i);
  return i + 1 < sorted.size() ? sorted[i] * (1 - f) + sorted[i + 1] * f : sorted[i];
}

LatencyStats stats_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  LatencyStats s;
  s.min = v.front();
  s.max = v.back();
  s.median = quantile(v, 0.5);
  for (double x : v) s.mean += x / v.size();
  return s;
}

// The machine's float32 matrix-product rate: a 2048-square product, best of a few runs and of both
// libraries the model uses (the BLAS through torch::mm, oneDNN through kernels::linear).
double measure_matmul_gflops() {
  torch::InferenceMode guard;
  const int64_t n = 2048;
  auto a = torch::randn({n, n}), b = torch::randn({n, n});
  double best = 1e30;
  for (int lib = 0; lib < 2; ++lib) {
    auto product = [&] { return lib == 0 ? torch::mm(a, b) : kernels::linear(a, b, torch::Tensor()); };
    auto c = product();
    for (int i = 0; i < 5; ++i) {
      const auto t0 = Clock::now();
      c = product();
      best = std::min(best, ms_since(t0));
    }
  }
  return 2.0 * n * n * n / (best * 1e-3) / 1e9;
}

// --paired: a reduced precision's latency against float32's in the same process, in alternating
// blocks of kPairedBlock timed frames (one untimed frame first, as the other model's weights have
// just passed through the caches), the order swapped every pair (ABBA); each pair's ratio of block
// medians. Drift of the machine over seconds and minutes (a shared VM's neighbours, its clock) moves
// both blocks of a pair alike and so cancels out of the ratio, which separate runs minutes apart do
// not.
constexpr int kPairedBlock = 5;
struct PairedRatio {
  double median = 0, p25 = 0, p75 = 0, min = 0, max = 0;
  int pairs = 0;
};

PairedRatio run_paired(Trans4Trans& low, const torch::Tensor& input, Trans4Trans& f32, const torch::Tensor& input32,
                       int runs) {
  torch::InferenceMode guard;
  auto block = [](Trans4Trans& m, const torch::Tensor& x) {
    m->forward(x);
    std::vector<double> t;
    for (int i = 0; i < kPairedBlock; ++i) {
      const auto t0 = Clock::now();
      m->forward(x);
      t.push_back(ms_since(t0));
    }
    return stats_of(t).median;
  };
  const int pairs = std::max(1, runs / kPairedBlock);
  ProgressBar bar("bench paired with float32", pairs, "pair");
  std::vector<double> ratios;
  for (int i = 0; i < pairs; ++i) {
    double a = 0, b = 0;
    if (i % 2 == 0) {
      a = block(low, input);
      b = block(f32, input32);
    } else {
      b = block(f32, input32);
      a = block(low, input);
    }
    ratios.push_back(a / b);
    bar.advance(1, fmt::format("last {:.3f}x", ratios.back()));
  }
  bar.finish();
  std::sort(ratios.begin(), ratios.end());
  PairedRatio r;
  r.pairs = pairs;
  r.median = quantile(ratios, 0.5);
  r.p25 = quantile(ratios, 0.25);
  r.p75 = quantile(ratios, 0.75);
  r.min = ratios.front();
  r.max = ratios.back();
  return r;
}

struct RunResult {
  LatencyStats latency;
  std::vector<std::pair<std::string, double>> stages;  // median ms per stage
};

RunResult run_model(Trans4Trans& model, const torch::Tensor& input, const BenchArgs& a, const std::string& label) {
  torch::InferenceMode guard;
  for (int i = 0; i < a.warmup; ++i) model->forward(input);
  std::vector<double> times;
  std::vector<std::vector<double>> stage_times(4 + model->heads.size());
  ProgressBar bar("bench " + label, a.runs, "frame");
  for (int i = 0; i < a.runs; ++i) {
    const auto t0 = Clock::now();
    if (a.stages) {
      std::vector<torch::Tensor> features;
      torch::Tensor x = input;
      for (int k = 0; k < 4; ++k) {
        const auto ts = Clock::now();
        x = model->encoder->forward_stage(k, x);
        features.push_back(x);
        stage_times[k].push_back(ms_since(ts));
      }
      for (size_t h = 0; h < model->heads.size(); ++h) {
        const auto ts = Clock::now();
        model->decode(h, features, input.size(2), input.size(3));
        stage_times[4 + h].push_back(ms_since(ts));
      }
    } else {
      model->forward(input);
    }
    times.push_back(ms_since(t0));
    bar.advance(1, fmt::format("last {:.1f} ms", times.back()));
  }
  bar.finish();
  RunResult r;
  r.latency = stats_of(times);
  if (a.stages) {
    for (int k = 0; k < 4; ++k) r.stages.emplace_back("encoder.stage" + std::to_string(k + 1), stats_of(stage_times[k]).median);
    for (size_t h = 0; h < model->heads.size(); ++h)
      r.stages.emplace_back(model->head_name(h), stats_of(stage_times[4 + h]).median);
  }
  return r;
}

// --profile: where a frame's time goes, per operation (ATen ops and t4t's own kernels, which record
// themselves), from PyTorch's profiler on the calling thread. Self time: an op's time less the ops it
// called. Work of the heads decoded on other threads of the team is not seen; time with --threads 1
// for the whole picture.
// "[1, 16384, 64] [512, 64]": the shapes of an op's tensor inputs ([] for other arguments dropped)
std::string shapes_text(const std::vector<std::vector<int64_t>>& shapes) {
  std::string s;
  for (const auto& shape : shapes) {
    if (shape.empty()) continue;
    s += (s.empty() ? "[" : " [") + fmt::format("{}", fmt::join(shape, ", ")) + "]";
  }
  return s;
}

std::string profile_table(Trans4Trans& model, const torch::Tensor& input, int frames, const std::string& title) {
  namespace prof = torch::autograd::profiler;
  torch::InferenceMode guard;
  model->forward(input);
  prof::enableProfilerLegacy(
      torch::profiler::impl::ProfilerConfig(torch::profiler::impl::ProfilerState::CPU, /*report_input_shapes=*/true));
  for (int i = 0; i < frames; ++i) model->forward(input);
  const prof::thread_event_lists lists = prof::disableProfilerLegacy();
  struct OpTime {
    double self_us = 0, total_us = 0;
    int64_t calls = 0;
  };
  std::map<std::pair<std::string, std::string>, OpTime> ops;  // (op, its inputs' shapes)
  double all_us = 0;
  for (const auto& list : lists) {
    struct Open {
      const prof::LegacyEvent* push;
      double child_us;
    };
    std::vector<Open> open;
    for (const auto& e : list) {
      if (e.kind() == prof::EventKind::PushRange) {
        open.push_back({&e, 0.0});
      } else if (e.kind() == prof::EventKind::PopRange) {
        auto it = std::find_if(open.rbegin(), open.rend(), [&](const Open& o) { return o.push->handle() == e.handle(); });
        if (it == open.rend()) continue;
        const Open o = *it;
        open.erase(std::next(it).base(), open.end());
        const double us = o.push->cpuElapsedUs(e);
        OpTime& t = ops[{o.push->name(), shapes_text(o.push->shapes())}];
        t.total_us += us;
        t.self_us += us - o.child_us;
        ++t.calls;
        if (!open.empty()) open.back().child_us += us;
        else all_us += us;
      }
    }
  }
  std::vector<std::pair<std::pair<std::string, std::string>, OpTime>> rows(ops.begin(), ops.end());
  std::sort(rows.begin(), rows.end(), [](const auto& x, const auto& y) { return x.second.self_us > y.second.self_us; });
  std::string out = fmt::format("{}: {} frames profiled, {:.2f} ms a frame recorded\n\n", title, frames, all_us / frames / 1000);
  out += "| op | input shapes | calls a frame | self ms a frame | share | total ms a frame |\n|---|---|---|---|---|---|\n";
  for (const auto& [op, t] : rows)
    out += fmt::format("| {} | {} | {:.0f} | {:.3f} | {:.1f}% | {:.3f} |\n", op.first, op.second,
                       static_cast<double>(t.calls) / frames,
                       t.self_us / frames / 1000, 100 * t.self_us / std::max(all_us, 1e-9), t.total_us / frames / 1000);
  return out;
}

int run_bench(const BenchArgs& a) {
  // The checkpoint is read once: bench may build the model twice (the float32 reference of a lower
  // precision), both times from the weights read here.
  const std::string checkpoint = weights_for(a.model, a.checkpoint, "t4t bench");
  const CheckpointModel checkpoint_model = a.model.model_of(checkpoint);
  const ModelConfig& config = checkpoint_model.config;
  auto build = [&] {
    return checkpoint_model.weights ? build_model(config, *checkpoint_model.weights, checkpoint, torch::kCPU)
                                    : build_model(config, "", torch::kCPU);
  };
  const auto [h, w] = parse_size(input_size_for(a.size_flag, a.size, checkpoint));
  check_input_size(h, w);
  if (a.runs < 1) throw Error("--runs must be at least 1");
  if (a.threads < 0) throw Error("--threads must be 0 (one per available core) or more");
  if (a.paired && parse_dtype(a.dtype) == torch::kFloat32)
    throw Error("--paired times a reduced precision against float32: give --dtype bfloat16 or int8");
  if (a.threads > 0) torch::set_num_threads(a.threads);
  const torch::ScalarType dtype = inference_dtype(a.dtype, torch::kCPU);
  const std::string ran = dtype_name(dtype);  // what runs: float32 where bfloat16 cannot be had
  Trans4Trans model = build();
  to_precision(model, dtype, checkpoint);
  torch::manual_seed(0);
  // a real image (resized and normalised as every command feeds the model), else random input
  const torch::Tensor input =
      (a.image.empty() ? torch::randn({1, 3, h, w}) : image_to_input(read_image(a.image), h, w)).to(activation_dtype(dtype));
  const Complexity cx = count_complexity(config, h, w);
  const double full_gflop = 2.0 * cx.full_macs() / 1e9;
  const double mm_rate = measure_matmul_gflops();
  const std::string kernel = kernels::name(kernels::selected_attention_kernel());

  // bfloat16, int8: how often each head's arg-max agrees with float32 (the accuracy cost of the mode)
  std::vector<double> agreement;
  Trans4Trans reference{nullptr};
  const torch::Tensor x32 = input.to(torch::kFloat32);
  if (dtype != torch::kFloat32) {
    reference = build();
    torch::InferenceMode guard;
    const ModelOutput r32 = reference->forward(x32), rlow = model->forward(input);
    for (size_t k = 0; k < r32.logits.size(); ++k)
      agreement.push_back(r32.logits[k].argmax(1).eq(rlow.logits[k].to(torch::kFloat32).argmax(1)).to(torch::kFloat64).mean().item<double>());
  }
  if (!a.profile.empty()) {
    write_file_atomically(a.profile, profile_table(model, input, std::min(a.runs, 20),
                                                   fmt::format("{} at {}x{}, {}, {} threads", config.describe(), h, w,
                                                               ran, torch::get_num_threads())));
    std::cerr << "bench: wrote the profile to '" << a.profile << "'\n";
  }
  RunResult ours = run_model(model, input, a, "t4t");
  std::optional<PairedRatio> paired;
  if (a.paired) {
    if (dtype == torch::kFloat32)
      std::cerr << "bench: --paired: float32 runs (" << a.dtype << " was not to be had), nothing to pair it with\n";
    else
      paired = run_paired(model, input, reference, x32, a.runs);
  }
  RunResult eager;
  if (a.baseline) {
    // The eager reference: the PyTorch reference's op sequence in ATen (NCHW copies, plain
    // attention formula), which is what PyTorch 1.13's eager mode runs on this libtorch.
    set_reference_execution(true);
    eager = run_model(model, input, a, "eager");
    set_reference_execution(false);
  }
  const double rate = full_gflop / (ours.latency.median * 1e-3);
  if (a.json) {
    nlohmann::json j;
    j["model"] = config.encoder;
    j["classes"] = config.classes;
    j["size"] = {h, w};
    j["dtype"] = ran;
    j["activations"] = dtype_name(activation_dtype(dtype));  // int8: the tensors between the products
    j["threads"] = torch::get_num_threads();
    j["runs"] = a.runs;
    j["attention_kernel"] = kernel;
    j["latency_ms"] = {{"median", ours.latency.median}, {"min", ours.latency.min}, {"max", ours.latency.max},
                       {"mean", ours.latency.mean}};
    j["fps"] = 1000.0 / ours.latency.median;
    j["full_gmacs"] = cx.full_macs() / 1e9;
    j["achieved_gflops"] = rate;
    j["matmul_gflops"] = mm_rate;
    j["fraction_of_matmul"] = rate / mm_rate;
    for (const auto& [n, t] : ours.stages) j["stages_ms"][n] = t;
    if (!agreement.empty()) j["argmax_agreement_vs_float32"] = agreement;
    if (paired)
      j["paired_with_float32"] = {{"ratio_median", paired->median}, {"ratio_p25", paired->p25},
                                  {"ratio_p75", paired->p75},       {"ratio_min", paired->min},
                                  {"ratio_max", paired->max},       {"pairs", paired->pairs},
                                  {"frames_per_block", kPairedBlock}};
    j["input"] = a.image.empty() ? "random" : a.image;
    if (a.baseline) {
      j["eager_latency_ms"] = {{"median", eager.latency.median}, {"min", eager.latency.min}, {"max", eager.latency.max}};
      j["speedup_vs_eager"] = eager.latency.median / ours.latency.median;
      for (const auto& [n, t] : eager.stages) j["eager_stages_ms"][n] = t;
    }
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << fmt::format("{} at {}x{}, {}, batch 1, {} threads, {} runs, attention kernel {}\n\n", config.describe(), h, w,
                           ran, torch::get_num_threads(), a.runs, kernel);
  std::cout << "| path | median ms | min ms | max ms | frames/s | GFLOP/s (full count) | of matmul rate |\n";
  std::cout << "|---|---|---|---|---|---|---|\n";
  auto row = [&](const char* name, const LatencyStats& s) {
    const double r = full_gflop / (s.median * 1e-3);
    std::cout << fmt::format("| {} | {:.1f} | {:.1f} | {:.1f} | {:.2f} | {:.1f} | {:.0f}% |\n", name, s.median, s.min, s.max,
                             1000.0 / s.median, r, 100.0 * r / mm_rate);
  };
  row("t4t", ours.latency);
  if (a.baseline) row("eager reference", eager.latency);
  std::cout << fmt::format("\nfull count {:.2f} GMACs = {:.2f} GFLOP per frame; 2048^2 float32 matmul here (best of BLAS and oneDNN): {:.1f} GFLOP/s\n",
                           cx.full_macs() / 1e9, full_gflop, mm_rate);
  if (a.baseline) std::cout << fmt::format("speed-up over the eager reference: {:.2f}x\n", eager.latency.median / ours.latency.median);
  for (size_t k = 0; k < agreement.size(); ++k)
    std::cout << fmt::format("head {}: arg-max agrees with float32 on {:.2f}% of pixels ({})\n", k + 1, 100 * agreement[k],
                             a.image.empty() ? "random input" : "'" + a.image + "'");
  if (paired)
    std::cout << fmt::format("paired with float32 ({} pairs of {}-frame blocks, alternating): {:.3f}x of float32's time "
                             "(quartiles {:.3f}-{:.3f}, range {:.3f}-{:.3f})\n",
                             paired->pairs, kPairedBlock, paired->median, paired->p25, paired->p75, paired->min,
                             paired->max);
  if (a.stages) {
    std::cout << "\n| stage | t4t median ms |" << (a.baseline ? " eager median ms |" : "") << "\n|---|---|"
              << (a.baseline ? "---|" : "") << "\n";
    for (size_t i = 0; i < ours.stages.size(); ++i) {
      std::cout << fmt::format("| {} | {:.1f} |", ours.stages[i].first, ours.stages[i].second);
      if (a.baseline) std::cout << fmt::format(" {:.1f} |", eager.stages[i].second);
      std::cout << "\n";
    }
  }
  return 0;
}
}  // namespace

T4T_COMMAND(bench) {
  static BenchArgs args;
  CLI::App* cmd = app.add_subcommand("bench", "latency per frame (batch 1, as the paper), frames/s and achieved GFLOP/s");
  add_model_options(cmd, args.model);
  args.size_flag = cmd->add_option("--size", args.size, "input size HEIGHTxWIDTH (default: the size.txt beside the checkpoint, else this)")
                       ->capture_default_str();
  cmd->add_option("--runs", args.runs, "timed frames")->capture_default_str();
  cmd->add_option("--warmup", args.warmup, "untimed frames first")->capture_default_str();
  cmd->add_option("--threads", args.threads, "intra-op threads (0: one per available core)")->capture_default_str();
  cmd->add_option("--dtype", args.dtype, "float32, bfloat16 or int8 (int8: a checkpoint calibrated by t4t calibrate-int8)")->capture_default_str();
  add_weights_options(cmd, args.model, args.checkpoint);  // speed does not depend on the weights: --random-weights times any model
  cmd->add_flag("--stages", args.stages, "time each encoder stage and each decoder");
  cmd->add_flag("--baseline", args.baseline, "also time the eager reference path (plain ATen ops) side by side");
  cmd->add_flag("--paired", args.paired,
                "with --dtype bfloat16 or int8: also time float32 in alternating blocks of frames in this process and "
                "report the ratio of each pair of blocks (the machine's drift cancels)");
  cmd->add_flag("--json", args.json, "print JSON");
  cmd->add_option("--image", args.image,
                  "the input: this image (resized and normalised as segment does it; the bfloat16 agreement is "
                  "measured on it), instead of random values")
      ->check(CLI::ExistingFile);
  cmd->add_option("--profile", args.profile,
                  "also write where a frame's time goes, per operation (self and total ms, Markdown), to this file "
                  "(up to 20 frames of the calling thread: use --threads 1 to see all of it)");
  cmd->callback([] { exit_code() = run_bench(args); });
}

}  // namespace t4t::cli
