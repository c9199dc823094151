// The model reproduces the PyTorch reference: both fixture checkpoints, every stored tensor.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>

#include "t4t/core/error.h"
#include "t4t/kernels/linear.h"
#include "t4t/runtime/inference.h"
#include "test_util.h"

using namespace t4t;
namespace fs = std::filesystem;

namespace {
// A pvt_tiny model with these heads, its weights initialised from `seed`, in evaluation mode.
Trans4Trans eval_pvt_tiny(std::vector<int> classes, uint64_t seed) {
  ModelConfig config;
  config.encoder = "pvt_tiny";
  config.classes = std::move(classes);
  Trans4Trans model(config);
  initialize_weights(model, seed);
  model->eval();
  return model;
}

struct ReferenceCase {
  std::string encoder;
  std::vector<int> classes;
  std::string checkpoint, io;
};

void expect_reproduces(const ReferenceCase& rc) {
  ModelConfig config;
  config.encoder = rc.encoder;
  config.classes = rc.classes;
  LoadReport report;
  Trans4Trans model = build_model(config, (reference_dir() / rc.checkpoint).string(), torch::kCPU, true, &report);
  EXPECT_TRUE(report.ok()) << report.summary();
  const StateDict io = load_state_dict((reference_dir() / rc.io).string());
  torch::InferenceMode guard;
  ModelOutput out = model->forward(*io.find("input"), /*return_features=*/true);
  ASSERT_EQ(out.features.size(), 4u);
  ASSERT_EQ(out.logits.size(), rc.classes.size());
  for (size_t k = 0; k < 4; ++k) {
    const at::Tensor* ref = io.find("c" + std::to_string(k + 1));
    ASSERT_NE(ref, nullptr);
    ASSERT_EQ(ref->sizes(), out.features[k].sizes());
    EXPECT_LE((out.features[k] - *ref).abs().max().item<double>(), 1e-4) << "c" << k + 1;
  }
  for (size_t k = 0; k < rc.classes.size(); ++k) {
    const at::Tensor* ref = io.find("out" + std::to_string(k + 1));
    ASSERT_NE(ref, nullptr);
    ASSERT_EQ(ref->sizes(), out.logits[k].sizes());
    EXPECT_LE((out.logits[k] - *ref).abs().max().item<double>(), 1e-4) << "out" << k + 1;
    // a misplaced layer would still give small numbers: the logits must also carry signal
    EXPECT_GT(ref->abs().max().item<double>(), 1e-2);
  }
}
}  // namespace

TEST(Reference, PvtTinyDualHeadMatchesPyTorch) {
  expect_reproduces({"pvt_tiny", {12, 13}, "pvt_tiny_dual_e64_c12_c13.pth", "pvt_tiny_dual_io_224x224.pth"});
}

TEST(Reference, PvtV2B1SingleHeadMatchesPyTorch) {
  expect_reproduces({"pvtv2_b1", {19}, "pvtv2_b1_single_e64_c19.pth", "pvtv2_b1_single_io_256x256.pth"});
}

TEST(Reference, StateDictKeysAndShapesMatchReferenceListsForEveryVariant) {
  for (const auto& entry : fs::directory_iterator(reference_dir() / "keys")) {
    const std::string name = entry.path().stem().string();  // e.g. pvt_tiny_dual_e64_c12_c13
    const auto pos = name.find(name.find("_dual_") != std::string::npos ? "_dual_" : "_single_");
    ModelConfig config;
    config.encoder = name.substr(0, pos);
    config.classes = name.find("_dual_") != std::string::npos ? std::vector<int>{12, 13} : std::vector<int>{12};
    Trans4Trans model(config);
    const StateDict sd = module_state_dict(*model);
    std::ifstream in(entry.path());
    std::string key, shape;
    size_t i = 0;
    while (in >> key && std::getline(in, shape)) {
      ASSERT_LT(i, sd.size()) << name;
      EXPECT_EQ(sd.entries[i].first, key) << name << " entry " << i;
      shape.erase(0, shape.find_first_not_of(' '));
      EXPECT_EQ(c10::str(sd.entries[i].second.sizes()), shape) << name << " " << key;
      ++i;
    }
    EXPECT_EQ(i, sd.size()) << name;
  }
}

