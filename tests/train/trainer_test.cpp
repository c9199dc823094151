// Training: it learns, dual-head joint training improves both heads, resuming equals an
// uninterrupted run, two processes on loopback equal one process with the same global batch, and
// workers started by a launcher's environment (torchrun, SLURM, Kubernetes) instead of flags.
#include <gtest/gtest.h>

#include <set>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#include <torch/torch.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>

#include "t4t/checkpoint/checkpoint.h"
#include "t4t/core/config.h"
#include "t4t/core/error.h"
#include "t4t/runtime/inference.h"
#include "t4t/train/distributed.h"
#include "t4t/train/loss.h"
#include "t4t/train/trainer.h"
#include "test_util.h"

using namespace t4t;
namespace fs = std::filesystem;

namespace {
// A "folder" dataset: root/{train,val}/images/NAME.png and masks/NAME.png. Class k > 0 is a
// rectangle of colour k on a noisy background (class 0): easy to learn, not trivial.
void make_shapes_dataset(const fs::path& root, int num_classes, int train_n, int val_n, int size, uint32_t seed) {
  std::mt19937 rng(seed);
  cv::RNG noise(seed);  // not cv::randu: its global generator would make the data depend on test order
  const cv::Scalar colours[] = {{40, 40, 40}, {30, 30, 220}, {40, 200, 40}, {220, 60, 30}};
  for (auto [split, n] : {std::pair<const char*, int>{"train", train_n}, {"val", val_n}}) {
    fs::create_directories(root / split / "images");
    fs::create_directories(root / split / "masks");
    for (int i = 0; i < n; ++i) {
      cv::Mat img(size, size, CV_8UC3), mask(size, size, CV_8UC1, cv::Scalar(0));
      noise.fill(img, cv::RNG::UNIFORM, cv::Scalar(0, 0, 0), cv::Scalar(60, 60, 60));
      for (int k = 1; k < num_classes; ++k) {
        const int w = size / 4 + static_cast<int>(rng() % (size / 4)), h = size / 4 + static_cast<int>(rng() % (size / 4));
        const int x = static_cast<int>(rng() % (size - w)), y = static_cast<int>(rng() % (size - h));
        cv::rectangle(img, cv::Rect(x, y, w, h), colours[k], cv::FILLED);
        cv::rectangle(mask, cv::Rect(x, y, w, h), cv::Scalar(k), cv::FILLED);
      }
      const std::string name = "s" + std::to_string(i) + ".png";
      cv::imwrite((root / split / "images" / name).string(), img);
      cv::imwrite((root / split / "masks" / name).string(), mask);
    }
  }
}

TrainOptions small_options(const fs::path& data, int num_classes, const fs::path& out) {
  TrainOptions o;
  o.config.dataset.name = "folder";
  o.config.dataset.root = data.string();
  o.config.dataset.num_classes = num_classes;
  o.config.dataset.workers = 1;
  o.config.train.crop_size = {64, 64};
  o.config.train.base_size = 64;
  o.config.train.batch_size = 4;
  o.config.train.epochs = 2;
  o.config.train.log_iter = 1;
  o.config.solver.lr = 1e-4;
  o.model.encoder = "pvt_tiny";
  o.model.drop_path = 0.0;
  o.model.classes.clear();  // from the dataset(s)
  o.out_dir = out.string();
  o.loader_workers = 1;
  o.progress = false;
  return o;
}

double max_weight_difference(const std::string& a, const std::string& b) {
  const StateDict x = load_state_dict(a), y = load_state_dict(b);
  EXPECT_EQ(x.size(), y.size());
  double diff = 0;
  for (size_t i = 0; i < x.size() && i < y.size(); ++i) {
    EXPECT_EQ(x.entries[i].first, y.entries[i].first);
    diff = std::max(diff, (x.entries[i].second - y.entries[i].second).abs().max().item<double>());
  }
  return diff;
}

int free_port() {
  std::random_device rd;
  return 20000 + static_cast<int>(rd() % 20000);
}
}  // namespace

