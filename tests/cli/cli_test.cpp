// The t4t tool as a user runs it: commands, outputs, exit codes and one-line errors.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "t4t/checkpoint/checkpoint.h"
#include "t4t/core/fs.h"
#include "t4t/core/image_io.h"
#include "test_util.h"

using namespace t4t;
namespace fs = std::filesystem;

namespace {
std::string t4t_bin() { return (build_dir() / "t4t").string(); }
std::string ref(const std::string& name) { return (reference_dir() / name).string(); }
int t4t_run(const std::string& args, std::string* out) { return run_command(t4t_bin() + " " + args, out); }
}  // namespace

TEST(Cli, HelpOnEveryCommand) {
  for (const char* cmd : {"info", "check", "convert", "segment", "eval", "calibrate"}) {
    std::string out;
    EXPECT_EQ(t4t_run(std::string(cmd) + " --help", &out), 0) << cmd;
    EXPECT_NE(out.find("--"), std::string::npos) << cmd;
  }
}

TEST(Cli, InfoJsonGivesBothConventions) {
  std::string out;
  ASSERT_EQ(t4t_run("info --model pvt_small --classes 12,13 --size 512x512 --json", &out), 0) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_NEAR(j["paper"]["gmacs"].get<double>(), 20.69, 0.1);
  EXPECT_NEAR(j["paper"]["mparams"].get<double>(), 24.34, 0.2);
  EXPECT_GT(j["full"]["gmacs"].get<double>(), j["paper"]["gmacs"].get<double>());
}

TEST(Cli, CheckPassesOnReferenceAndFailsOnWrongModel) {
  std::string out;
  EXPECT_EQ(t4t_run("check --model pvt_tiny --classes 12,13 --checkpoint " + ref("pvt_tiny_dual_e64_c12_c13.pth") +
                        " --io " + ref("pvt_tiny_dual_io_224x224.pth"),
                    &out),
            0)
      << out;
  EXPECT_NE(out.find("out2"), std::string::npos);
  // a tolerance nobody can meet: the command must say so with a non-zero exit
  EXPECT_NE(t4t_run("check --model pvtv2_b1 --classes 19 --checkpoint " + ref("pvtv2_b1_single_e64_c19.pth") + " --io " +
                        ref("pvtv2_b1_single_io_256x256.pth") + " --tolerance 0",
                    &out),
            0);
  // the wrong architecture: one clear line naming the file, no crash
  EXPECT_EQ(t4t_run("check --model pvt_small --classes 12,13 --checkpoint " + ref("pvt_tiny_dual_e64_c12_c13.pth") +
                        " --io " + ref("pvt_tiny_dual_io_224x224.pth"),
                    &out),
            1);
  EXPECT_NE(out.find("t4t: error:"), std::string::npos) << out;
  EXPECT_NE(out.find("pvt_tiny_dual_e64_c12_c13.pth"), std::string::npos) << out;
}

TEST(Cli, TheModelAndItsInputSizeComeFromTheCheckpoint) {
  TempDir dir;
  const fs::path ck = dir.path() / "model.pth";
  fs::copy_file(ref("pvtv2_b1_single_e64_c19.pth"), ck);
  std::string out;
  ASSERT_EQ(t4t_run("info --checkpoint " + ck.string() + " --json", &out), 0) << out;
  auto j = nlohmann::json::parse(out.substr(out.find('{')));
  EXPECT_EQ(j["model"], "pvtv2_b1");
  EXPECT_EQ(j["classes"], (std::vector<int>{19}));
  EXPECT_EQ(j["size"], (std::vector<int>{512, 512}));  // nothing beside it: the flag's default
  write_file_atomically(dir.path() / "size.txt", "256x320\n");
  ASSERT_EQ(t4t_run("info --checkpoint " + ck.string() + " --json", &out), 0) << out;
  j = nlohmann::json::parse(out.substr(out.find('{')));
  EXPECT_EQ(j["size"], (std::vector<int>{256, 320}));
  ASSERT_EQ(t4t_run("info --checkpoint " + ck.string() + " --size 128x128 --json", &out), 0) << out;
  EXPECT_EQ(nlohmann::json::parse(out.substr(out.find('{')))["size"], (std::vector<int>{128, 128}));  // the flag wins
  // no model flags: the reference outputs are met
  EXPECT_EQ(t4t_run("check --checkpoint " + ck.string() + " --io " + ref("pvtv2_b1_single_io_256x256.pth"), &out), 0) << out;
  // a flag that disagrees with the file: one line naming the file, what it holds and the flag
  EXPECT_EQ(t4t_run("check --classes 12 --checkpoint " + ck.string() + " --io " + ref("pvtv2_b1_single_io_256x256.pth"), &out), 1);
  EXPECT_NE(out.find("model.pth' holds pvtv2_b1, E=64, heads 19, but --classes 12"), std::string::npos) << out;
}

