// `t4t robust` and `t4t eval --corrupt` on a tiny generated split: the clean score is eval's, each
// corrupted score is eval --corrupt's for the same corruption and seed, the derived figures follow from
// them, the plot is written, and bad specs are clear errors.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "t4t/checkpoint/checkpoint.h"
#include "t4t/core/paths.h"
#include "t4t/runtime/inference.h"
#include "t4t/sim/dataset.h"
#include "test_util.h"

using namespace t4t;
namespace fs = std::filesystem;

namespace {
std::string t4t_bin() { return (build_dir() / "t4t").string(); }
nlohmann::json json_of(const std::string& out) { return nlohmann::json::parse(out.substr(out.find('{'))); }

// A generated Trans10K-v2 layout with only a test split, written to `out`.
sim::DatasetOptions test_split(const fs::path& out, int images, int height, int width, uint64_t seed) {
  sim::DatasetOptions d;
  d.format = "trans10k";
  d.out = out;
  d.train = 0;
  d.val = 0;
  d.test = images;
  d.height = height;
  d.width = width;
  d.seed = seed;
  d.threads = 1;
  sim::write_dataset(d);
  return d;
}
}  // namespace

TEST(RobustCli, RobustScoresCleanAndCorruptedAsEvalDoes) {
  TempDir dir;
  const sim::DatasetOptions d = test_split(dir.path() / "t10k", 3, 64, 64, 9);
  const std::string ck = (reference_dir() / "pvt_tiny_dual_e64_c12_c13.pth").string();
  const std::string common =
      " --dataset trans10k --data-root " + d.out.string() + " --split test --checkpoint " + ck + " --size 64x64 --threads 2";
  const fs::path plot = dir.path() / "plots" / "robust.png";
  std::string log;
  ASSERT_EQ(run_command(t4t_bin() + " robust" + common + " --corrupt gaussian_noise:5 --corrupt jpeg:5 --corrupt-seed 4 --json --plot " +
                            plot.string(),
                        &log),
            0)
      << log;
  const auto r = json_of(log);
  ASSERT_EQ(r["scores"].size(), 2u) << log;
  EXPECT_EQ(r["images"], 3);
  const double clean = r["clean"]["mIoU"].get<double>();
  ASSERT_EQ(run_command(t4t_bin() + " eval" + common + " --json", &log), 0) << log;
  EXPECT_DOUBLE_EQ(json_of(log)["mIoU"].get<double>(), clean);
  // every corrupted score is eval --corrupt's, and differs from the clean one
  ASSERT_EQ(run_command(t4t_bin() + " eval" + common + " --corrupt jpeg:5 gaussian_noise:5 --corrupt-seed 4 --json", &log), 0) << log;
  const auto e = json_of(log);
  ASSERT_EQ(e["scores"].size(), 2u);
  EXPECT_EQ(e["scores"][0]["name"], "jpeg:5");
  EXPECT_DOUBLE_EQ(e["scores"][0]["mIoU"].get<double>(), r["scores"][1]["mIoU"].get<double>());
  EXPECT_DOUBLE_EQ(e["scores"][1]["mIoU"].get<double>(), r["scores"][0]["mIoU"].get<double>());
  EXPECT_EQ(e["results"][0]["corruption"], "jpeg:5");
  EXPECT_TRUE(e["clean"]["mIoU"].is_null());
  EXPECT_NE(r["scores"][0]["mIoU"].get<double>(), clean);
  // the derived figures
  const double g = r["scores"][0]["mIoU"].get<double>(), j = r["scores"][1]["mIoU"].get<double>();
  EXPECT_NEAR(r["suite_mean"].get<double>(), (g + j) / 2, 1e-12);
  EXPECT_NEAR(r["mean_relative"].get<double>(), (g + j) / 2 / clean, 1e-12);
  EXPECT_NEAR(r["scores"][0]["relative"].get<double>(), g / clean, 1e-12);
  const cv::Mat img = cv::imread(plot.string());
  EXPECT_FALSE(img.empty());
  // the Markdown table
  ASSERT_EQ(run_command(t4t_bin() + " robust" + common + " --corrupt jpeg:2", &log), 0) << log;
  EXPECT_NE(log.find("| jpeg | digital |"), std::string::npos) << log;
  EXPECT_NE(log.find("mean relative robustness"), std::string::npos) << log;
  // bad specs: one clear line naming the value, before any evaluating
  for (const std::string bad : {"jpeg:9", "snow"}) {
    EXPECT_EQ(run_command(t4t_bin() + " robust" + common + " --corrupt " + bad, &log), 1) << log;
    EXPECT_NE(log.find(bad), std::string::npos) << log;
    EXPECT_EQ(log.find("mIoU"), std::string::npos) << log;
  }
}