TEST(Schedule, PolyLearningRate) {
  EXPECT_DOUBLE_EQ(poly_learning_rate(1e-4, 0, 100, 0.9), 1e-4);
  EXPECT_NEAR(poly_learning_rate(1e-4, 50, 100, 0.9), 1e-4 * std::pow(0.5, 0.9), 1e-15);
  EXPECT_DOUBLE_EQ(poly_learning_rate(1e-4, 100, 100, 0.9), 0.0);
}

TEST(Schedule, WarmupThenPolyOverTheRest) {
  // linear: from the factor to 1 over the warm-up, then poly over the remaining 90 iterations
  EXPECT_DOUBLE_EQ(warmup_poly_factor(0, 100, 10, 0.1, "linear", 0.9), 0.1);
  EXPECT_NEAR(warmup_poly_factor(5, 100, 10, 0.1, "linear", 0.9), 0.55, 1e-12);
  EXPECT_DOUBLE_EQ(warmup_poly_factor(10, 100, 10, 0.1, "linear", 0.9), 1.0);
  EXPECT_NEAR(warmup_poly_factor(55, 100, 10, 0.1, "linear", 0.9), std::pow(0.5, 0.9), 1e-12);
  EXPECT_DOUBLE_EQ(warmup_poly_factor(100, 100, 10, 0.1, "linear", 0.9), 0.0);
  EXPECT_DOUBLE_EQ(warmup_poly_factor(3, 100, 10, 0.25, "constant", 0.9), 0.25);
  // no warm-up: the plain poly schedule
  EXPECT_DOUBLE_EQ(warmup_poly_factor(50, 100, 0, 0.1, "linear", 0.9), poly_learning_rate(1.0, 50, 100, 0.9));
}

// Two classes, one row of pixels whose true-class probabilities are known: logit 0 for class 0 and
// log(p / (1 - p)) for class 1, with every target 1, so p(true) = p. One pixel is ignored.
struct KnownPixels {
  std::vector<double> p{0.9, 0.8, 0.6, 0.5, 0.95, 0.3, 0.5, 0.99};
  torch::Tensor logits, targets;
  KnownPixels() {
    logits = torch::zeros({1, 2, 1, static_cast<int64_t>(p.size())});
    targets = torch::ones({1, 1, static_cast<int64_t>(p.size())}, torch::kInt64);
    for (size_t i = 0; i < p.size(); ++i) logits[0][1][0][static_cast<int64_t>(i)] = std::log(p[i] / (1 - p[i]));
    targets[0][0][6] = -1;
    logits.set_requires_grad(true);
  }
  double nll_sum(std::initializer_list<int> pixels) const {
    double s = 0;
    for (int i : pixels) s -= std::log(p[static_cast<size_t>(i)]);
    return s;
  }
};

TEST(Loss, CrossEntropySumCountsEveryLabelledPixel) {
  KnownPixels k;
  const PixelLossSum l = cross_entropy_sum(k.logits, k.targets, OhemOptions{});
  EXPECT_EQ(l.count.item<double>(), 7);
  EXPECT_NEAR(l.sum.item<double>(), k.nll_sum({0, 1, 2, 3, 4, 5, 7}), 1e-5);
}

