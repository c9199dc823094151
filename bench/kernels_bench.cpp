// Linear: the products of pvtv2_b1 at 512x512 in float32, bfloat16 and int8 (input quantised per
// call, as the int8 mode runs them).
//   t4t_bench --benchmark_filter=Linear
// Attention: the reference (matmul + softmax) against the fused kernels, on the shapes of
// pvt_tiny dual-head at 512x512. Threads: T4T_BENCH_THREADS (default 2).
//   t4t_bench --benchmark_filter=Attention            (all)
//   t4t_bench --benchmark_filter='Attention.*kernel:[0345]/'   (reference, avx512, avx512_bf16, avx512_vnni)
// "GFLOP/s" counts 4*B*N*M*C flops per call (the two matrix products).
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "bench_threads.h"
#include "t4t/data/condition.h"
#include "t4t/kernels/attention.h"
#include "t4t/kernels/linear.h"
#include "t4t/kernels/resize.h"

namespace {

using t4t::kernels::AttentionKernel;

// args: N, M, C, heads, kernel (the AttentionKernel value: 0 reference, 1 scalar, 2 avx2,
// 3 avx512, 4 avx512_bf16, 5 avx512_vnni); float32 tensors
void BM_Attention(benchmark::State& state) {
  const int64_t n = state.range(0), m = state.range(1), c = state.range(2), heads = state.range(3);
  const auto kernel = static_cast<AttentionKernel>(state.range(4));
  if (!t4t::kernels::attention_kernel_available(kernel)) {
    state.SkipWithError("kernel not available on this CPU");
    return;
  }
  at::set_num_threads(bench_threads());
  torch::NoGradGuard no_grad;
  torch::manual_seed(0);
  const at::Tensor q = torch::randn({1, n, c});
  const at::Tensor kv = torch::randn({1, m, 2 * c});
  const double scale = 1.0 / std::sqrt(static_cast<double>(c / heads));
  for (auto _ : state) {
    at::Tensor out = t4t::kernels::attention_with(kernel, q, kv, heads, scale);
    benchmark::DoNotOptimize(out.data_ptr<float>());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(4.0 * n * m * c * 1e-9,
                                                 benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(t4t::kernels::name(kernel));
}

void attention_args(benchmark::internal::Benchmark* b) {
  // encoder stages 1-4, then the decoder's four blocks (E = 64, 2 heads); then the encoder's stages
  // at 256x256 (64 keys each)
  const int64_t shapes[][4] = {{16384, 256, 64, 1}, {4096, 256, 128, 2}, {1024, 256, 320, 5},
                               {256, 256, 512, 8},  {16384, 1024, 64, 2}, {4096, 256, 64, 2},
                               {1024, 64, 64, 2},   {256, 256, 64, 2},    {4096, 64, 64, 1},
                               {1024, 64, 128, 2},  {256, 64, 320, 5},    {64, 64, 512, 8}};
  for (const auto& s : shapes)
    for (AttentionKernel k : {AttentionKernel::Reference, AttentionKernel::Avx512,
                              AttentionKernel::Avx512Bf16, AttentionKernel::Avx512Vnni, AttentionKernel::Avx2,
                              AttentionKernel::Scalar})
      b->Args({s[0], s[1], s[2], s[3], static_cast<int64_t>(k)});
  b->ArgNames({"N", "M", "C", "heads", "kernel"});
  b->Unit(benchmark::kMillisecond);
  b->UseRealTime();
}

BENCHMARK(BM_Attention)->Apply(attention_args);

// Logits to class ids, the step after every forward in `t4t assist`: the model's logits at its input
// size (128x128 for the demo model) resized to the frame, then arg-max (args: C, h, w, out_h, out_w,
// fused 0/1).
//   t4t_bench --benchmark_filter=LogitsToIds
// args: M, K, N, precision (0 float32, 1 bfloat16, 2 int8 from and to float32, 3 int8 from and to bfloat16)
void BM_Linear(benchmark::State& state) {
  const int64_t m = state.range(0), k = state.range(1), n = state.range(2), precision = state.range(3);
  at::set_num_threads(bench_threads());
  torch::NoGradGuard no_grad;
  torch::manual_seed(0);
  const at::Tensor x = torch::randn({1, m, k}), w = torch::randn({n, k}) * 0.05, b = torch::randn({n});
  const at::Tensor xb = x.to(torch::kBFloat16), wb = w.to(torch::kBFloat16), bb = b.to(torch::kBFloat16);
  const t4t::kernels::Int8Weight q = t4t::kernels::quantize_weight_int8(w);
  const float scale = x.abs().max().item<float>() / 127;
  for (auto _ : state) {
    at::Tensor out = precision == 0   ? t4t::kernels::linear(x, w, b)
                     : precision == 1 ? t4t::kernels::linear(xb, wb, bb)
                     : precision == 2 ? t4t::kernels::linear_int8(x, q, scale, b)
                                      : t4t::kernels::linear_int8(xb, q, scale, bb);
    benchmark::DoNotOptimize(out.data_ptr());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * m * k * n * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(precision == 0 ? "float32" : precision == 1 ? "bfloat16" : precision == 2 ? "int8" : "int8, bfloat16 in and out");
}
BENCHMARK(BM_Linear)
    ->ArgsProduct({{16384}, {64}, {256}, {0, 1, 2, 3}})
    ->ArgsProduct({{16384}, {256}, {64}, {0, 1, 2, 3}})
    ->ArgsProduct({{16384}, {64}, {64, 128}, {0, 1, 2, 3}})
    ->ArgsProduct({{4096}, {128}, {512}, {0, 1, 2, 3}})
    ->ArgsProduct({{1024}, {320}, {1280}, {0, 1, 2, 3}})
    ->ArgsProduct({{256}, {512}, {2048}, {0, 1, 2, 3}})
    // and at 256x256, where the products are short and what each call costs besides them shows
    ->ArgsProduct({{4096}, {64}, {64, 512}, {0, 1}})
    ->ArgsProduct({{1024}, {128}, {128, 1024}, {0, 1}})
    ->ArgsProduct({{256}, {320}, {320, 1280}, {0, 1}})
    ->ArgsProduct({{64}, {512}, {512, 2048}, {0, 1}})
    ->ArgNames({"M", "K", "N", "precision"})
    ->Unit(benchmark::kMillisecond);

// The passes between the products: LayerNorm, GELU, Hardswish on the model's shapes at 256x256 and
// 512x512 (args: rows, C, op 0 LayerNorm / 1 GELU / 2 Hardswish, dtype 0 float32 / 1 bfloat16)
//   t4t_bench --benchmark_filter=Eltwise
void BM_Eltwise(benchmark::State& state) {
  const int64_t rows = state.range(0), c = state.range(1), op = state.range(2);
  const bool bf16 = state.range(3) != 0;
  at::set_num_threads(bench_threads());
  torch::NoGradGuard no_grad;
  torch::manual_seed(0);
  const auto type = bf16 ? torch::kBFloat16 : torch::kFloat;
  const at::Tensor x = torch::randn({1, rows, c}).to(type);
  const at::Tensor w = torch::randn({c}).to(type), b = torch::randn({c}).to(type);
  at::Tensor work = x.clone();
  for (auto _ : state) {
    if (op == 0) {
      at::Tensor y = t4t::kernels::layer_norm(x, w, b, 1e-5);
      benchmark::DoNotOptimize(y.data_ptr());
    } else {
      // in place, on the same values each time (GELU's fixed point is 0, Hardswish's too)
      state.PauseTiming();
      work.copy_(x);
      state.ResumeTiming();
      at::Tensor y = op == 1 ? t4t::kernels::gelu(work) : t4t::kernels::hardswish_(work);
      benchmark::DoNotOptimize(y.data_ptr());
    }
  }
  state.SetBytesProcessed(state.iterations() * x.numel() * x.element_size() * 2);
  state.SetLabel(std::string(op == 0 ? "layer_norm" : op == 1 ? "gelu" : "hardswish") + (bf16 ? ", bfloat16" : ", float32"));
}
BENCHMARK(BM_Eltwise)
    ->ArgsProduct({{4096, 16384}, {64}, {0}, {0, 1}})
    ->ArgsProduct({{1024}, {128}, {0}, {0, 1}})
    ->ArgsProduct({{4096, 16384}, {256}, {1}, {0, 1}})
    ->ArgsProduct({{4096}, {128}, {2}, {0, 1}})
    ->ArgNames({"rows", "C", "op", "bf16"})
    ->Unit(benchmark::kMicrosecond);

// The input conditioning before the model (t4t/data/condition.h) on a 256x256 frame: args kind
// 0 clean (measured, passed), 1 Gaussian noise sigma 30 (smoothed), 2 salt and pepper 5% (replaced),
// method 0 gaussian / 1 nlm
//   t4t_bench --benchmark_filter=Condition
void BM_Condition(benchmark::State& state) {
  const int64_t kind = state.range(0);
  cv::setNumThreads(1);
  cv::Mat frame(256, 256, CV_8UC3);
  for (int y = 0; y < frame.rows; ++y)
    for (int x = 0; x < frame.cols; ++x) frame.at<cv::Vec3b>(y, x) = cv::Vec3b(x / 2 + 40, y / 2 + 50, (x + y) / 4 + 60);
  cv::rectangle(frame, cv::Rect(40, 40, 80, 60), cv::Scalar(200, 60, 30), cv::FILLED);
  cv::RNG rng(1);
  if (kind == 1) {
    cv::Mat n(frame.size(), CV_16SC3);
    rng.fill(n, cv::RNG::NORMAL, 0, 30);
    cv::Mat f;
    frame.convertTo(f, CV_16SC3);
    cv::Mat(f + n).convertTo(frame, CV_8UC3);
  } else if (kind == 2) {
    for (int i = 0; i < 256 * 256 * 3 / 20; ++i)
      frame.at<cv::Vec3b>(rng.uniform(0, 256), rng.uniform(0, 256))[rng.uniform(0, 3)] = rng.uniform(0, 2) ? 255 : 0;
  }
  t4t::ConditionOptions o;
  o.denoise_method = state.range(1) ? "nlm" : "gaussian";
  t4t::ConditionReport r;
  for (auto _ : state) {
    cv::Mat out = t4t::condition_image(frame, o, &r);
    benchmark::DoNotOptimize(out.data);
  }
  state.SetLabel(r.describe());
}
BENCHMARK(BM_Condition)
    ->ArgNames({"kind", "nlm"})
    ->Args({0, 0})->Args({1, 0})->Args({2, 0})->Args({1, 1})
    ->Unit(benchmark::kMicrosecond);

// PVTv2's MLP middle at 256x256 (stage 1: 64x64 tokens, 256 channels): the depthwise 3x3 convolution
// and GELU, fused (t4t::kernels::depthwise_conv3x3, bfloat16) or as ATen's channels-last conv then
// t4t's GELU. args: H (= W), C, fused
//   t4t_bench --benchmark_filter=DepthwiseGelu
void BM_DepthwiseGelu(benchmark::State& state) {
  const int64_t h = state.range(0), c = state.range(1);
  const bool fused = state.range(2) != 0;
  at::set_num_threads(bench_threads());
  torch::NoGradGuard no_grad;
  torch::manual_seed(0);
  const at::Tensor x = torch::randn({1, h * h, c}).to(torch::kBFloat16);
  const at::Tensor w = (torch::randn({c, 1, 3, 3}) * 0.3).to(torch::kBFloat16), b = torch::randn({c}).to(torch::kBFloat16);
  const at::Tensor wl = w.contiguous(at::MemoryFormat::ChannelsLast);
  for (auto _ : state) {
    at::Tensor y;
    if (fused) {
      y = t4t::kernels::depthwise_conv3x3(x, w, b, h, h, t4t::kernels::Epilogue::Gelu);
    } else {
      y = at::conv2d(x.view({1, h, h, c}).permute({0, 3, 1, 2}), wl, b, {1, 1}, {1, 1}, {1, 1}, c);
      y = t4t::kernels::gelu(y.permute({0, 2, 3, 1}).reshape({1, h * h, c}));
    }
    benchmark::DoNotOptimize(y.data_ptr());
  }
  state.SetLabel(fused ? "fused" : "conv, then gelu");
}
BENCHMARK(BM_DepthwiseGelu)
    ->ArgNames({"H", "C", "fused"})
    ->ArgsProduct({{64}, {256}, {0, 1}})
    ->ArgsProduct({{32}, {512}, {0, 1}})
    ->ArgsProduct({{128}, {256}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

void BM_LogitsToIds(benchmark::State& state) {
  const int64_t c = state.range(0), h = state.range(1), w = state.range(2), oh = state.range(3), ow = state.range(4);
  const bool fused = state.range(5) != 0;
  at::set_num_threads(bench_threads());
  torch::NoGradGuard no_grad;
  torch::manual_seed(0);
  const at::Tensor logits = torch::randn({1, c, h, w});
  for (auto _ : state) {
    at::Tensor ids = fused ? t4t::kernels::resize_bilinear_argmax(logits, oh, ow, true)
                           : t4t::kernels::resize_bilinear(logits, oh, ow, true).argmax(1).to(at::kByte);
    benchmark::DoNotOptimize(ids.data_ptr<uint8_t>());
  }
  state.SetLabel(fused ? "fused" : "resize, then argmax");
}

BENCHMARK(BM_LogitsToIds)
    ->ArgNames({"C", "h", "w", "out_h", "out_w", "fused"})
    ->Args({12, 128, 128, 240, 320, 0})->Args({12, 128, 128, 240, 320, 1})
    ->Args({13, 128, 128, 240, 320, 0})->Args({13, 128, 128, 240, 320, 1})
    ->Args({12, 128, 128, 480, 640, 0})->Args({12, 128, 128, 480, 640, 1})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

// A decoder's last step in every forward: its logits [1, C, h, h] upscaled to the input's size (float32)
void BM_ResizeLogits(benchmark::State& state) {
  at::set_num_threads(bench_threads());
  torch::NoGradGuard no_grad;
  torch::manual_seed(0);
  const at::Tensor x = torch::randn({1, state.range(0), state.range(1), state.range(1)});
  for (auto _ : state)
    benchmark::DoNotOptimize(t4t::kernels::resize_bilinear(x, state.range(2), state.range(2), true).data_ptr());
}
BENCHMARK(BM_ResizeLogits)
    ->ArgNames({"C", "h", "out"})
    ->Args({13, 64, 256})->Args({13, 128, 512})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

}  // namespace
