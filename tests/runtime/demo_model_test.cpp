// The shipped demo model (models/demo/): it loads strictly from its float16 file as float32, and it
// has learnt the synthetic world: on freshly generated scenes it never saw, both heads score far
// above what random weights reach (a few per cent mIoU).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <fstream>
#include <string>

#include "t4t/core/error.h"
#include "t4t/core/image_io.h"
#include "t4t/data/corrupt.h"
#include "t4t/data/dataset.h"
#include "t4t/eval/evaluate.h"
#include "t4t/runtime/inference.h"
#include "t4t/runtime/predict.h"
#include "t4t/runtime/segmenter.h"
#include "t4t/sim/dataset.h"
#include "test_util.h"

using namespace t4t;

namespace {

const fs::path kDemoDir = fs::path(T4T_SOURCE_DIR) / "models" / "demo";

std::string read_word(const fs::path& p) {
  std::ifstream in(p);
  std::string s;
  in >> s;
  return s;
}

ModelConfig demo_config() {
  ModelConfig c;
  c.encoder = read_word(kDemoDir / "model.txt");
  c.classes = {12, 13};
  return c;
}

// mIoU of one head on a freshly generated test split of `format` (`test` images of seed `seed`).
double score(Trans4Trans& model, size_t head, const std::string& format, const std::string& dataset, int h, int w,
             const fs::path& dir, int test = 12, uint64_t seed = 424242 /* not a training seed of the recipe */) {
  sim::DatasetOptions o;
  o.format = format;
  o.out = dir / format;
  o.test = test;
  o.height = h;
  o.width = w;
  o.seed = seed;
  o.threads = 2;
  sim::write_dataset(o);
  DatasetOptions d;
  d.split = "test";
  std::shared_ptr<const SegmentationDataset> ds = make_dataset(dataset, o.out, d);
  EvalOptions e;
  e.size = cv::Size(w, h);
  e.num_workers = 1;
  e.progress = false;
  return evaluate(ds, make_batch_predictor(model, head, PredictOptions{}), e).mean_iou();
}

}  // namespace

TEST(DemoModel, LoadsStrictlyAsFloat32AndHasLearntTheSyntheticWorld) {
  ASSERT_TRUE(fs::exists(kDemoDir / "t4t_demo.pth")) << "the demo model ships in " << kDemoDir;
  const std::string size = read_word(kDemoDir / "size.txt");
  int h = 0, w = 0;
  ASSERT_EQ(std::sscanf(size.c_str(), "%dx%d", &h, &w), 2) << "size.txt: " << size;

  LoadReport report;
  Trans4Trans model = build_model(demo_config(), (kDemoDir / "t4t_demo.pth").string(), torch::kCPU, true, &report);
  EXPECT_TRUE(report.missing.empty() && report.unexpected.empty()) << report.summary();
  for (const auto& p : model->parameters()) ASSERT_EQ(p.scalar_type(), torch::kFloat);

  TempDir dir;
  const double transparency = score(model, 0, "trans10k", "trans10k", h, w, dir.path());
  const double general = score(model, 1, "stanford2d3d", "stanford2d3d", h, w, dir.path());
  std::printf("demo model on 12 fresh scenes per head: mIoU %.1f%% (transparency), %.1f%% (general)\n",
              100 * transparency, 100 * general);
  // random weights give a few per cent, stage 4 gave 65% / 68% here, stage 5 78% / 75%, stage 7 73% / 75%,
  // stage 8 76% / 73%, stage 9 77% / 76%, stage 10 77% / 77%, stage 11 78% / 78%, stage 12 86% / 80%,
  // stage 13 78% / 79%, stage 16 (192x192) 84% / 85%, stage 19 (256x256) 88% / 86%
  // (the shipped model's scores on the generated test splits: README; every stage's: docs/demo_model.md)
  EXPECT_GT(transparency, 0.55) << "transparency head mIoU " << transparency;
  EXPECT_GT(general, 0.55) << "general head mIoU " << general;
}