TEST(Loss, OhemKeepsThePixelsBelowTheThresholdAndAtLeastMinKept) {
  KnownPixels k;
  // min_kept 2: the 2nd smallest p (0.5) is under 0.7, so the threshold stays 0.7: 0.6, 0.5, 0.3
  PixelLossSum l = cross_entropy_sum(k.logits, k.targets, OhemOptions{true, 0.7, 2});
  EXPECT_EQ(l.count.item<double>(), 3);
  EXPECT_NEAR(l.sum.item<double>(), k.nll_sum({2, 3, 5}), 1e-5);
  // min_kept 5: the threshold rises to the 5th smallest p (0.9), which itself counts
  l = cross_entropy_sum(k.logits, k.targets, OhemOptions{true, 0.7, 5});
  EXPECT_EQ(l.count.item<double>(), 5);
  EXPECT_NEAR(l.sum.item<double>(), k.nll_sum({0, 1, 2, 3, 5}), 1e-5);
  // min_kept 0 means a sixteenth of the 7 labelled pixels (0): the plain threshold
  EXPECT_EQ(cross_entropy_sum(k.logits, k.targets, OhemOptions{true, 0.7, 0}).count.item<double>(), 3);
  // more to keep than there are labelled pixels: all of them, as without OHEM
  EXPECT_EQ(cross_entropy_sum(k.logits, k.targets, OhemOptions{true, 0.7, 8}).count.item<double>(), 7);
  // only the kept pixels get a gradient; the ignored one never does
  l = cross_entropy_sum(k.logits, k.targets, OhemOptions{true, 0.7, 2});
  l.sum.backward();
  const torch::Tensor g = k.logits.grad()[0][1][0];
  for (int i = 0; i < 8; ++i) {
    const bool kept = i == 2 || i == 3 || i == 5;
    if (kept) EXPECT_LT(g[i].item<double>(), 0) << "pixel " << i;
    else EXPECT_EQ(g[i].item<double>(), 0) << "pixel " << i;
  }
}

// Lovász-softmax: on (nearly) one-hot probabilities it is 1 - the batch's IoU averaged over the classes
// in the labels, counted here directly; ignored pixels neither count nor get a gradient.
TEST(Loss, LovaszOnOneHotPredictionsIsOneMinusTheMeanIoUOfThePresentClasses) {
  torch::manual_seed(3);
  const int64_t C = 5;
  torch::Tensor targets = torch::randint(0, C - 1, {2, 9, 7}, torch::kInt64);  // class 4 never labelled
  targets.index_put_({0, 0}, -1);
  const torch::Tensor predicted = torch::randint(0, C, {2, 9, 7}, torch::kInt64);
  torch::Tensor logits = torch::one_hot(predicted, C).permute({0, 3, 1, 2}).to(torch::kFloat64) * 40.0;
  logits.set_requires_grad(true);
  const torch::Tensor loss = lovasz_softmax_loss(logits, targets);

  double iou_sum = 0;
  int present = 0;
  for (int64_t c = 0; c < C; ++c) {
    const torch::Tensor valid = targets >= 0, label = (targets == c) & valid, pred = (predicted == c) & valid;
    if (label.sum().item<int64_t>() == 0) continue;
    ++present;
    iou_sum += (label & pred).sum().item<double>() / (label | pred).sum().item<double>();
  }
  ASSERT_EQ(present, 4);
  EXPECT_NEAR(loss.item<double>(), 1.0 - iou_sum / present, 1e-9);

  // the ignored row: other logits there change nothing, and it gets no gradient
  torch::Tensor other = logits.detach().clone();
  other.index_put_({0, torch::indexing::Slice(), 0}, torch::randn({C, 7}, torch::kFloat64));
  EXPECT_NEAR(lovasz_softmax_loss(other, targets).item<double>(), loss.item<double>(), 1e-12);
  loss.backward();
  EXPECT_EQ(logits.grad().index({0, torch::indexing::Slice(), 0}).abs().sum().item<double>(), 0.0);
  EXPECT_GT(logits.grad().abs().sum().item<double>(), 0.0);
  // no labelled pixel at all: zero, still part of the graph
  const torch::Tensor none = lovasz_softmax_loss(logits, torch::full({2, 9, 7}, -1, torch::kInt64));
  EXPECT_EQ(none.item<double>(), 0.0);
  EXPECT_TRUE(none.requires_grad());
}

// Gradient descent on free logits with the Lovász loss alone drives a random prediction to the labels.
TEST(Loss, LovaszGradientStepsRaiseTheIoU) {
  torch::manual_seed(4);
  const torch::Tensor targets = torch::randint(0, 3, {1, 12, 12}, torch::kInt64);
  torch::Tensor logits = torch::randn({1, 3, 12, 12}, torch::kFloat64).requires_grad_(true);
  torch::optim::SGD sgd({logits}, torch::optim::SGDOptions(50.0));
  const double first = lovasz_softmax_loss(logits, targets).item<double>();
  for (int step = 0; step < 60; ++step) {
    sgd.zero_grad();
    lovasz_softmax_loss(logits, targets).backward();
    sgd.step();
  }
  EXPECT_LT(lovasz_softmax_loss(logits, targets).item<double>(), first / 4);
  EXPECT_GT((logits.argmax(1) == targets).to(torch::kFloat64).mean().item<double>(), 0.95);
}

