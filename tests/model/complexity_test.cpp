// The paper's Table I: GFLOPs (= MACs of Conv2d and Linear) within 0.5%, MParams within 1%.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "t4t/model/complexity.h"
#include "t4t/model/trans4trans.h"

using namespace t4t;

TEST(Complexity, PublishedTableAt512) {
  struct Row {
    const char* encoder;
    std::vector<int> classes;
    double gmacs, mparams;
  };
  const Row rows[] = {{"pvt_tiny", {12}, 10.45, 12.71},       {"pvt_small", {12}, 19.92, 23.95},
                      {"pvt_medium", {12}, 34.38, 43.65},     {"pvt_tiny", {12, 13}, 11.22, 13.10},
                      {"pvt_small", {12, 13}, 20.69, 24.34},  {"pvt_medium", {12, 13}, 35.17, 44.04},
                      {"pvtv2_b1", {19}, 9.18, 13.53}};
  for (const auto& r : rows) {
    ModelConfig config;
    config.encoder = r.encoder;
    config.classes = r.classes;
    const Complexity c = count_complexity(config, 512, 512);
    EXPECT_NEAR(c.macs / 1e9, r.gmacs, r.gmacs * 0.005) << r.encoder << " " << r.classes.size();
    EXPECT_NEAR(c.params / 1e6, r.mparams, r.mparams * 0.01) << r.encoder << " " << r.classes.size();
  }
}

TEST(Complexity, FullCountAddsAttentionProducts) {
  ModelConfig config;  // pvt_tiny dual head
  const Complexity c = count_complexity(config, 512, 512);
  EXPECT_NEAR(c.full_macs() / 1e9, 17.9, 0.1);
  EXPECT_NEAR(c.attention_macs / 1e9, 6.7, 0.1);
}

TEST(Complexity, ParameterCountsEqualTheBuiltModel) {
  for (const char* name : {"pvt_tiny", "pvtv2_b2"}) {
    ModelConfig config;
    config.encoder = name;
    config.classes = {12, 13};
    config.emb = 128;
    Trans4Trans model(config);
    int64_t all = 0;
    for (const auto& p : model->parameters()) all += p.numel();
    EXPECT_EQ(count_complexity(config, 256, 320).params_full, all) << name;
  }
}