TEST(Model, NonSquareInputsAndPositionEmbeddingResize) {
  Trans4Trans model = eval_pvt_tiny({3}, 1);
  torch::InferenceMode guard;
  auto out = model->forward(torch::randn({2, 3, 96, 160}), true);
  EXPECT_EQ(out.logits[0].sizes(), (c10::IntArrayRef{2, 3, 96, 160}));
  EXPECT_EQ(out.features[3].sizes(), (c10::IntArrayRef{2, 512, 3, 5}));
  // the stored 56x56 grid is used as is at 224x224 and resized otherwise
  EXPECT_TRUE(model->encoder->position_embedding(0, 56, 56).equal(model->encoder->pos_embed[0]));
  EXPECT_EQ(model->encoder->position_embedding(3, 3, 5).sizes(), (c10::IntArrayRef{1, 15, 512}));
}

TEST(Model, RejectsSizesThatAreNotMultiplesOf32) {
  ModelConfig config;
  config.encoder = "pvtv2_b1";
  config.classes = {2};
  Trans4Trans model(config);
  torch::InferenceMode guard;
  try {
    model->forward(torch::zeros({1, 3, 100, 128}));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("100x128"), std::string::npos);
  }
  EXPECT_THROW(model->forward(torch::zeros({1, 1, 64, 64})), Error);
  EXPECT_THROW(encoder_spec("pvt_huge"), Error);
}

TEST(Model, DecoderWidthIsASetting) {
  for (int emb : {128, 256}) {
    ModelConfig config;
    config.encoder = "pvtv2_b1";
    config.classes = {19};
    config.emb = emb;
    Trans4Trans model(config);
    model->eval();
    torch::InferenceMode guard;
    EXPECT_EQ(model->forward(torch::randn({1, 3, 64, 64})).logits[0].sizes(), (c10::IntArrayRef{1, 19, 64, 64}));
    EXPECT_EQ(model->heads[0]->pred->weight.size(1), emb);
  }
}

TEST(Reference, ReferenceExecutionGivesTheSameResults) {
  ModelConfig config;
  config.encoder = "pvtv2_b1";
  config.classes = {19};
  Trans4Trans model = build_model(config, (reference_dir() / "pvtv2_b1_single_e64_c19.pth").string(), torch::kCPU);
  const StateDict io = load_state_dict((reference_dir() / "pvtv2_b1_single_io_256x256.pth").string());
  torch::InferenceMode guard;
  set_reference_execution(true);
  const torch::Tensor plain = model->forward(*io.find("input")).logits[0];
  set_reference_execution(false);
  const torch::Tensor fast = model->forward(*io.find("input")).logits[0];
  EXPECT_LE((plain - *io.find("out1")).abs().max().item<double>(), 1e-4);
  EXPECT_LE((plain - fast).abs().max().item<double>(), 1e-4);
  EXPECT_TRUE(fast.is_contiguous());
}

TEST(Model, FusedInferenceNeverWritesIntoACallersTensor) {
  // A block at inference writes its residual sums into the input's memory only when the caller
  // moved the input in; a tensor the caller still holds stays as it was.
  torch::manual_seed(5);
  Block block(64, 1, 512, 8, true, false, Activation::Gelu, 0.0);
  block->eval();
  torch::InferenceMode guard;
  const torch::Tensor x = torch::randn({1, 16 * 16, 64});
  const torch::Tensor before = x.clone();
  const torch::Tensor y = block->forward(x, 16, 16);
  EXPECT_TRUE(torch::equal(x, before));
  torch::Tensor moved = x.clone();
  const void* memory = moved.data_ptr();
  const torch::Tensor z = block->forward(std::move(moved), 16, 16);
  EXPECT_LE((y - z).abs().max().item<double>(), 1e-6);
  if (kernels::onednn_linear_enabled()) EXPECT_EQ(z.data_ptr(), memory) << "the moved-in memory was not reused";
  // the fused path equals the plain one
  block->train();
  const torch::Tensor plain = [&] {
    torch::NoGradGuard ng;
    return block->forward(x, 16, 16);
  }();
  EXPECT_LE((plain - y).abs().max().item<double>(), 1e-5);
}

