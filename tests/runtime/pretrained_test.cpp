// ImageNet-pretrained PVT checkpoints load into the encoder; what they carry besides is reported.
#include <gtest/gtest.h>
#include <torch/torch.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <cstdlib>

#include "t4t/core/error.h"
#include "t4t/runtime/inference.h"
#include "test_util.h"

using namespace t4t;

TEST(Pretrained, ImageNetPvtCheckpointLoadsIntoTheEncoder) {
  TempDir dir;
  // an ImageNet-style PVT checkpoint: the reference encoder's tensors without the "encoder." prefix,
  // plus the classifier's cls_token, norm and head
  const StateDict ref = load_state_dict((reference_dir() / "pvt_tiny_dual_e64_c12_c13.pth").string());
  StateDict imagenet;
  for (const auto& [k, t] : ref.entries)
    if (k.rfind("encoder.", 0) == 0) imagenet.insert(k.substr(8), t);
  imagenet.insert("cls_token", torch::zeros({1, 1, 512}));
  imagenet.insert("norm.weight", torch::ones({512}));
  imagenet.insert("norm.bias", torch::zeros({512}));
  imagenet.insert("head.weight", torch::zeros({1000, 512}));
  imagenet.insert("head.bias", torch::zeros({1000}));
  const std::string path = (dir.path() / "pvt_tiny_imagenet.pth").string();
  save_state_dict(path, imagenet, /*wrap=*/true);  // {"state_dict": ...}, as some releases ship it

  ModelConfig config;  // pvt_tiny dual head
  Trans4Trans model(config);
  const torch::Tensor decoder_before = model->heads[0]->pred->weight.clone();
  const LoadReport r = load_pretrained_encoder(model, path);
  EXPECT_EQ(r.loaded, imagenet.size() - 5);
  EXPECT_TRUE(r.missing.empty()) << r.summary();
  EXPECT_EQ(r.unexpected.size(), 5u) << r.summary();
  EXPECT_TRUE(model->encoder->pos_embed[3].equal(*ref.find("encoder.pos_embed4")));
  EXPECT_TRUE(model->heads[0]->pred->weight.equal(decoder_before)) << "decoders are not touched";

  // a checkpoint of another encoder matches nothing: a clear error, not a silent no-op
  ModelConfig v2;
  v2.encoder = "pvtv2_b1";
  Trans4Trans other(v2);
  StateDict unrelated;
  unrelated.insert("fc.weight", torch::zeros({3, 3}));
  save_state_dict((dir.path() / "other.pth").string(), unrelated, false);
  EXPECT_THROW(load_pretrained_encoder(other, (dir.path() / "other.pth").string()), Error);
}

TEST(Threads, OnePerAvailableCpuUnlessOmpNumThreadsIsSet) {
  const int before = at::get_num_threads();
  ASSERT_GE(available_cpus(), 1);
  const char* env = std::getenv("OMP_NUM_THREADS");
  const std::string saved = env ? env : "";
  setenv("OMP_NUM_THREADS", "1", 1);
  at::set_num_threads(1);
  use_available_cpus();
  EXPECT_EQ(at::get_num_threads(), 1) << "OMP_NUM_THREADS is the user's choice";
  unsetenv("OMP_NUM_THREADS");
  use_available_cpus();
  EXPECT_EQ(at::get_num_threads(), available_cpus());
  if (!saved.empty()) setenv("OMP_NUM_THREADS", saved.c_str(), 1);
  at::set_num_threads(before);
}

#if defined(__GLIBC__)
TEST(Memory, FreedBlocksStayInTheProcessForTheNextStep) {
  for (const char* name : {"MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_", "MALLOC_TOP_PAD_", "GLIBC_TUNABLES"})
    if (std::getenv(name) != nullptr) GTEST_SKIP() << name << " is set: the allocator is the user's choice";
  ASSERT_TRUE(keep_freed_memory());
  constexpr size_t kBlock = size_t{16} << 20;  // the size of one activation of a 256x256 training batch
  const size_t mapped_before = mallinfo2().hblkhd;
  void* block = std::malloc(kBlock);
  ASSERT_NE(block, nullptr);
  static_cast<volatile char*>(block)[kBlock - 1] = 1;
  EXPECT_EQ(mallinfo2().hblkhd, mapped_before) << "a 16 MiB block comes from the heap, not from a fresh mapping";
  std::free(block);
  EXPECT_GE(mallinfo2().keepcost, kBlock) << "the freed block stays at the heap top instead of being trimmed";

  setenv("MALLOC_TOP_PAD_", "0", 1);
  EXPECT_FALSE(keep_freed_memory()) << "an allocator variable in the environment is the user's choice";
  unsetenv("MALLOC_TOP_PAD_");
}
#endif