// The figures the README publishes for the shipped model, on the first published split of each head
// (200 images rendered at the model's input size, `t4t sim dataset --test 200 --seed 11` and
// `--seed 12`, scored as `t4t eval --split test` does): they must reproduce within half a point.
TEST(DemoModel, ReproducesItsPublishedScores) {
  const std::string size = read_word(kDemoDir / "size.txt");
  int h = 0, w = 0;
  ASSERT_EQ(std::sscanf(size.c_str(), "%dx%d", &h, &w), 2) << "size.txt: " << size;
  Trans4Trans model = build_model(demo_config(), (kDemoDir / "t4t_demo.pth").string(), torch::kCPU, true);
  TempDir dir;
  constexpr double kPublishedTransparency = 0.870, kPublishedGeneral = 0.879, kMargin = 0.005;
  const double transparency = score(model, 0, "trans10k", "trans10k", h, w, dir.path(), 200, 11);
  const double general = score(model, 1, "stanford2d3d", "stanford2d3d", h, w, dir.path(), 200, 12);
  std::printf("demo model, published splits: mIoU %.2f%% (transparency, close-ups seed 11; README 87.0%%), "
              "%.2f%% (general, seed 12; README 87.9%%)\n",
              100 * transparency, 100 * general);
  EXPECT_NEAR(transparency, kPublishedTransparency, kMargin);
  EXPECT_NEAR(general, kPublishedGeneral, kMargin);
}

// The camera front end in the segmenter (SegmenterOptions::condition, on in t4t assist): on a clean
// view it changes nothing, and under salt-and-pepper noise it brings the masks back close to the
// clean ones, which the model alone partly loses.
TEST(DemoModel, TheSegmentersInputConditioningRestoresMasksUnderSaltAndPepper) {
  const std::string size = read_word(kDemoDir / "size.txt");
  int h = 0, w = 0;
  ASSERT_EQ(std::sscanf(size.c_str(), "%dx%d", &h, &w), 2) << "size.txt: " << size;
  SegmenterOptions o;
  o.model = read_word(kDemoDir / "model.txt");
  o.classes = {12, 13};
  o.checkpoint = (kDemoDir / "t4t_demo.pth").string();
  o.height = h;
  o.width = w;
  ModelSegmenter plain(o);
  o.condition = ConditionOptions{};
  ModelSegmenter conditioned(o);
  auto agreement = [](const cv::Mat& a, const cv::Mat& b) {
    return static_cast<double>(cv::countNonZero(a == b)) / static_cast<double>(a.total());
  };
  for (const char* name : {"glass_closeup_1.jpg", "room_1.png"}) {
    // at the model's input size, as the benchmark corrupts (a larger frame's resizing would blend
    // the impulses into their neighbours first)
    cv::Mat clean;
    cv::resize(read_image(fs::path(T4T_SOURCE_DIR) / "assets" / "samples" / name), clean, cv::Size(w, h), 0, 0,
               cv::INTER_AREA);
    const std::vector<cv::Mat> reference = plain.segment_heads(clean);
    const std::vector<cv::Mat> same = conditioned.segment_heads(clean);
    EXPECT_FALSE(conditioned.last_condition().changed()) << name << ": " << conditioned.last_condition().describe();
    for (size_t k = 0; k < 2; ++k) EXPECT_EQ(agreement(reference[k], same[k]), 1.0) << name << " head " << k + 1;

    std::mt19937 rng(5);
    const cv::Mat noisy = corrupt(clean, {CorruptionKind::impulse_noise, 3}, rng);
    const std::vector<cv::Mat> lost = plain.segment_heads(noisy), kept = conditioned.segment_heads(noisy);
    EXPECT_GT(conditioned.last_condition().impulse_replaced, 0.01) << name;
    EXPECT_EQ(kept[0].size(), clean.size());
    for (size_t k = 0; k < 2; ++k) {
      const double without = agreement(reference[k], lost[k]), with = agreement(reference[k], kept[k]);
      std::printf("%s head %zu under impulse noise: %.1f%% of pixels as on the clean view, %.1f%% conditioned\n", name,
                  k + 1, 100 * without, 100 * with);
      EXPECT_GT(with, 0.9) << name << " head " << k + 1;
      // the pixels that change class: at most half as many (the shipped model, trained on corruptions,
      // loses 7-19% of them to this noise alone, 0-0.3% conditioned)
      EXPECT_LT(1 - with, 0.5 * (1 - without)) << name << " head " << k + 1;
    }
    // turned off mid-session (the phone page's settings), the frames reach the model as they are
    conditioned.set_condition(std::nullopt);
    const std::vector<cv::Mat> off = conditioned.segment_heads(noisy);
    for (size_t k = 0; k < 2; ++k) EXPECT_EQ(agreement(off[k], lost[k]), 1.0) << name << " head " << k + 1;
    conditioned.set_condition(ConditionOptions{});
    ConditionOptions bad;
    bad.max_blur = -1;
    EXPECT_THROW(conditioned.set_condition(bad), Error);
  }
}
