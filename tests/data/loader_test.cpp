#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <fstream>
#include <set>

#include "data_test_util.h"
#include "t4t/data/loader.h"
#include "test_util.h"

using ::testing::HasSubstr;

namespace t4t {
namespace {

// A folder dataset of n 8x6 images; sample i's mask is filled with i % 3 and its image with grey i.
std::shared_ptr<const SegmentationDataset> make_numbered(const fs::path& root, int n) {
  for (int i = 0; i < n; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%03d", i);
    test::put_image(root / "images" / (std::string(name) + ".png"), cv::Mat(6, 8, CV_8UC3, cv::Scalar::all(i)));
    test::put_grey(root / "masks" / (std::string(name) + ".png"), cv::Mat(6, 8, CV_8UC1, cv::Scalar(i % 3)));
  }
  DatasetOptions opt;
  opt.num_classes = 3;
  return make_dataset("folder", root, opt);
}

std::vector<std::vector<int64_t>> run_epoch(DataLoader& loader, int64_t epoch) {
  loader.start_epoch(epoch);
  std::vector<std::vector<int64_t>> out;
  while (auto b = loader.next()) out.push_back(b->indices);
  return out;
}

TEST(LoaderTest, BatchesCarryImagesLabelsAndBuffers) {
  TempDir tmp;
  auto ds = make_numbered(tmp.path(), 6);
  LoaderOptions opt;
  opt.batch_size = 4;
  opt.num_workers = 2;
  opt.shuffle = false;
  opt.drop_last = false;
  TrainTransformOptions t;
  t.size = {4, 2};
  t.flip = false;
  DataLoader loader(ds, make_train_transform(t), opt);
  EXPECT_EQ(loader.batches_per_epoch(), 2);
  loader.start_epoch(0);
  auto b = loader.next();
  ASSERT_TRUE(b);
  EXPECT_EQ(b->size(), 4);
  EXPECT_EQ(b->indices, (std::vector<int64_t>{0, 1, 2, 3}));
  EXPECT_EQ(b->height, 2);
  EXPECT_EQ(b->width, 4);
  ASSERT_EQ(b->pixels.size(), 4u * 3 * 2 * 4);
  ASSERT_EQ(b->targets.size(), 4u * 2 * 4);
  EXPECT_EQ(b->targets[1 * 8 + 3], 1);  // sample 1: label 1 everywhere
  EXPECT_EQ(b->targets[3 * 8 + 0], 0);
  EXPECT_NEAR(b->pixels[(2 * 3 + 0) * 8], (2 / 255.0f - 0.485f) / 0.229f, 1e-5);  // sample 2, R plane
  EXPECT_EQ(b->names[2], "002.png");
  auto last = loader.next();
  ASSERT_TRUE(last);
  EXPECT_EQ(last->size(), 2);
  EXPECT_FALSE(loader.next());
}

TEST(LoaderTest, OrderIsDeterministicAndCoversTheEpoch) {
  TempDir tmp;
  auto ds = make_numbered(tmp.path(), 13);
  LoaderOptions opt;
  opt.batch_size = 3;
  opt.drop_last = false;
  opt.seed = 7;
  TrainTransformOptions t;
  t.size = {8, 6};
  opt.num_workers = 2;
  DataLoader threaded(ds, make_train_transform(t), opt);
  opt.num_workers = 0;
  DataLoader inline_loader(ds, make_train_transform(t), opt);
  const auto a = run_epoch(threaded, 1), b = run_epoch(inline_loader, 1), c = run_epoch(threaded, 2);
  EXPECT_EQ(a, b);  // thread count does not change the order
  EXPECT_NE(a, c);  // epochs are shuffled differently
  std::multiset<int64_t> seen;
  for (const auto& batch : a) seen.insert(batch.begin(), batch.end());
  EXPECT_EQ(seen.size(), 13u);
  EXPECT_EQ(std::set<int64_t>(seen.begin(), seen.end()).size(), 13u);  // each sample once
  EXPECT_EQ(run_epoch(threaded, 1), a);  // the same epoch again: the same order
  // the augmented pixels are the same too
  threaded.start_epoch(5);
  inline_loader.start_epoch(5);
  while (auto x = threaded.next()) {
    auto y = inline_loader.next();
    ASSERT_TRUE(y);
    EXPECT_EQ(x->pixels, y->pixels);
    EXPECT_EQ(x->targets, y->targets);
  }
}

TEST(LoaderTest, ShardsAreDisjointEvenAndFormTheGlobalBatch) {
  TempDir tmp;
  auto ds = make_numbered(tmp.path(), 23);
  TrainTransformOptions t;
  t.size = {8, 6};
  const int world = 3, per_rank_batch = 2;
  LoaderOptions global_opt;
  global_opt.batch_size = per_rank_batch * world;
  global_opt.num_workers = 1;
  DataLoader global(ds, make_train_transform(t), global_opt);
  const auto global_batches = run_epoch(global, 4);
  std::vector<std::vector<std::vector<int64_t>>> per_rank;
  std::set<int64_t> all;
  size_t total = 0;
  for (int r = 0; r < world; ++r) {
    LoaderOptions opt;
    opt.batch_size = per_rank_batch;
    opt.rank = r;
    opt.world_size = world;
    opt.num_workers = 2;
    DataLoader loader(ds, make_train_transform(t), opt);
    EXPECT_EQ(loader.samples_per_epoch(), 7);  // 23 / 3
    EXPECT_EQ(loader.batches_per_epoch(), 3);
    per_rank.push_back(run_epoch(loader, 4));
    ASSERT_EQ(per_rank.back().size(), 3u);
    for (const auto& b : per_rank.back()) {
      all.insert(b.begin(), b.end());
      total += b.size();
    }
  }
  EXPECT_EQ(all.size(), total);  // disjoint
  // rank batches b together = the global batch b of one process with world x the batch size
  ASSERT_EQ(global_batches.size(), 3u);
  for (size_t b = 0; b < 3; ++b) {
    std::set<int64_t> joined;
    for (int r = 0; r < world; ++r) joined.insert(per_rank[r][b].begin(), per_rank[r][b].end());
    EXPECT_EQ(joined, std::set<int64_t>(global_batches[b].begin(), global_batches[b].end()));
  }
}

TEST(LoaderTest, EvalShardsWithoutPaddingCoverEverySampleOnce) {
  TempDir tmp;
  auto ds = make_numbered(tmp.path(), 7);
  std::multiset<int64_t> seen;
  for (int r = 0; r < 2; ++r) {
    LoaderOptions opt;
    opt.batch_size = 2;
    opt.shuffle = false;
    opt.drop_last = false;
    opt.even_shards = false;
    opt.rank = r;
    opt.world_size = 2;
    DataLoader loader(ds, make_eval_transform({}), opt);
    for (const auto& b : run_epoch(loader, 0)) seen.insert(b.begin(), b.end());
  }
  EXPECT_EQ(seen.size(), 7u);
  EXPECT_EQ(std::set<int64_t>(seen.begin(), seen.end()).size(), 7u);
}

TEST(LoaderTest, WorkerErrorsReachTheCallerWithTheFileName) {
  TempDir tmp;
  auto ds = make_numbered(tmp.path(), 5);
  std::ofstream(tmp.path() / "images" / "003.png") << "garbage";
  LoaderOptions opt;
  opt.batch_size = 1;
  opt.shuffle = false;
  opt.num_workers = 2;
  DataLoader loader(ds, make_eval_transform({}), opt);
  loader.start_epoch(0);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(loader.next());
  const std::string e = test::error_of([&] { loader.next(); });
  EXPECT_THAT(e, HasSubstr("003.png"));
  EXPECT_TRUE(loader.next());  // the rest of the epoch still comes
  loader.start_epoch(1);       // restarting while workers run is fine
  loader.stop();
}

TEST(LoaderTest, RejectsBadSettings) {
  TempDir tmp;
  auto ds = make_numbered(tmp.path(), 3);
  LoaderOptions opt;
  opt.rank = 2;
  opt.world_size = 2;
  EXPECT_THROW(DataLoader(ds, nullptr, opt), Error);
  opt = {};
  opt.batch_size = 4;  // 3 samples, drop_last: no batch
  EXPECT_THROW(DataLoader(ds, nullptr, opt), Error);
}

}  // namespace
}  // namespace t4t
