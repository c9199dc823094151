// PVT v1 and v2 encoders (the model zoo of encoder names lives here too).
#include <torch/torch.h>

#include "t4t/core/error.h"
#include "t4t/kernels/tensor_cache.h"
#include "t4t/model/trans4trans.h"

namespace t4t {

namespace F = torch::nn::functional;

const EncoderSpec& encoder_spec(const std::string& name) {
  static const std::vector<EncoderSpec> specs = {
      {"pvt_tiny", 1, {2, 2, 2, 2}, {8, 8, 4, 4}},   {"pvt_small", 1, {3, 4, 6, 3}, {8, 8, 4, 4}},
      {"pvt_medium", 1, {3, 4, 18, 3}, {8, 8, 4, 4}}, {"pvt_large", 1, {3, 8, 27, 3}, {8, 8, 4, 4}},
      {"pvtv2_b1", 2, {2, 2, 2, 2}, {4, 4, 4, 4}},   {"pvtv2_b2", 2, {3, 4, 6, 3}, {4, 4, 4, 4}},
      {"pvtv2_b3", 2, {3, 4, 18, 3}, {4, 4, 4, 4}},
  };
  for (const auto& s : specs)
    if (s.name == name) return s;
  std::string known;
  for (const auto& s : specs) known += (known.empty() ? "" : ", ") + s.name;
  throw Error("unknown model '" + name + "'; expected one of: " + known);
}

std::vector<std::string> encoder_names() {
  return {"pvt_tiny", "pvt_small", "pvt_medium", "pvt_large", "pvtv2_b1", "pvtv2_b2", "pvtv2_b3"};
}

void check_input_size(int64_t height, int64_t width) {
  if (height <= 0 || width <= 0 || height % 32 != 0 || width % 32 != 0)
    throw Error("input size " + std::to_string(height) + "x" + std::to_string(width) +
                " is not supported: height and width must be positive multiples of 32 (e.g. 512x512)");
  // the decoder's third block reduces its 1/16 grid by 4: smaller inputs leave nothing to attend to
  if (height < kMinInputSide || width < kMinInputSide)
    throw Error("input size " + std::to_string(height) + "x" + std::to_string(width) + " is too small: each side must be at least " +
                std::to_string(kMinInputSide) + " (the decoder reduces the 1/16 grid by 4)");
}

PvtEncoderImpl::PvtEncoderImpl(const EncoderSpec& spec_, double drop_path) : spec(spec_) {
  const bool v2 = spec.version == 2;
  // v1 position embeddings are made for a 224x224 image: grids 56, 28, 14, 7 (+1 unused token at stage 4)
  if (!v2) {
    const int grids[4] = {56, 28, 14, 7};
    for (int k = 0; k < 4; ++k) {
      const int64_t tokens = int64_t(grids[k]) * grids[k] + (k == 3 ? 1 : 0);
      pos_embed.push_back(register_parameter("pos_embed" + std::to_string(k + 1), torch::zeros({1, tokens, spec.dims[k]})));
    }
  }
  for (int k = 0; k < 4; ++k) {
    const int64_t in = k == 0 ? 3 : spec.dims[k - 1];
    PatchEmbed pe = v2 ? (k == 0 ? PatchEmbed(in, spec.dims[k], 7, 4, 3) : PatchEmbed(in, spec.dims[k], 3, 2, 1))
                       : (k == 0 ? PatchEmbed(in, spec.dims[k], 4, 4, 0) : PatchEmbed(in, spec.dims[k], 2, 2, 0));
    patch_embed.push_back(register_module("patch_embed" + std::to_string(k + 1), pe));
  }
  int total_blocks = 0;
  for (int d : spec.depths) total_blocks += d;
  int block_index = 0;
  for (int k = 0; k < 4; ++k) {
    torch::nn::ModuleList blocks;
    for (int i = 0; i < spec.depths[k]; ++i, ++block_index) {
      const double rate = total_blocks > 1 ? drop_path * block_index / (total_blocks - 1) : 0.0;
      blocks->push_back(Block(spec.dims[k], spec.heads[k], int64_t(spec.dims[k]) * spec.mlp_ratios[k], spec.sr_ratios[k],
                              /*qkv_bias=*/true, /*depthwise=*/v2, Activation::Gelu, rate));
    }
    block.push_back(register_module("block" + std::to_string(k + 1), blocks));
    if (v2)
      norm.push_back(register_module("norm" + std::to_string(k + 1),
                                     torch::nn::LayerNorm(torch::nn::LayerNormOptions({spec.dims[k]}).eps(1e-6))));
  }
}

torch::Tensor PvtEncoderImpl::position_embedding(int stage, int64_t H, int64_t W) const {
  torch::Tensor pe = pos_embed[stage];
  if (stage == 3) pe = pe.slice(1, 1);  // the unused leading token of stage 4
  const int64_t n0 = pe.size(1), C = pe.size(2);
  if (n0 == H * W) return pe;
  const int64_t side = static_cast<int64_t>(std::llround(std::sqrt(static_cast<double>(n0))));
  torch::Tensor grid = pe.reshape({1, side, side, C}).permute({0, 3, 1, 2});
  grid = F::interpolate(grid, F::InterpolateFuncOptions()
                                  .size(std::vector<int64_t>{H, W})
                                  .mode(torch::kBilinear)
                                  .align_corners(false));
  return grid.reshape({1, C, H * W}).permute({0, 2, 1});
}

torch::Tensor PvtEncoderImpl::forward_stage(int k, const torch::Tensor& x) {
  int64_t H = 0, W = 0;
  torch::Tensor tokens = patch_embed[k]->forward(x, H, W);
  if (spec.version == 1) {
    if (fused_inference(*this)) {
      // the embedding resized to this grid once per size (and per change of the parameter), not
      // every frame (pvt_tiny at 256x256: 0.35 ms of a 19 ms float32 frame), added in place to the
      // patch embedding's fresh output
      static kernels::DerivedTensorCache resized(64);
      const torch::Tensor pe = resized.get(
          pos_embed[static_cast<size_t>(k)],
          [&](const torch::Tensor&) { return position_embedding(k, H, W).contiguous(); }, torch::Tensor(),
          static_cast<double>(H) * 65536.0 + static_cast<double>(W));
      tokens.add_(pe);
    } else {
      tokens = tokens + position_embedding(k, H, W);
    }
  }
  // moved in: a block may then write its residual sums into the tokens' own memory
  for (const auto& blk : *block[k]) tokens = blk->as<BlockImpl>()->forward(std::move(tokens), H, W);
  if (spec.version == 2) tokens = apply_norm(norm[k], tokens);
  // channels-last: the next stage and the decoders read it without a copy
  return reference_execution() ? tokens.reshape({x.size(0), H, W, -1}).permute({0, 3, 1, 2}).contiguous()
                               : tokens_to_grid(tokens, H, W);
}

std::vector<torch::Tensor> PvtEncoderImpl::forward(const torch::Tensor& image) {
  check_input_size(image.size(2), image.size(3));
  std::vector<torch::Tensor> features;
  torch::Tensor x = image;
  for (int k = 0; k < 4; ++k) {
    x = forward_stage(k, x);
    features.push_back(x);
  }
  return features;
}

}  // namespace t4t