// 8 images of one rectangle, validated on the same 8 (dir/data), run folder dir/run, no mirroring:
// a small model must fit them within a few epochs.
TrainOptions overfit_options(const fs::path& dir, int epochs) {
  make_shapes_dataset(dir / "data", 2, 8, 0, 64, 1);
  fs::copy(dir / "data" / "train", dir / "data" / "val", fs::copy_options::recursive);
  TrainOptions o = small_options(dir / "data", 2, dir / "run");
  o.config.train.epochs = epochs;
  o.config.solver.lr = 4e-4;
  o.config.aug.mirror = false;
  return o;
}

TEST(Trainer, OverfitsASmallDataset) {
  TempDir dir;
  const TrainResult r = train(overfit_options(dir.path(), 30));
  EXPECT_TRUE(r.finished);
  EXPECT_EQ(r.iterations, 60);
  ASSERT_EQ(r.history.size(), 30u);
  EXPECT_GT(r.best_miou, 0.9) << "a small model must overfit 8 images";
  EXPECT_LT(r.history.back().loss, r.history.front().loss);
  for (const char* f : {"best.pth", "final.pth", "snapshot_last.pth", "train.log", "training.png", "config.yaml"})
    EXPECT_TRUE(fs::exists(dir.path() / "run" / f)) << f;
}