TEST(Model, PatchConvolutionsAsProductsFollowInPlaceWeightUpdates) {
  // pvt_tiny's patch embeddings and spatial reductions run as products over gathered patches with a
  // cached permuted weight; it must equal the plain convolutions, also on a size that the
  // reduction does not divide (the conv drops the rest), and follow weights changed in place.
  Trans4Trans model = eval_pvt_tiny({5}, 3);
  torch::InferenceMode guard;
  auto compare = [&](const torch::Tensor& input) {
    set_reference_execution(true);
    const torch::Tensor plain = model->forward(input).logits[0];
    set_reference_execution(false);
    const torch::Tensor fast = model->forward(input).logits[0];
    return (plain - fast).abs().max().item<double>();
  };
  const torch::Tensor image = torch::randn({1, 3, 96, 160});
  EXPECT_LE(compare(image), 1e-4);
  for (auto& p : model->named_parameters())
    if (p.key().find("patch_embed") != std::string::npos || p.key().find(".sr.") != std::string::npos) p.value().mul_(-1.5);
  EXPECT_LE(compare(image), 1e-4) << "a stale cached weight";
  // two 224x224 images: stage 1 has 6272 rows x 512 hidden, so its MLPs run in tiles of rows (the last partial)
  EXPECT_LE(compare(torch::randn({2, 3, 224, 224})), 1e-4);
}

TEST(Model, PositionEmbeddingsResizedOncePerSizeFollowSizeAndParameter) {
  // pvt v1 adds position embeddings made for 224x224, resized to each stage's grid; at inference the
  // resized ones are kept per size: they must follow a change of size (and back) and of the parameter
  Trans4Trans model = eval_pvt_tiny({5}, 4);
  torch::InferenceMode guard;
  auto run = [&](const torch::Tensor& input, bool reference) {
    set_reference_execution(reference);
    torch::Tensor out = model->forward(input).logits[0];
    set_reference_execution(false);
    return out;
  };
  const torch::Tensor a = torch::randn({1, 3, 96, 160}), b = torch::randn({1, 3, 128, 128});
  for (const torch::Tensor* image : {&a, &b, &a})
    EXPECT_LE((run(*image, true) - run(*image, false)).abs().max().item<double>(), 1e-4) << image->sizes();
  const torch::Tensor before = run(a, false);
  for (auto& pe : model->encoder->pos_embed) pe.mul_(-3.0);
  const torch::Tensor after = run(a, false);
  EXPECT_GT((after - before).abs().max().item<double>(), 1e-3) << "the embeddings should matter";
  EXPECT_LE((run(a, true) - after).abs().max().item<double>(), 1e-4) << "a stale resized embedding";
}

TEST(Model, HeadsSideBySideEqualHeadsOneAfterTheOther) {
  // with two intra-op threads the two heads are decoded on one thread each (decode_all)
  Trans4Trans model = eval_pvt_tiny({12, 13}, 4);
  torch::InferenceMode guard;
  const torch::Tensor image = torch::randn({1, 3, 64, 96});
  const int threads = at::get_num_threads();
  at::set_num_threads(2);
  const ModelOutput side_by_side = model->forward(image, /*return_features=*/true);
  at::set_num_threads(threads);
  for (size_t k = 0; k < 2; ++k) {
    const torch::Tensor alone = model->decode(k, side_by_side.features, 64, 96);
    EXPECT_LE((alone - side_by_side.logits[k]).abs().max().item<double>(), 1e-5) << "head " << k + 1;
    EXPECT_EQ(side_by_side.logits[k].size(1), model->config.classes[k]);
  }
}