// --condition (the camera front end before the model, t4t/data/condition.h): robust's JSON says it,
// salt and pepper scores higher with it than without, the clean score is the same; a bad method
// is one line naming the flag.
TEST(RobustCli, ConditionRestoresSaltAndPepperAndLeavesCleanAlone) {
  TempDir dir;
  const sim::DatasetOptions d = test_split(dir.path() / "t10k", 4, 256, 256, 17);
  const std::string demo = (fs::path(T4T_SOURCE_DIR) / "models" / "demo" / "t4t_demo.pth").string();
  const std::string common = " --dataset trans10k --data-root " + d.out.string() + " --split test --checkpoint " + demo +
                             " --size 256x256 --threads 2 --corrupt impulse_noise:3 --json";
  std::string log;
  ASSERT_EQ(run_command(t4t_bin() + " robust" + common, &log), 0) << log;
  const auto plain = json_of(log);
  EXPECT_EQ(plain["condition"], false);
  ASSERT_EQ(run_command(t4t_bin() + " robust" + common + " --condition", &log), 0) << log;
  const auto conditioned = json_of(log);
  EXPECT_EQ(conditioned["condition"], true);
  EXPECT_EQ(conditioned["condition_denoise"], "gaussian");
  EXPECT_DOUBLE_EQ(conditioned["clean"]["mIoU"].get<double>(), plain["clean"]["mIoU"].get<double>());
  const double without = plain["scores"][0]["relative"].get<double>();
  const double with = conditioned["scores"][0]["relative"].get<double>();
  EXPECT_GT(with, 0.9) << log;
  EXPECT_LT(1 - with, 0.5 * (1 - without)) << log;  // at most half the loss (shipped model: 0.73 -> 0.94)
  EXPECT_EQ(run_command(t4t_bin() + " robust" + common + " --condition-denoise wavelet", &log), 1) << log;
  EXPECT_NE(log.find("--condition-denoise: 'wavelet'"), std::string::npos) << log;
}

// eval --dtype bfloat16 on the shipped model (issue 41): its JSON names the precision and the arg-max
// agreement with the same weights in float32 over every scored pixel (about 99.9% on this model: a
// few border pixels of about 49,000 change class, none would mean the low precision never ran).
TEST(RobustCli, EvalInBfloat16ReportsItsAgreementWithFloat32) {
  TempDir dir;
  const sim::DatasetOptions d = test_split(dir.path() / "t10k", 4, 96, 128, 17);
  const std::string common = " --dataset trans10k --data-root " + d.out.string() + " --split test --threads 1 --json";
  std::string log;
  ASSERT_EQ(run_command(t4t_bin() + " eval" + common, &log), 0) << log;
  const auto f32 = json_of(log);
  EXPECT_EQ(f32["dtype"], "float32");
  EXPECT_FALSE(f32.contains("argmax_agreement_vs_float32"));
  ASSERT_EQ(run_command(t4t_bin() + " eval" + common + " --dtype bfloat16", &log), 0) << log;
  const auto low = json_of(log);
  if (!cpu_has_bfloat16()) {  // the fallback: float32 ran, said on stderr
    EXPECT_EQ(low["dtype"], "float32");
    return;
  }
  EXPECT_EQ(low["dtype"], "bfloat16");
  const double agreement = low["argmax_agreement_vs_float32"].get<double>();
  EXPECT_GT(agreement, 0.98) << "the shipped model in bfloat16 disagrees with itself in float32";
  EXPECT_LT(agreement, 1.0) << "bfloat16 gave float32's classes on every pixel: did it run?";
  EXPECT_NEAR(low["mIoU"].get<double>(), f32["mIoU"].get<double>(), 0.02);
}