TEST(Cli, ConvertWritesWhatWeReadBack) {
  TempDir dir;
  std::string out;
  const std::string dst = (dir.path() / "half.pth").string();
  ASSERT_EQ(t4t_run("convert --checkpoint " + ref("pvtv2_b1_single_e64_c19.pth") + " --out " + dst +
                        " --model pvtv2_b1 --classes 19 --dtype float16",
                    &out),
            0)
      << out;
  const StateDict sd = load_state_dict(dst);
  EXPECT_EQ(sd.size(), 262u);
  EXPECT_EQ(sd.entries[0].second.scalar_type(), at::kHalf);
  // validation against the wrong model fails and writes nothing
  const std::string dst2 = (dir.path() / "bad.pth").string();
  EXPECT_EQ(t4t_run("convert --checkpoint " + ref("pvtv2_b1_single_e64_c19.pth") + " --out " + dst2 +
                        " --model pvtv2_b1 --classes 12",
                    &out),
            1);
  EXPECT_FALSE(fs::exists(dst2));
  // --validate alone: against the model the file's keys and shapes describe
  ASSERT_EQ(t4t_run("convert --checkpoint " + ref("pvt_tiny_dual_e64_c12_c13.pth") + " --out " + dst2 + " --validate", &out), 0)
      << out;
  EXPECT_NE(out.find("validated against pvt_tiny, E=64, heads 12,13: all 312 tensors loaded"), std::string::npos) << out;
}

TEST(Cli, ConvertAveragesCheckpointsOfOneModel) {
  TempDir dir;
  std::string out;
  // a second checkpoint of the same model: the reference one with every floating tensor plus one
  StateDict shifted = load_state_dict(ref("pvtv2_b1_single_e64_c19.pth"));
  for (auto& [k, t] : shifted.entries)
    if (t.is_floating_point()) t = t + 1;
  const std::string other = (dir.path() / "shifted.pth").string(), dst = (dir.path() / "mean.pth").string();
  save_state_dict(other, shifted, true);
  ASSERT_EQ(t4t_run("convert --checkpoint " + ref("pvtv2_b1_single_e64_c19.pth") + " --average " + other + " --out " +
                        dst + " --model pvtv2_b1 --classes 19",
                    &out),
            0)
      << out;
  EXPECT_NE(out.find("averaged 2 checkpoints"), std::string::npos) << out;
  const StateDict original = load_state_dict(ref("pvtv2_b1_single_e64_c19.pth")), mean = load_state_dict(dst);
  ASSERT_EQ(mean.size(), original.size());
  for (size_t i = 0; i < mean.size(); ++i) {
    const at::Tensor& o = original.entries[i].second;
    if (o.is_floating_point()) EXPECT_TRUE(mean.entries[i].second.allclose(o + 0.5, 0, 1e-6)) << mean.entries[i].first;
  }
  // weighted: the first counts three times, (3 * x + (x + 1)) / 4 = x + 0.25
  const std::string dst3 = (dir.path() / "weighted.pth").string();
  ASSERT_EQ(t4t_run("convert --checkpoint " + ref("pvtv2_b1_single_e64_c19.pth") + " --average " + other +
                        " --weights 3,1 --out " + dst3,
                    &out),
            0)
      << out;
  EXPECT_NE(out.find("averaged 2 checkpoints, weighted"), std::string::npos) << out;
  const StateDict weighted = load_state_dict(dst3);
  for (size_t i = 0; i < weighted.size(); ++i) {
    const at::Tensor& o = original.entries[i].second;
    if (o.is_floating_point())
      EXPECT_TRUE(weighted.entries[i].second.allclose(o + 0.25, 0, 1e-6)) << weighted.entries[i].first;
  }
  // a negative weight extrapolates: 1.5 x - 0.5 (x + 1) = x - 0.5
  ASSERT_EQ(t4t_run("convert --checkpoint " + ref("pvtv2_b1_single_e64_c19.pth") + " --average " + other +
                        " --weights=1.5,-0.5 --out " + dst3,
                    &out),
            0)
      << out;
  const StateDict beyond = load_state_dict(dst3);
  for (size_t i = 0; i < beyond.size(); ++i) {
    const at::Tensor& o = original.entries[i].second;
    if (o.is_floating_point()) EXPECT_TRUE(beyond.entries[i].second.allclose(o - 0.5, 0, 1e-6)) << beyond.entries[i].first;
  }
  // weights that do not fit are refused before anything is written
  const std::string dst4 = (dir.path() / "w.pth").string();
  EXPECT_EQ(t4t_run("convert --checkpoint " + ref("pvtv2_b1_single_e64_c19.pth") + " --average " + other +
                        " --weights 3 --out " + dst4,
                    &out),
            1);
  EXPECT_NE(out.find("1 given for 2 checkpoints"), std::string::npos) << out;
  EXPECT_EQ(t4t_run("convert --checkpoint " + other + " --weights 2 --out " + dst4, &out), 1);
  EXPECT_NE(out.find("no --average"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dst4));
  // a checkpoint of another model is refused by name and nothing is written
  const std::string dst2 = (dir.path() / "bad.pth").string();
  EXPECT_EQ(t4t_run("convert --checkpoint " + ref("pvtv2_b1_single_e64_c19.pth") + " --average " +
                        ref("pvt_tiny_dual_e64_c12_c13.pth") + " --out " + dst2,
                    &out),
            1);
  EXPECT_NE(out.find("pvt_tiny_dual_e64_c12_c13.pth"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dst2));
}

