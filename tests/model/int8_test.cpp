// The int8 mode of a model: calibration gives a scale for every product, quantising makes the
// products int8 (close to float32, not equal), unquantising gives float32 back exactly, and bad
// scale tables are errors naming the product.
#include "t4t/model/int8.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "t4t/core/error.h"
#include "t4t/kernels/attention.h"
#include "t4t/runtime/inference.h"

namespace t4t {
namespace {

Trans4Trans small_model(const std::string& encoder) {
  ModelConfig config;
  config.encoder = encoder;
  config.classes = {5, 3};
  config.emb = 32;
  return build_model(config, "", torch::kCPU);
}

TEST(ModelInt8, CalibrateQuantiseAndBack) {
  torch::manual_seed(1);
  for (const std::string encoder : {"pvtv2_b1", "pvt_tiny"}) {
    Trans4Trans model = small_model(encoder);
    const std::vector<torch::Tensor> images = {torch::randn({1, 3, 64, 96}), torch::randn({1, 3, 64, 96})};
    const torch::Tensor x = torch::randn({1, 3, 64, 96});
    torch::Tensor f32;
    {
      torch::InferenceMode guard;
      f32 = model->forward(x).logits[0].clone();
    }
    size_t seen = 0;
    const auto scales = calibrate_int8(model, images, [&](size_t) { ++seen; });
    EXPECT_EQ(seen, images.size());
    const std::vector<std::string> names = int8_product_names(model);
    ASSERT_EQ(scales.size(), names.size()) << encoder;
    EXPECT_GT(names.size(), 40u) << encoder;  // every Linear and spatial-reduction conv of encoder and heads
    for (const auto& n : names) {
      ASSERT_TRUE(scales.count(n)) << n;
      EXPECT_GT(scales.at(n), 0.0f) << n;
    }
    // a scale is the largest |input| seen / 127: the patch embedding's output normalised by a LayerNorm
    // feeds the first q, so its scale is far from 1/127 and from 0
    quantize_int8(model, scales);
    EXPECT_NE(int8_product_for(model->named_parameters()[names.front()]), nullptr);
    torch::InferenceMode guard;
    const torch::Tensor q = model->forward(x).logits[0];
    const double err = (q - f32).abs().max().item<double>(), range = f32.abs().max().item<double>();
    EXPECT_GT(err, 0.0) << encoder << ": the int8 products did not run";
    EXPECT_LT(err, 0.1 * range) << encoder;
    if (kernels::attention_kernel_available(kernels::AttentionKernel::Avx512Vnni)) {
      // the attention's products are int8 too: forcing the float32 attention kernel changes the logits
      ::setenv("T4T_ATTENTION_KERNEL", "avx512", 1);
      const torch::Tensor float_attention = model->forward(x).logits[0];
      ::unsetenv("T4T_ATTENTION_KERNEL");
      EXPECT_FALSE(torch::equal(float_attention, q)) << encoder;
      EXPECT_LT((float_attention - f32).abs().max().item<double>(), 0.1 * range) << encoder;
    }
    unquantize_int8(model);
    EXPECT_TRUE(torch::equal(model->forward(x).logits[0], f32)) << encoder;
  }
}

// A percentile below 100 lets the rarest values saturate: every scale is at most the maximum's, and
// most are smaller; a percentile outside (0, 100] is an error.
TEST(ModelInt8, PercentileCalibrationScalesBelowTheMaximum) {
  torch::manual_seed(2);
  Trans4Trans model = small_model("pvtv2_b1");
  const std::vector<torch::Tensor> images = {torch::randn({1, 3, 64, 64}), torch::randn({1, 3, 64, 64})};
  const auto full = calibrate_int8(model, images);
  const auto p99 = calibrate_int8(model, images, {}, 99.0);
  ASSERT_EQ(full.size(), p99.size());
  size_t smaller = 0;
  for (const auto& [name, s] : full) {
    EXPECT_LE(p99.at(name), s * (1 + 1e-6)) << name;
    EXPECT_GT(p99.at(name), 0.0f) << name;
    smaller += p99.at(name) < 0.99f * s;
  }
  EXPECT_GT(smaller, full.size() / 2);
  EXPECT_THROW(calibrate_int8(model, images, {}, 0.0), Error);
  EXPECT_THROW(calibrate_int8(model, images, {}, 100.5), Error);
  EXPECT_THROW(calibrate_int8(model, {}), Error);
}

// The patch embeddings of stages 2-4 are products too (their patches gathered in int8), but a table
// calibrated before they were may lack them: they then stay in floating point, and are named.
TEST(ModelInt8, PatchEmbeddingsAreProductsAnOlderTableMayLack) {
  torch::manual_seed(2);
  Trans4Trans model = small_model("pvtv2_b1");
  const torch::Tensor x = torch::randn({1, 3, 64, 96});
  const auto scales = calibrate_int8(model, {torch::randn({1, 3, 64, 96})});
  std::vector<std::string> embeddings;
  for (const auto& [name, s] : scales)
    if (name.find("patch_embed") != std::string::npos) embeddings.push_back(name);
  EXPECT_EQ(embeddings, (std::vector<std::string>{"encoder.patch_embed2.proj.weight", "encoder.patch_embed3.proj.weight",
                                                  "encoder.patch_embed4.proj.weight"}));
  const auto run = [&] {
    torch::InferenceMode guard;
    return model->forward(x).logits[0].clone();
  };
  EXPECT_TRUE(quantize_int8(model, scales).empty());
  for (const auto& n : embeddings) EXPECT_NE(int8_product_for(model->named_parameters()[n]), nullptr) << n;
  const torch::Tensor all = run();
  auto older = scales;
  for (const auto& n : embeddings) older.erase(n);
  EXPECT_EQ(quantize_int8(model, older), embeddings);
  for (const auto& n : embeddings) EXPECT_EQ(int8_product_for(model->named_parameters()[n]), nullptr) << n;
  const torch::Tensor without = run();
  EXPECT_FALSE(torch::equal(all, without)) << "the patch embeddings' products did not change in int8";
  EXPECT_LT((all - without).abs().max().item<double>(), 0.1 * all.abs().max().item<double>());
  unquantize_int8(model);
}

TEST(ModelInt8, BadScaleTablesNameTheProduct) {
  Trans4Trans model = small_model("pvtv2_b1");
  const auto scales = calibrate_int8(model, {torch::randn({1, 3, 64, 64})});
  auto missing = scales;
  missing.erase(missing.begin());
  try {
    quantize_int8(model, missing);
    FAIL() << "a missing scale was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(scales.begin()->first), std::string::npos) << e.what();
  }
  auto bad = scales;
  bad.begin()->second = -1.0f;
  EXPECT_THROW(quantize_int8(model, bad), Error);
  bad.begin()->second = std::nanf("");
  EXPECT_THROW(quantize_int8(model, bad), Error);
  auto extra = scales;
  extra["encoder.no.such.weight"] = 0.1f;
  EXPECT_THROW(quantize_int8(model, extra), Error);
  EXPECT_EQ(int8_product_for(model->named_parameters()[scales.begin()->first]), nullptr) << "a failed quantise left products";
}

TEST(ModelInt8, DtypeParsesAndFallsBackWithoutVnni) {
  EXPECT_EQ(parse_dtype("int8"), torch::kChar);
  EXPECT_EQ(dtype_name(torch::kChar), "int8");
  // the rest of the int8 mode runs in bfloat16 where the CPU has it, else float32
  EXPECT_EQ(activation_dtype(torch::kChar), cpu_has_bfloat16() ? torch::kBFloat16 : torch::kFloat32);
  setenv("T4T_NO_BF16", "1", 1);
  EXPECT_EQ(activation_dtype(torch::kChar), torch::kFloat32);
  unsetenv("T4T_NO_BF16");
  EXPECT_EQ(activation_dtype(torch::kBFloat16), torch::kBFloat16);
  EXPECT_THROW(parse_dtype("int4"), Error);
  setenv("T4T_NO_VNNI", "1", 1);
  EXPECT_FALSE(cpu_has_int8());
  EXPECT_EQ(inference_dtype("int8", torch::kCPU), torch::kFloat32);
  unsetenv("T4T_NO_VNNI");
  if (cpu_has_int8()) EXPECT_EQ(inference_dtype("int8", torch::kCPU), torch::kChar);
}

}  // namespace
}  // namespace t4t
