#pragma once
// The Trans4Trans model family (../shared/spec/model.md): PVT v1/v2 encoders and one Transformer
// Parsing Module decoder per head. Modules are written in the PyTorch C++ frontend's style: the
// registered submodule names are the state-dict keys of the reference checkpoints.
#include <torch/nn/module.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/modules/normalization.h>
#include <torch/nn/pimpl.h>

#include <array>
#include <string>
#include <vector>

#include "t4t/kernels/linear.h"

#include "t4t/model/config.h"

namespace t4t {

// ------------------------------------------------------------------------------------------------
// Token <-> grid views. Tokens [B, H*W, C] are row-major NHWC in memory, so the grid is a
// channels-last view of them, without a copy (the convolutions take channels-last input), and
// a channels-last grid flattens back to tokens without a copy too.

torch::Tensor tokens_to_grid(const torch::Tensor& tokens, int64_t H, int64_t W);  // -> [B, C, H, W]
torch::Tensor grid_to_tokens(const torch::Tensor& grid);                          // -> [B, H*W, C]

// Reference execution: the PyTorch reference's own op sequence (NCHW copies between tokens and
// grids, plain matmul + softmax attention), as eager PyTorch runs it. For side-by-side benchmarks
// (t4t bench --baseline) and tests; off by default. Process-wide.
void set_reference_execution(bool on);
bool reference_execution();

// Inference paths with fused epilogues (oneDNN matmuls with bias, activation and residual add; see
// t4t/kernels/linear.h): used by a module in eval mode unless reference execution is on. The
// results equal the plain path's up to float rounding.
bool fused_inference(const torch::nn::Module& module);

// norm(x); at fused inference through kernels::layer_norm (oneDNN), else the module itself.
torch::Tensor apply_norm(torch::nn::LayerNorm& norm, const torch::Tensor& x);
// A Linear's product for inference (fused_inference): oneDNN's, or the int8 mode's when the weight is
// registered for it (t4t/model/int8.h); with `residual`, residual + product (in residual's memory
// when `reuse`).
torch::Tensor inference_linear(const torch::nn::Linear& l, const torch::Tensor& x,
                               kernels::Epilogue epilogue = kernels::Epilogue::None);
torch::Tensor inference_linear_residual(const torch::nn::Linear& l, const torch::Tensor& x,
                                        const torch::Tensor& residual, bool reuse);
// A convolution whose kernel is its stride, without padding, dilation or groups (PVT v1's patch
// embeddings and every spatial-reduction conv): at fused inference one product over its patches.
bool is_patch_conv(const torch::nn::Conv2dImpl& conv);
// Such a conv's weight [Cout, C, kh, kw] as the matrix [Cout, kh * kw * C] its product over
// channels-last patches multiplies (made anew on each call; the layers keep theirs cached).
torch::Tensor channels_last_patch_matrix(const torch::Tensor& weight);

// ------------------------------------------------------------------------------------------------
// Building blocks

// Spatial-reduction attention, shared by encoder and decoder.
class AttentionImpl : public torch::nn::Module {
 public:
  AttentionImpl(int64_t dim, int64_t heads, int64_t sr_ratio, bool qkv_bias);
  torch::Tensor forward(const torch::Tensor& x, int64_t H, int64_t W);
  // residual + forward(x), the add fused into the output projection at inference; with `reuse`
  // the sum may be written into residual's memory (the caller owns it).
  torch::Tensor forward_residual(const torch::Tensor& x, const torch::Tensor& residual, int64_t H, int64_t W,
                                 bool reuse);
  int64_t heads, sr_ratio;
  double scale;
  torch::nn::Linear q{nullptr}, kv{nullptr}, proj{nullptr};
  torch::nn::Conv2d sr{nullptr};
  torch::nn::LayerNorm norm{nullptr};
};
TORCH_MODULE(Attention);

enum class Activation { Gelu, Hardswish };

// fc1 -> [dwconv.dwconv (v2)] -> activation -> fc2
class MlpImpl : public torch::nn::Module {
 public:
  MlpImpl(int64_t dim, int64_t hidden, bool depthwise, Activation act);
  torch::Tensor forward(const torch::Tensor& x, int64_t H, int64_t W);
  // residual + forward(x), as AttentionImpl::forward_residual.
  torch::Tensor forward_residual(const torch::Tensor& x, const torch::Tensor& residual, int64_t H, int64_t W,
                                 bool reuse);
  // x + forward(norm(x)) at inference, written into x (the caller owns it). Without the depthwise
  // conv the rows are independent, and large inputs go through in tiles of rows whose hidden
  // activations stay in cache (stage 1 at 512x512 would write and read back 32 MB).
  torch::Tensor forward_norm_residual(torch::nn::LayerNorm& norm, torch::Tensor x, int64_t H, int64_t W);
  torch::nn::Linear fc1{nullptr}, fc2{nullptr};
  torch::nn::Conv2d dwconv{nullptr};  // registered as "dwconv.dwconv"
  Activation act;
};
TORCH_MODULE(Mlp);

// x = x + attn(norm1(x)); x = x + mlp(norm2(x))
class BlockImpl : public torch::nn::Module {
 public:
  BlockImpl(int64_t dim, int64_t heads, int64_t mlp_hidden, int64_t sr_ratio, bool qkv_bias, bool depthwise,
            Activation act, double drop_path);
  torch::Tensor forward(torch::Tensor x, int64_t H, int64_t W);
  torch::nn::LayerNorm norm1{nullptr}, norm2{nullptr};
  Attention attn{nullptr};
  Mlp mlp{nullptr};
  double drop_path;
};
TORCH_MODULE(Block);

// proj (Conv2d) -> flatten to tokens -> norm
class PatchEmbedImpl : public torch::nn::Module {
 public:
  PatchEmbedImpl(int64_t in, int64_t out, int64_t kernel, int64_t stride, int64_t padding);
  // returns tokens [B, H*W, C]; H, W set to the output grid
  torch::Tensor forward(const torch::Tensor& x, int64_t& H, int64_t& W);
  torch::nn::Conv2d proj{nullptr};
  torch::nn::LayerNorm norm{nullptr};
};
TORCH_MODULE(PatchEmbed);

// ------------------------------------------------------------------------------------------------
// Encoder: four stages, c1..c4 at strides 4, 8, 16, 32

class PvtEncoderImpl : public torch::nn::Module {
 public:
  explicit PvtEncoderImpl(const EncoderSpec& spec, double drop_path = 0.1);
  std::vector<torch::Tensor> forward(const torch::Tensor& image);
  // Stage k (0-based) alone: the previous stage's output (or the image) -> ck (for per-stage timing).
  torch::Tensor forward_stage(int k, const torch::Tensor& x);
  // The v1 position embedding of stage k (0-based) for an H x W grid (resized bilinearly).
  torch::Tensor position_embedding(int stage, int64_t H, int64_t W) const;
  EncoderSpec spec;
  std::vector<PatchEmbed> patch_embed;       // patch_embed1..4
  std::vector<torch::Tensor> pos_embed;      // pos_embed1..4 (v1)
  std::vector<torch::nn::ModuleList> block;  // block1..4
  std::vector<torch::nn::LayerNorm> norm;    // norm1..4 (v2)
};
TORCH_MODULE(PvtEncoder);

// ------------------------------------------------------------------------------------------------
// Decoder: the Transformer Parsing Module

// proj.proj (Linear) -> proj.norm, as a module named "proj" with children "proj" and "norm"
class TokenProjectionImpl : public torch::nn::Module {
 public:
  TokenProjectionImpl(int64_t in, int64_t out);
  torch::Tensor forward(const torch::Tensor& tokens);
  torch::nn::Linear proj{nullptr};
  torch::nn::LayerNorm norm{nullptr};
};
TORCH_MODULE(TokenProjection);

// headK: projection to width E, then one transformer block at width E
class TpmStageImpl : public torch::nn::Module {
 public:
  TpmStageImpl(int64_t in, int64_t emb, int64_t sr_ratio, bool depthwise);
  torch::Tensor forward(const torch::Tensor& feature);  // [B, in, H, W] -> [B, E, H, W]
  TokenProjection proj{nullptr};
  torch::nn::LayerNorm norm1{nullptr}, norm2{nullptr};
  Attention attn{nullptr};
  Mlp mlp{nullptr};
};
TORCH_MODULE(TpmStage);

class TpmDecoderImpl : public torch::nn::Module {
 public:
  TpmDecoderImpl(const std::array<int, 4>& in_dims, int64_t emb, int64_t num_classes, bool depthwise);
  // logits at the c1 grid (H/4, W/4), before the final upsampling
  torch::Tensor forward(const std::vector<torch::Tensor>& features);
  std::vector<TpmStage> head;  // head1..4
  torch::nn::Conv2d pred{nullptr};
};
TORCH_MODULE(TpmDecoder);

// ------------------------------------------------------------------------------------------------
// The whole model

struct ModelOutput {
  std::vector<torch::Tensor> logits;    // one [B, classes_k, H, W] per head
  std::vector<torch::Tensor> features;  // c1..c4, when asked for
};

class Trans4TransImpl : public torch::nn::Module {
 public:
  explicit Trans4TransImpl(const ModelConfig& config);
  // image: [B, 3, H, W] normalised RGB, H and W multiples of 32
  ModelOutput forward(const torch::Tensor& image, bool return_features = false);
  // Head k's logits at the c1 grid from given features (used by per-stage timing and training).
  torch::Tensor decode(size_t head_index, const std::vector<torch::Tensor>& features, int64_t H, int64_t W);
  // Every head's logits. At CPU inference with no more intra-op threads than heads, the heads run
  // side by side, one OpenMP thread each (their many small products scale poorly across threads).
  std::vector<torch::Tensor> decode_all(const std::vector<torch::Tensor>& features, int64_t H, int64_t W);
  // Parameters of the encoder and of the decoders, for the decoders' 10x learning rate.
  std::vector<torch::Tensor> encoder_parameters() const;
  std::vector<torch::Tensor> decoder_parameters() const;
  // "fpt_head" for a single head, "fpt_head_1", "fpt_head_2", ... otherwise
  std::string head_name(size_t head_index) const;
  ModelConfig config;
  PvtEncoder encoder{nullptr};
  std::vector<TpmDecoder> heads;
};
TORCH_MODULE(Trans4Trans);

// Initialises a freshly built model as the reference does for training from scratch
// (truncated normal Linear weights, unit LayerNorms, v2 conv fan-out init, ...). Deterministic for a seed.
void initialize_weights(Trans4Trans& model, uint64_t seed);

// ImageNet normalisation constants (RGB)
constexpr std::array<float, 3> kImageMean{0.485f, 0.456f, 0.406f};
constexpr std::array<float, 3> kImageStd{0.229f, 0.224f, 0.225f};

}  // namespace t4t
