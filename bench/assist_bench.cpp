// The cost of the assistance logic per frame (per-frame measures + cycle aggregation + Algorithm 1),
// at the paper's camera size 320x240 and the model size 512x512. The paper's laptop spent 74.47 ms
// per frame on its assistance logic; this must stay well under 1 ms.
//   t4t_bench --benchmark_filter=Assist
#include <random>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include "t4t/assist/decision.h"
#include "t4t/assist/measures.h"

namespace {

// An indoor-like frame: floor below, walls, a glass door, a few objects, depth with holes (0).
struct Inputs {
  t4t::FrameSegmentation masks;
  cv::Mat depth_m;
};

Inputs indoor_frame(int width, int height, bool noisy) {
  Inputs in;
  cv::Mat& T = in.masks.transparency;
  cv::Mat& G = in.masks.general;
  T = cv::Mat(height, width, CV_8UC1, cv::Scalar(0));
  G = cv::Mat(height, width, CV_8UC1, cv::Scalar(11));  // wall
  G(cv::Rect(0, height / 2, width, height - height / 2)).setTo(8);  // floor
  G(cv::Rect(width / 10, height / 3, width / 6, height / 4)).setTo(4);  // chair
  G(cv::Rect(width * 2 / 3, height / 3, width / 5, height / 5)).setTo(10);  // table
  T(cv::Rect(width / 3, 0, width / 4, height * 3 / 4)).setTo(5);  // glass door
  T(cv::Rect(width * 7 / 10, height / 4, width / 20, height / 12)).setTo(10);  // bottle
  in.depth_m = cv::Mat(height, width, CV_32FC1);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      float d = 0.6f + 4.0f * (1.0f - static_cast<float>(y) / height);
      if (u(rng) < 0.1f) d = 0;  // holes: no measurement
      in.depth_m.at<float>(y, x) = d;
    }
  if (noisy) {  // worst case for the run-length pass: every pixel a new class pair
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        T.at<uint8_t>(y, x) = static_cast<uint8_t>(rng() % 12);
        G.at<uint8_t>(y, x) = static_cast<uint8_t>(rng() % 13);
      }
  }
  return in;
}

void run(benchmark::State& state, bool noisy) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const Inputs in = indoor_frame(w, h, noisy);
  t4t::AssistSettings settings;
  t4t::DecisionEngine engine(settings, true);
  double t = 0;
  size_t messages = 0;
  for (auto _ : state) {
    const t4t::FrameMeasures m = t4t::measure_frame(in.masks, in.depth_m, settings.obstacle_exclude_path);
    messages += engine.add_frame(t, m).size();
    t += 0.1;  // 10 fps: cycles close every 10 / 20 frames
    benchmark::DoNotOptimize(m);
  }
  state.counters["paper_ms"] = 74.47;
  state.counters["messages"] = static_cast<double>(messages);
  state.SetLabel(std::to_string(w) + "x" + std::to_string(h) + (noisy ? " noisy masks" : " indoor masks"));
}

void BM_AssistDecision(benchmark::State& state) { run(state, false); }
void BM_AssistDecisionNoisyMasks(benchmark::State& state) { run(state, true); }

void BM_AssistCountInstances(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const Inputs in = indoor_frame(w, h, false);
  const std::vector<int> keys = {t4t::general_key(4)};  // a pending "count chair"
  for (auto _ : state) benchmark::DoNotOptimize(t4t::measure_frame(in.masks, in.depth_m, false, keys));
  state.SetLabel(std::to_string(w) + "x" + std::to_string(h) + " with one count request");
}

}  // namespace

BENCHMARK(BM_AssistDecision)->Args({320, 240})->Args({512, 512})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AssistDecisionNoisyMasks)->Args({320, 240})->Args({512, 512})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AssistCountInstances)->Args({320, 240})->Args({512, 512})->Unit(benchmark::kMicrosecond);