TEST(Cli, SegmentWritesMasksAtImageSizeAndOverlays) {
  TempDir dir;
  const fs::path in = dir.path() / "in";
  fs::create_directories(in);
  cv::Mat img(50, 70, CV_8UC3, cv::Scalar(10, 120, 200));
  cv::imwrite((in / "a.png").string(), img);
  cv::imwrite((in / "b.jpg").string(), img);
  std::string out;
  ASSERT_EQ(t4t_run("segment --model pvt_tiny --classes 12,13 --checkpoint " + ref("pvt_tiny_dual_e64_c12_c13.pth") +
                        " --input " + in.string() + " --out " + (dir.path() / "out").string() + " --size 64x96",
                    &out),
            0)
      << out;
  for (const char* f : {"a_head1_mask.png", "a_head2_mask.png", "a_head1_overlay.jpg", "b_head2_overlay.jpg"})
    EXPECT_TRUE(fs::exists(dir.path() / "out" / f)) << f;
  const cv::Mat mask = read_label_png(dir.path() / "out" / "a_head2_mask.png");
  EXPECT_EQ(mask.size(), img.size());
  double lo, hi;
  cv::minMaxLoc(mask, &lo, &hi);
  EXPECT_LT(hi, 13);
}

TEST(Cli, BadInputGivesOneClearLine) {
  TempDir dir;
  write_file_atomically(dir.path() / "broken.png", "not an image");
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {"info --model pvt_tiny --size 500x512", "multiples of 32"},
      {"info --model pvt_giant", "unknown model"},
      {"info --classes 12,x", "--classes"},
      {"segment --input " + (dir.path() / "broken.png").string() + " --out " + (dir.path() / "o").string() +
           " --size 64x64",
       "broken.png"},
      {"segment --input " + (dir.path() / "nothing.png").string() + " --out " + (dir.path() / "o").string(), "does not exist"},
      {"check --checkpoint " + (dir.path() / "broken.png").string() + " --io " + ref("pvt_tiny_dual_io_224x224.pth"),
       "broken.png"},
  };
  for (const auto& c : cases) {
    std::string out;
    EXPECT_EQ(t4t_run(c.args, &out), 1) << c.args << "\n" << out;
    EXPECT_NE(out.find(c.expect), std::string::npos) << c.args << "\n" << out;
    EXPECT_NE(out.find("t4t: error:"), std::string::npos) << c.args << "\n" << out;
  }
}
