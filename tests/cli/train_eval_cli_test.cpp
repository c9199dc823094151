// `t4t train` with a reference config file as it is, then `t4t eval` of what it wrote, on a small
// Trans10K-v2-layout dataset from the synthetic world.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <csignal>
#include <fstream>
#include <thread>

#include "t4t/checkpoint/checkpoint.h"
#include "t4t/sim/dataset.h"
#include "test_util.h"

using namespace t4t;
namespace fs = std::filesystem;

namespace {
fs::path make_trans10k(const fs::path& root) {
  sim::DatasetOptions d;
  d.format = "trans10k";
  d.out = root;
  d.train = 4;
  d.val = 2;
  d.test = 2;
  d.height = 64;
  d.width = 64;
  d.seed = 5;
  d.threads = 1;
  sim::write_dataset(d);
  return root;
}
std::string t4t_bin() { return (build_dir() / "t4t").string(); }
}  // namespace

TEST(TrainEvalCli, ReferenceConfigTrainsAndEvalScores) {
  TempDir dir;
  const fs::path data = make_trans10k(dir.path() / "Trans10K_cls12");
  const fs::path out = dir.path() / "run";
  const std::string config = (source_dir() / "configs" / "trans10kv2" / "pvt_tiny_FPT.yaml").string();
  std::string log;
  // the reference file as it is; the dataset root, size and length from the command line
  ASSERT_EQ(run_command(t4t_bin() + " train --config " + config + " --data-root " + data.string() +
                            " --size 64x64 --epochs 1 --batch 2 --threads 2 --set TRAIN.BACKBONE_PRETRAINED=False --out " +
                            out.string(),
                        &log),
            0)
      << log;
  ASSERT_TRUE(fs::exists(out / "best.pth")) << log;
  EXPECT_TRUE(fs::exists(out / "train.log"));
  EXPECT_TRUE(fs::exists(out / "training.png"));
  EXPECT_EQ(load_state_dict((out / "best.pth").string()).find("fpt_head.pred.weight")->size(0), 12);

  const fs::path preds = dir.path() / "preds";
  ASSERT_EQ(run_command(t4t_bin() + " eval --config " + config + " --data-root " + data.string() +
                            " --split test --checkpoint " + (out / "best.pth").string() +
                            " --size 64x64 --scales 0.5,1 --flip --json --save-predictions " + preds.string() +
                            " --confusion-plot " + (dir.path() / "plots" / "confusion.png").string(),
                        &log),
            0)
      << log;
  const auto j = nlohmann::json::parse(log.substr(log.find('{')));
  EXPECT_EQ(j["num_classes"], 12);
  EXPECT_EQ(j["images"], 2);
  EXPECT_GE(j["mIoU"].get<double>(), 0.0);
  EXPECT_LE(j["mIoU"].get<double>(), 1.0);
  EXPECT_NE(j["protocol"].get<std::string>().find("reference"), std::string::npos);
  EXPECT_TRUE(j["flip"].get<bool>());
  int pngs = 0;
  for (const auto& e : fs::directory_iterator(preds)) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, 2);
  // the confusion matrix as an image beside the JSON: 12 x 12 cells and the class names
  const cv::Mat confusion = cv::imread((dir.path() / "plots" / "confusion.png").string());
  ASSERT_FALSE(confusion.empty()) << log;
  EXPECT_GT(confusion.cols, 12 * 44);
  EXPECT_GT(confusion.rows, 12 * 44);
  // a confusion plot that cannot be written: a clear error naming it, before any evaluating
  std::ofstream(dir.path() / "not_a_folder") << "x";
  EXPECT_EQ(run_command(t4t_bin() + " eval --config " + config + " --data-root " + data.string() +
                            " --split test --checkpoint " + (out / "best.pth").string() + " --confusion-plot " +
                            (dir.path() / "not_a_folder" / "c.png").string(),
                        &log),
            1);
  EXPECT_NE(log.find("not_a_folder"), std::string::npos) << log;
  EXPECT_EQ(log.find("mIoU"), std::string::npos) << log;

  // a config key nobody knows: one clear line naming the file and the key
  std::ofstream(dir.path() / "bad.yaml") << "TRAIN:\n  EPOCHS: 1\n  NOT_A_KEY: 3\n";
  EXPECT_EQ(run_command(t4t_bin() + " train --config " + (dir.path() / "bad.yaml").string() + " --data-root " +
                            data.string() + " --out " + out.string(),
                        &log),
            1);
  EXPECT_NE(log.find("NOT_A_KEY"), std::string::npos) << log;
  EXPECT_NE(log.find("bad.yaml"), std::string::npos) << log;
}

