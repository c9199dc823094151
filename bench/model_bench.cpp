// The model's parts one at a time, float32 and bfloat16, the demo model's architecture (pvtv2_b1,
// heads of 12 and 13 classes; T4T_BENCH_ENCODER names another encoder, e.g. pvt_tiny; random
// weights: the time does not depend on them): where a
// precision's frame goes. The encoder, both heads side by side and the whole frame run on
// T4T_BENCH_THREADS threads (default 2), one head alone on one thread (as the frame runs each).
// args: size (square), part (0 encoder, 1 and 2 one head, 3 both heads, 4 the frame), bfloat16
//   t4t_bench --benchmark_filter='ModelPart/256'
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <cstdlib>
#include <string>

#include "bench_threads.h"
#include "t4t/model/trans4trans.h"
#include "t4t/runtime/inference.h"

namespace {
using namespace t4t;

void BM_ModelPart(benchmark::State& state) {
  const int64_t size = state.range(0);
  const int part = static_cast<int>(state.range(1));
  const bool bf16 = state.range(2) != 0;
  torch::set_num_threads(part == 1 || part == 2 ? 1 : bench_threads());
  ModelConfig config;
  const char* encoder = std::getenv("T4T_BENCH_ENCODER");
  config.encoder = encoder && *encoder ? encoder : "pvtv2_b1";
  Trans4Trans model = build_model(config, "", torch::kCPU);
  to_precision(model, bf16 ? torch::kBFloat16 : torch::kFloat32, "");
  torch::InferenceMode guard;
  torch::manual_seed(0);
  const torch::Tensor x = torch::randn({1, 3, size, size}).to(bf16 ? torch::kBFloat16 : torch::kFloat32);
  std::vector<torch::Tensor> features = model->encoder->forward(x);
  for (auto _ : state) {
    if (part == 0) benchmark::DoNotOptimize(model->encoder->forward(x));
    else if (part < 3) benchmark::DoNotOptimize(model->decode(static_cast<size_t>(part - 1), features, size, size));
    else if (part == 3) benchmark::DoNotOptimize(model->decode_all(features, size, size));
    else benchmark::DoNotOptimize(model->forward(x));
  }
  const char* names[] = {"encoder", "head 1", "head 2", "both heads", "frame"};
  state.SetLabel(std::string(names[part]) + (bf16 ? ", bfloat16" : ", float32"));
}
BENCHMARK(BM_ModelPart)
    ->ArgNames({"size", "part", "bf16"})
    ->ArgsProduct({{128, 256, 512}, {0, 1, 2, 3, 4}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
}  // namespace