// The int8 mode end to end on the shipped model: calibrate-int8 writes the scales beside the
// weights (the state dict unchanged), eval --dtype int8 scores with them and reports its agreement
// with float32 (high, but below 100%: the int8 products ran), a checkpoint without scales is a clear
// error naming it, and without VNNI (forced) int8 says so and runs float32.
TEST(RobustCli, Int8CalibratesScoresAndFallsBack) {
  TempDir dir;
  const sim::DatasetOptions cal = test_split(dir.path() / "cal", 3, 96, 128, 23);
  const sim::DatasetOptions d = test_split(dir.path() / "t10k", 4, 96, 128, 17);
  const std::string calibrated = (dir.path() / "int8.pth").string();
  std::string log;
  ASSERT_EQ(run_command(t4t_bin() + " calibrate-int8 --dataset trans10k --data-root " + cal.out.string() +
                            " --split test --images 3 --threads 1 --json --out " + calibrated, &log), 0) << log;
  const auto scales = json_of(log)["input_scales"];
  EXPECT_GT(scales.size(), 50u) << "every product of the encoder and both decoders has a scale";
  for (const auto& [name, s] : scales.items()) EXPECT_GT(s.get<double>(), 0.0) << name;
  // the weights are the shipped model's, untouched
  const StateDict shipped = load_state_dict(demo_checkpoint().string()), written = load_state_dict(calibrated);
  ASSERT_EQ(written.size(), shipped.size());
  for (size_t i = 0; i < shipped.size(); ++i) {
    EXPECT_EQ(written.entries[i].first, shipped.entries[i].first);
    EXPECT_TRUE(torch::equal(written.entries[i].second, shipped.entries[i].second)) << shipped.entries[i].first;
  }
  EXPECT_EQ(read_int8_scales(calibrated).size(), scales.size());
  EXPECT_TRUE(read_int8_scales(demo_checkpoint().string()).empty());

  const std::string common = " --dataset trans10k --data-root " + d.out.string() + " --split test --threads 1 --json";
  ASSERT_EQ(run_command(t4t_bin() + " eval" + common + " --checkpoint " + calibrated, &log), 0) << log;
  const auto f32 = json_of(log);
  ASSERT_EQ(run_command(t4t_bin() + " eval" + common + " --checkpoint " + calibrated + " --dtype int8", &log), 0) << log;
  const auto low = json_of(log);
  if (cpu_has_int8()) {
    EXPECT_EQ(low["dtype"], "int8");
    const double agreement = low["argmax_agreement_vs_float32"].get<double>();
    EXPECT_GT(agreement, 0.97) << "int8 disagrees with float32 far more than quantisation explains";
    EXPECT_LT(agreement, 1.0) << "int8 gave float32's classes on every pixel: did it run?";
    EXPECT_NEAR(low["mIoU"].get<double>(), f32["mIoU"].get<double>(), 0.05);
    EXPECT_EQ(low["activations"], cpu_has_bfloat16() ? "bfloat16" : "float32");
    // without AVX512-BF16 the rest of the model stays float32, the products int8
    ASSERT_EQ(run_command("T4T_NO_BF16=1 " + t4t_bin() + " eval" + common + " --checkpoint " + calibrated + " --dtype int8", &log), 0) << log;
    const auto f32_rest = json_of(log);
    EXPECT_EQ(f32_rest["dtype"], "int8");
    EXPECT_EQ(f32_rest["activations"], "float32");
    EXPECT_LT(f32_rest["argmax_agreement_vs_float32"].get<double>(), 1.0);
    EXPECT_GT(f32_rest["argmax_agreement_vs_float32"].get<double>(), 0.97);
    // a table calibrated before the patch embeddings were products: they run in floating point, said
    std::map<std::string, float> older = read_int8_scales(calibrated);
    for (auto it = older.begin(); it != older.end();) it = it->first.find("patch_embed") != std::string::npos ? older.erase(it) : std::next(it);
    ASSERT_EQ(older.size() + 3, scales.size());
    const std::string old_table = (dir.path() / "int8_older.pth").string();
    write_int8_scales(demo_checkpoint().string(), old_table, older);
    ASSERT_EQ(run_command(t4t_bin() + " eval" + common + " --checkpoint " + old_table + " --dtype int8", &log), 0) << log;
    EXPECT_NE(log.find("no input scales for 3 patch embedding(s)"), std::string::npos) << log;
    EXPECT_NE(log.find("calibrate-int8 again"), std::string::npos) << log;
    EXPECT_NEAR(json_of(log)["mIoU"].get<double>(), f32["mIoU"].get<double>(), 0.05);
  }
  // no scales: an error naming the checkpoint and the way out
  EXPECT_NE(run_command(t4t_bin() + " eval" + common + " --dtype int8", &log), 0);
  EXPECT_NE(log.find("holds no int8 input scales"), std::string::npos) << log;
  EXPECT_NE(log.find("calibrate-int8"), std::string::npos) << log;
  // forced fallback: said on stderr, float32 ran (and named so)
  ASSERT_EQ(run_command("T4T_NO_VNNI=1 " + t4t_bin() + " eval" + common + " --checkpoint " + calibrated + " --dtype int8", &log), 0) << log;
  EXPECT_NE(log.find("no VNNI"), std::string::npos) << log;
  EXPECT_EQ(json_of(log)["dtype"], "float32");
  EXPECT_EQ(json_of(log)["mIoU"], f32["mIoU"]);
}