TEST(Trainer, LearnsWithTheOhemLoss) {
  TempDir dir;
  TrainOptions o = overfit_options(dir.path(), 12);
  o.config.solver.ohem = true;
  const TrainResult r = train(o);
  EXPECT_GT(r.best_miou, 0.9) << "hard pixels alone must still fit 8 images";
  std::ifstream log(dir.path() / "run" / "train.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("OHEM"), std::string::npos);
}

TEST(Trainer, LearnsWithTheLovaszLoss) {
  TempDir dir;
  TrainOptions o = overfit_options(dir.path(), 12);
  o.config.solver.loss_name = "lovasz";
  const TrainResult r = train(o);
  EXPECT_GT(r.best_miou, 0.9) << "the Lovász loss alone must fit 8 images";
  std::ifstream log(dir.path() / "run" / "train.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("Lovász"), std::string::npos);
}

// Joint training: a 2-class dataset in dir/a for the first head, a 3-class one in dir/b for the
// second (train / val images and seed each), run folder dir/run.
TrainOptions dual_head_options(const fs::path& dir, int train_a, int val_a, uint32_t seed_a, int train_b, int val_b,
                               uint32_t seed_b) {
  make_shapes_dataset(dir / "a", 2, train_a, val_a, 64, seed_a);
  make_shapes_dataset(dir / "b", 3, train_b, val_b, 64, seed_b);
  TrainOptions o = small_options(dir / "a", 2, dir / "run");
  o.config.dataset2 = o.config.dataset;
  o.config.dataset2.root = (dir / "b").string();
  o.config.dataset2.num_classes = 3;
  return o;
}

TEST(Trainer, DualHeadJointTrainingImprovesBothHeads) {
  TempDir dir;
  TrainOptions o = dual_head_options(dir.path(), 8, 4, 2, 8, 4, 3);
  o.config.train.epochs = 12;
  o.config.solver.lr = 4e-4;
  const TrainResult r = train(o);
  ASSERT_EQ(r.history.size(), 12u);
  ASSERT_EQ(r.history.front().miou.size(), 2u);
  for (int head = 0; head < 2; ++head) {
    EXPECT_GT(r.history.back().miou[head], r.history.front().miou[head] + 0.05) << "head " << head + 1;
    EXPECT_GT(r.history.back().miou[head], 0.6) << "head " << head + 1;
  }
  const StateDict sd = load_state_dict((dir.path() / "run" / "final.pth").string());
  EXPECT_EQ(sd.find("fpt_head_2.pred.weight")->size(0), 3);
}

TEST(Trainer, TheSecondHeadCanTakeASmallerBatch) {
  // DATASET2.BATCH_SIZE: the second dataset (2 images) is too small for TRAIN.BATCH_SIZE (4)
  TempDir dir;
  TrainOptions o = dual_head_options(dir.path(), 8, 2, 4, 2, 2, 5);
  o.config.train.epochs = 1;
  try {
    train(o);
    FAIL() << "a batch of 4 from 2 images must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no batch of 4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(o.config.dataset2.root), std::string::npos) << e.what();
  }
  set_config_value(o.config, "DATASET2.BATCH_SIZE", "2");
  EXPECT_THROW(set_config_value(o.config, "DATASET2.BATCH_SIZE", "-1"), Error);
  ASSERT_EQ(o.config.dataset2.batch_size, 2);
  const TrainResult r = train(o);
  EXPECT_TRUE(r.finished);
  EXPECT_EQ(r.iterations, 2);  // the epoch is the first dataset's: 8 / 4
  std::ifstream log(dir.path() / "run" / "train.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("batch 4 + 2 x 1 process(es)"), std::string::npos) << text;
  std::ifstream written(dir.path() / "run" / "config.yaml");
  const std::string yaml((std::istreambuf_iterator<char>(written)), std::istreambuf_iterator<char>());
  EXPECT_NE(yaml.find("BATCH_SIZE: 2"), std::string::npos) << yaml;
}

TEST(Trainer, ResumingGivesTheWeightsOfAnUninterruptedRun) {
  TempDir dir;
  make_shapes_dataset(dir.path() / "data", 3, 12, 4, 64, 4);
  TrainOptions full = small_options(dir.path() / "data", 3, dir.path() / "full");
  full.model.drop_path = 0.1;  // stochastic depth on: the RNG state must be part of the snapshot
  const TrainResult a = train(full);
  EXPECT_EQ(a.iterations, 6);
  TrainOptions part = full;
  part.out_dir = (dir.path() / "part").string();
  part.stop_after_iterations = 4;  // in the middle of the second epoch
  const TrainResult b1 = train(part);
  EXPECT_FALSE(b1.finished);
  EXPECT_EQ(b1.iterations, 4);
  part.stop_after_iterations = -1;
  part.resume = b1.last_snapshot;
  const TrainResult b2 = train(part);
  EXPECT_TRUE(b2.finished);
  EXPECT_EQ(b2.iterations, 6);
  EXPECT_LE(max_weight_difference(a.final_weights, b2.final_weights), 1e-6);
}

TEST(Trainer, TwoProcessesOnLoopbackEqualOneProcessWithTheSameGlobalBatch) {
  TempDir dir;
  make_shapes_dataset(dir.path() / "data", 2, 8, 2, 64, 5);
  const std::string bin = (build_dir() / "t4t").string();
  const std::string common = " train --dataset folder --data-root " + (dir.path() / "data").string() +
                             " --set DATASET.NUM_CLASSES=2 --model pvt_tiny --size 64x64 --epochs 2 --drop-path 0"
                             " --workers 1 --threads 1";
  std::string out;
  ASSERT_EQ(run_command(bin + common + " --batch 4 --out " + (dir.path() / "one").string(), &out), 0) << out;
  const std::string master = "127.0.0.1:" + std::to_string(free_port());
  const std::string two = " --batch 2 --world-size 2 --master " + master + " --save-every-rank --out " + (dir.path() / "two").string();
  const std::string cmd = "(" + bin + common + two + " --rank 1 > " + (dir.path() / "rank1.log").string() + " 2>&1 &) ; " +
                          bin + common + two + " --rank 0; s=$?; sleep 1; cat " + (dir.path() / "rank1.log").string() + "; exit $s";
  ASSERT_EQ(run_command(cmd, &out), 0) << out;
  for (int i = 0; i < 100 && !fs::exists(dir.path() / "two" / "final_rank1.pth"); ++i) usleep(100000);
  const std::string r0 = (dir.path() / "two" / "final.pth").string(), r1 = (dir.path() / "two" / "final_rank1.pth").string();
  ASSERT_TRUE(fs::exists(r0) && fs::exists(r1)) << out;
  EXPECT_EQ(max_weight_difference(r0, r1), 0.0) << "both ranks end with identical weights";
  // Not 0: the two ranks' mean gradient is summed in another order than one batch of 4, and AdamW
  // divides each step by the root of its own running square, so float rounding in tiny gradients
  // grows (8.7e-6 on this data, in any test order; up to 3.8e-5 was seen when the data still came from
  // OpenCV's global generator); a missing or wrong allreduce moves weights by whole learning rates.
  EXPECT_LE(max_weight_difference(r0, (dir.path() / "one" / "final.pth").string()), 2e-5)
      << "two processes with batch 2 equal one process with batch 4";
  // Only rank 0 writes snapshots, checkpoints and plots: the two-process folder holds what the one-
  // process run wrote, plus rank 1's own final weights (--save-every-rank), and no temporary file of
  // the atomic writer (PATH.tmp.PID.N) is left behind by ranks racing on one name.
  auto names_in = [](const fs::path& d) {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(d)) names.insert(e.path().filename().string());
    return names;
  };
  std::set<std::string> expected = names_in(dir.path() / "one");
  expected.insert("final_rank1.pth");
  const std::set<std::string> written = names_in(dir.path() / "two");
  EXPECT_EQ(written, expected);
  for (const auto& name : written) EXPECT_EQ(name.find(".tmp"), std::string::npos) << "left behind: " << name;
}

// Two workers as torchrun, a SLURM script or a Kubernetes operator starts them: no distributed flags,
// RANK, WORLD_SIZE, LOCAL_RANK, LOCAL_WORLD_SIZE, MASTER_ADDR and MASTER_PORT in the environment.
// kAgentStore: as torchrun's agent does, the test serves the rendezvous store itself and the workers
// only join it (TORCHELASTIC_USE_AGENT_STORE=True); kTorchrun: PyTorch's own torchrun starts them.
enum class Launch { kOwnStore, kAgentStore, kTorchrun };
void train_two_workers_from_the_environment(Launch launch) {
  const bool agent_store = launch != Launch::kOwnStore;
  TempDir dir;
  make_shapes_dataset(dir.path() / "data", 2, 4, 0, 64, 5);
  const std::string bin = (build_dir() / "t4t").string();
  const fs::path out = dir.path() / "two";
  const std::string common = " train --dataset folder --data-root " + (dir.path() / "data").string() +
                             " --set DATASET.NUM_CLASSES=2 --model pvt_tiny --size 64x64 --epochs 1 --batch 2 --drop-path 0"
                             " --workers 1 --no-validate --save-every-rank --out " + out.string();
  const int port = free_port();
  c10::intrusive_ptr<c10d::TCPStore> store;
  if (launch == Launch::kAgentStore) {
    c10d::TCPStoreOptions so;
    so.port = static_cast<uint16_t>(port);
    so.isServer = true;
    so.waitWorkers = false;
    so.timeout = std::chrono::seconds(60);
    store = c10::make_intrusive<c10d::TCPStore>("127.0.0.1", so);
  }
  auto env = [&](int rank) {
    return "env RANK=" + std::to_string(rank) + " WORLD_SIZE=2 LOCAL_RANK=" + std::to_string(rank) +
           " LOCAL_WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=" + std::to_string(port) +
           (agent_store ? " TORCHELASTIC_USE_AGENT_STORE=True TORCHELASTIC_RESTART_COUNT=0" : "") + " ";
  };
  const std::string log1 = (dir.path() / "rank1.log").string();
  const std::string cmd = launch == Launch::kTorchrun
                              ? "torchrun --nnodes=1 --nproc_per_node=2 --master_addr=127.0.0.1 --master_port=" +
                                    std::to_string(port) + " --no_python " + bin + common
                              : "{ (" + env(1) + bin + common + " > " + log1 + " 2>&1 &) ; " + env(0) + bin + common +
                                    " 2>&1; s=$?; sleep 1; cat " + log1 + "; exit $s; }";
  std::string text;
  ASSERT_EQ(run_command(cmd, &text), 0) << text;
  for (int i = 0; i < 100 && !fs::exists(out / "final_rank1.pth"); ++i) usleep(100000);
  ASSERT_TRUE(fs::exists(out / "final.pth") && fs::exists(out / "final_rank1.pth")) << text;
  EXPECT_EQ(max_weight_difference((out / "final.pth").string(), (out / "final_rank1.pth").string()), 0.0)
      << "both ranks end with identical weights: they trained as one group";
  const std::string threads = std::to_string(std::max(1, available_cpus() / 2));
  for (int rank : {0, 1})
    EXPECT_NE(text.find("t4t train: rank " + std::to_string(rank) + " of 2 (local rank " + std::to_string(rank) +
                        "), rendezvous at 127.0.0.1:" + std::to_string(port) +
                        (agent_store ? " (the launcher's store)" : "") + ", " + threads + " threads"),
              std::string::npos)
        << text;
  std::ifstream log(out / "train.log");
  const std::string train_log((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(train_log.find("x 2 process(es)"), std::string::npos) << train_log;
}

TEST(Trainer, TwoWorkersFromTheLauncherEnvironment) { train_two_workers_from_the_environment(Launch::kOwnStore); }

TEST(Trainer, TwoWorkersJoinTheLaunchersOwnStore) { train_two_workers_from_the_environment(Launch::kAgentStore); }

// Debian 12's torchrun (python3-torch 1.13.1 on Python 3.11) fails before starting any worker
// (AttributeError in elastic/multiprocessing to_map): run it by hand where a working torchrun exists.
TEST(Trainer, DISABLED_TorchrunStartsTwoWorkers) {
  if (run_command("command -v torchrun") != 0) GTEST_SKIP() << "no torchrun here (Debian: python3-torch)";
  train_two_workers_from_the_environment(Launch::kTorchrun);
}

TEST(Trainer, LauncherEnvironmentFillsOnlyWhatTheFlagsLeaveOut) {
  LauncherEnvironment env;
  env.rank = 3;
  env.world_size = 8;
  env.local_rank = 1;
  env.master_addr = "10.0.0.7";
  env.master_port = 29400;
  DistributedOptions o;
  const DistributedOptions from_env = with_launcher_environment(o, env, {});
  EXPECT_EQ(from_env.rank, 3);
  EXPECT_EQ(from_env.world_size, 8);
  EXPECT_EQ(from_env.local_rank, 1);
  EXPECT_EQ(from_env.master, "10.0.0.7:29400");
  EXPECT_FALSE(from_env.external_store);
  o.rank = 0;
  o.world_size = 1;
  o.master = "127.0.0.1:1234";
  const DistributedOptions flags = with_launcher_environment(o, env, {true, true, true});
  EXPECT_EQ(flags.rank, 0);
  EXPECT_EQ(flags.world_size, 1);
  EXPECT_EQ(flags.master, "127.0.0.1:1234");
  LauncherEnvironment port_only;
  port_only.master_port = 29555;
  EXPECT_EQ(with_launcher_environment(DistributedOptions{}, port_only, {}).master, "127.0.0.1:29555");
  LauncherEnvironment agent = env;
  agent.agent_store = true;
  agent.restart_count = 2;
  const DistributedOptions joined = with_launcher_environment(DistributedOptions{}, agent, {});
  EXPECT_TRUE(joined.external_store);
  EXPECT_EQ(joined.store_prefix, "/worker/attempt_2");
  // a malformed variable names itself, its value and what it should be
  ::setenv("WORLD_SIZE", "two", 1);
  try {
    (void)launcher_environment();
    ADD_FAILURE() << "WORLD_SIZE=two must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("WORLD_SIZE='two' is not a process count"), std::string::npos) << e.what();
  }
  ::unsetenv("WORLD_SIZE");
  ::setenv("MASTER_PORT", "", 1);  // empty: unset
  EXPECT_FALSE(launcher_environment().master_port.has_value());
  ::unsetenv("MASTER_PORT");
}

TEST(Trainer, InitWeightsStartFromAWholeModelCheckpoint) {
  TempDir dir;
  make_shapes_dataset(dir.path() / "data3", 3, 8, 0, 64, 7);
  TrainOptions o = small_options(dir.path() / "data3", 3, dir.path() / "a");
  o.validate = false;
  o.config.train.epochs = 1;
  const TrainResult a = train(o);
  // with a learning rate of 0 the parameters stay where they started: exactly the checkpoint's
  // (batch-norm statistics still move in training mode, so only parameters are compared)
  auto parameter_difference = [](const std::string& x, const std::string& y) {
    const StateDict p = load_state_dict(x), q = load_state_dict(y);
    double diff = 0;
    for (const auto& [key, value] : p.entries) {
      if (key.find("running_") != std::string::npos || key.find("num_batches_tracked") != std::string::npos) continue;
      const torch::Tensor* other = q.find(key);
      EXPECT_NE(other, nullptr) << key;
      if (other != nullptr && other->sizes() == value.sizes())
        diff = std::max(diff, (value - *other).abs().max().item<double>());
    }
    return diff;
  };
  TrainOptions f = o;
  f.out_dir = (dir.path() / "b").string();
  f.init_weights = a.final_weights;
  f.config.solver.lr = 0.0;
  const TrainResult b = train(f);
  EXPECT_EQ(parameter_difference(a.final_weights, b.final_weights), 0.0);
  TrainOptions g = f;
  g.out_dir = (dir.path() / "c").string();
  g.init_weights.clear();
  g.config.seed = o.config.seed + 1;
  EXPECT_GT(parameter_difference(a.final_weights, train(g).final_weights), 1e-3) << "without --init: fresh weights";
  // another class count: the encoder comes from the checkpoint, the head of another shape stays fresh
  make_shapes_dataset(dir.path() / "data2", 2, 8, 0, 64, 8);
  TrainOptions h = small_options(dir.path() / "data2", 2, dir.path() / "d");
  h.validate = false;
  h.config.train.epochs = 1;
  h.config.solver.lr = 0.0;
  h.init_weights = a.final_weights;
  const TrainResult d = train(h);
  const StateDict sa = load_state_dict(a.final_weights), sd = load_state_dict(d.final_weights);
  const std::string encoder_key = sa.entries.front().first;
  EXPECT_TRUE(torch::equal(*sa.find(encoder_key), *sd.find(encoder_key))) << encoder_key;
  ASSERT_NE(sd.find("fpt_head.pred.weight"), nullptr);
  EXPECT_EQ(sd.find("fpt_head.pred.weight")->size(0), 2);
  // a checkpoint with nothing of this model is an error naming the file
  save_state_dict((dir.path() / "other.pth").string(), StateDict{{{"unrelated.weight", torch::zeros({2})}}});
  h.init_weights = (dir.path() / "other.pth").string();
  try {
    train(h);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("other.pth"), std::string::npos) << e.what();
  }
}

TEST(Trainer, BadInputIsAClearError) {
  TempDir dir;
  TrainOptions o = small_options(dir.path() / "missing", 2, dir.path() / "run");
  try {
    train(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
  make_shapes_dataset(dir.path() / "data", 2, 2, 0, 64, 6);
  o = small_options(dir.path() / "data", 2, dir.path() / "run");
  o.config.train.crop_size = {60, 64};
  EXPECT_THROW(train(o), Error);
  o = small_options(dir.path() / "data", 2, dir.path() / "run");
  o.validate = false;
  o.config.train.batch_size = 8;  // more than the 2 samples
  EXPECT_THROW(train(o), Error);
  o = small_options(dir.path() / "data", 2, dir.path() / "run");
  o.config.solver.ohem_thresh = 1.5;
  try {
    train(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("SOLVER.OHEM_THRESH"), std::string::npos) << e.what();
  }
}