TEST(TrainEvalCli, InterruptWritesASnapshot) {
  TempDir dir;
  const fs::path data = make_trans10k(dir.path() / "Trans10K_cls12");
  const fs::path out = dir.path() / "run";
  // a long run, interrupted with SIGINT once it is under way: it must leave a snapshot to resume from
  const std::string cmd = t4t_bin() + " train --dataset trans10k --data-root " + data.string() +
                          " --model pvt_tiny --size 64x64 --epochs 1000 --batch 2 --threads 1 --no-validate --out " +
                          out.string() + " > " + (dir.path() / "log.txt").string() + " 2>&1 & pid=$!; " +
                          "for i in $(seq 1 300); do grep -q 'train \\[' " + (dir.path() / "log.txt").string() +
                          " 2>/dev/null && break; sleep 0.1; done; sleep 1; kill -INT $pid; wait $pid";
  std::string log;
  EXPECT_EQ(run_command(cmd, &log), 0) << log;
  ASSERT_TRUE(fs::exists(out / "snapshot_last.pth")) << log;
  const auto root = read_torch_file((out / "snapshot_last.pth").string());
  EXPECT_GT(root->get("iteration")->i, 0);
  EXPECT_LT(root->get("iteration")->i, 1000);
}

TEST(TrainEvalCli, CalibrateWritesTheOffsetsIntoTheHeadBias) {
  TempDir dir;
  const fs::path data = make_trans10k(dir.path() / "Trans10K_cls12");
  const std::string ck = (reference_dir() / "pvt_tiny_dual_e64_c12_c13.pth").string();
  const std::string out = (dir.path() / "calibrated.pth").string();
  const std::string common = " --dataset trans10k --data-root " + data.string() +
                             " --model pvt_tiny --classes 12,13 --size 64x64 --threads 2 --json";
  std::string log;
  ASSERT_EQ(run_command(t4t_bin() + " calibrate --split val --checkpoint " + ck + " --out " + out + common, &log), 0) << log;
  const auto j = nlohmann::json::parse(log.substr(log.find('{')));
  const std::vector<double> offsets = j["offsets"].get<std::vector<double>>();
  ASSERT_EQ(offsets.size(), 12u);
  EXPECT_EQ(offsets[0], 0.0);
  EXPECT_EQ(j["tensor"], "fpt_head_1.pred.bias");
  EXPECT_GT(j["mIoU_after"].get<double>(), j["mIoU_before"].get<double>());  // the reference weights are far from calibrated here
  EXPECT_EQ(j["pixels"], 2 * 64 * 64);
  // only the transparency head's last bias changed, by the reported offsets
  const StateDict before = load_state_dict(ck), after = load_state_dict(out);
  ASSERT_EQ(before.size(), after.size());
  for (size_t i = 0; i < before.size(); ++i) {
    ASSERT_EQ(before.entries[i].first, after.entries[i].first);
    const at::Tensor& a = before.entries[i].second;
    const at::Tensor& b = after.entries[i].second;
    if (before.entries[i].first == "fpt_head_1.pred.bias") {
      for (int c = 0; c < 12; ++c)
        EXPECT_NEAR(b[c].item<double>() - a[c].item<double>(), offsets[c], 1e-6) << c;
    } else {
      EXPECT_TRUE(a.equal(b)) << before.entries[i].first;
    }
  }
  // t4t eval of both checkpoints on the same split gives the reported scores
  for (const auto& [checkpoint, field] : {std::pair{ck, "mIoU_before"}, std::pair{out, "mIoU_after"}}) {
    ASSERT_EQ(run_command(t4t_bin() + " eval --split val --checkpoint " + checkpoint + common, &log), 0) << log;
    const auto e = nlohmann::json::parse(log.substr(log.find('{')));
    EXPECT_NEAR(e["mIoU"].get<double>(), j[field].get<double>(), 1e-9) << field;
  }
  // without --model / --classes the checkpoint's own model is scored, the same figure
  ASSERT_EQ(run_command(t4t_bin() + " eval --split val --checkpoint " + out + " --dataset trans10k --data-root " + data.string() +
                            " --size 64x64 --threads 2 --json",
                        &log),
            0)
      << log;
  EXPECT_NEAR(nlohmann::json::parse(log.substr(log.find('{')))["mIoU"].get<double>(), j["mIoU_after"].get<double>(), 1e-9);
  EXPECT_EQ(run_command(t4t_bin() + " eval --split val --checkpoint " + out + " --dataset trans10k --data-root " + data.string() +
                            " --model pvtv2_b1 --json",
                        &log),
            1);
  EXPECT_NE(log.find("holds pvt_tiny, E=64, heads 12,13, but --model says pvtv2_b1"), std::string::npos) << log;
  // bad options: a clear error naming the value, nothing written
  const std::string bad = (dir.path() / "bad.pth").string();
  EXPECT_EQ(run_command(t4t_bin() + " calibrate --split val --checkpoint " + ck + " --out " + bad + common + " --step 0", &log), 1);
  EXPECT_NE(log.find("--step"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(bad));
}
