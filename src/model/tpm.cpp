// The Transformer Parsing Module decoder and the whole Trans4Trans model.
#include <ATen/Parallel.h>
#include <ATen/ThreadLocalState.h>
#include <omp.h>
#include <torch/torch.h>

#include <exception>
#include <mutex>

#include "t4t/core/error.h"
#include "t4t/kernels/linear.h"
#include "t4t/kernels/resize.h"
#include "t4t/model/trans4trans.h"

namespace t4t {

namespace F = torch::nn::functional;

TokenProjectionImpl::TokenProjectionImpl(int64_t in, int64_t out) {
  proj = register_module("proj", torch::nn::Linear(in, out));
  norm = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({out}).eps(1e-5)));
}

torch::Tensor TokenProjectionImpl::forward(const torch::Tensor& tokens) {
  if (fused_inference(*this)) return apply_norm(norm, inference_linear(proj, tokens));
  return norm(proj(tokens));
}

TpmStageImpl::TpmStageImpl(int64_t in, int64_t emb, int64_t sr_ratio, bool depthwise) {
  proj = register_module("proj", TokenProjection(in, emb));
  norm1 = register_module("norm1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({emb}).eps(1e-6)));
  // the decoder's attention has no bias on q and kv (proj keeps its bias)
  attn = register_module("attn", Attention(emb, /*heads=*/2, sr_ratio, /*qkv_bias=*/false));
  norm2 = register_module("norm2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({emb}).eps(1e-6)));
  mlp = register_module("mlp", Mlp(emb, 2 * emb, depthwise, Activation::Hardswish));
}

torch::Tensor TpmStageImpl::forward(const torch::Tensor& feature) {
  const int64_t H = feature.size(2), W = feature.size(3);
  torch::Tensor x = proj(grid_to_tokens(feature));
  if (fused_inference(*this)) {
    x = attn->forward_residual(apply_norm(norm1, x), x, H, W, /*reuse=*/true);  // x is the projection's output: ours
    x = mlp->forward_norm_residual(norm2, std::move(x), H, W);
  } else {
    x = x + attn(norm1(x), H, W);
    x = x + mlp(norm2(x), H, W);
  }
  return tokens_to_grid(x, H, W);
}

TpmDecoderImpl::TpmDecoderImpl(const std::array<int, 4>& in_dims, int64_t emb, int64_t num_classes, bool depthwise) {
  const int64_t sr[4] = {4, 4, 4, 1};
  for (int k = 0; k < 4; ++k)
    head.push_back(register_module("head" + std::to_string(k + 1), TpmStage(in_dims[k], emb, sr[k], depthwise)));
  pred = register_module("pred", torch::nn::Conv2d(torch::nn::Conv2dOptions(emb, num_classes, 1)));
}

namespace {
torch::Tensor upsample_to(const torch::Tensor& x, int64_t H, int64_t W) {
  if (x.size(2) == H && x.size(3) == W) return x;
  if (!reference_execution()) return kernels::resize_bilinear(x, H, W, /*align_corners=*/true);
  return F::interpolate(x, F::InterpolateFuncOptions()
                               .size(std::vector<int64_t>{H, W})
                               .mode(torch::kBilinear)
                               .align_corners(true));
}
}  // namespace

torch::Tensor TpmDecoderImpl::forward(const std::vector<torch::Tensor>& c) {
  const int64_t H = c[0].size(2), W = c[0].size(3);
  if (fused_inference(*this)) {
    // pred (a 1x1 conv: the same linear map at every pixel) commutes with bilinear upsampling, whose
    // weights sum to 1: pred(up(a) + up(b) + up(c) + d) = up(P a) + up(P b) + up(P c) + P d + bias.
    // Projecting first upsamples and adds `classes` channels instead of E (12 instead of 64).
    const torch::Tensor P = pred->weight.flatten(1);  // [classes, E]
    auto project = [&](int k, const torch::Tensor& bias) {
      const torch::Tensor grid = head[k](c[k]);
      return tokens_to_grid(kernels::linear(grid_to_tokens(grid), P, bias), grid.size(2), grid.size(3));
    };
    // the projections are channels-last views; at classes channels a copy to NCHW is cheap and
    // lets the resizing and the sums run on plain contiguous planes
    torch::Tensor out = project(0, pred->bias).contiguous();
    if (out.scalar_type() == torch::kBFloat16 && !reference_execution()) {
      // reduced precision: the class maps are resized into float32 and summed there (the logits'
      // type: one rounding less per map, and no rounding loop in the resizing)
      out = out.to(torch::kFloat);
      for (int k = 3; k >= 1; --k)
        out.add_(kernels::resize_bilinear_float(project(k, torch::Tensor()).contiguous(), H, W, /*align_corners=*/true));
      return out;
    }
    for (int k = 3; k >= 1; --k) out.add_(upsample_to(project(k, torch::Tensor()).contiguous(), H, W));
    return out;
  }
  torch::Tensor out = upsample_to(head[3](c[3]), H, W);
  out = out + upsample_to(head[2](c[2]), H, W);
  out = out + upsample_to(head[1](c[1]), H, W);
  out = out + head[0](c[0]);
  return pred(out).contiguous();  // small (classes x H/4 x W/4): the final upsampling then writes NCHW
}

std::string ModelConfig::describe() const {
  std::string s = encoder + ", E=" + std::to_string(emb) + ", heads ";
  for (size_t k = 0; k < classes.size(); ++k) s += (k ? "," : "") + std::to_string(classes[k]);
  return s;
}

Trans4TransImpl::Trans4TransImpl(const ModelConfig& config_) : config(config_) {
  const EncoderSpec& spec = encoder_spec(config.encoder);
  check(!config.classes.empty(), "a model needs at least one head (--classes, e.g. 12,13)");
  for (int c : config.classes)
    check(c > 0 && c <= 1024, "number of classes per head must be in 1..1024, got " + std::to_string(c));
  check(config.emb > 0 && config.emb % 2 == 0 && config.emb <= 4096,
        "decoder embedding width must be a positive even number (64, 128, 256, 512), got " + std::to_string(config.emb));
  encoder = register_module("encoder", PvtEncoder(spec, config.drop_path));
  for (size_t k = 0; k < config.classes.size(); ++k)
    heads.push_back(register_module(head_name(k), TpmDecoder(spec.dims, config.emb, config.classes[k], spec.version == 2)));
}

std::string Trans4TransImpl::head_name(size_t k) const {
  return config.classes.size() == 1 ? "fpt_head" : "fpt_head_" + std::to_string(k + 1);
}

torch::Tensor Trans4TransImpl::decode(size_t k, const std::vector<torch::Tensor>& features, int64_t H, int64_t W) {
  // (in reduced precision the fused decoder's logits are float32 already)
  return upsample_to(heads.at(k)->forward(features), H, W);
}

std::vector<torch::Tensor> Trans4TransImpl::decode_all(const std::vector<torch::Tensor>& features, int64_t H,
                                                       int64_t W) {
  const auto n = static_cast<int64_t>(heads.size());
  std::vector<torch::Tensor> logits(heads.size());
  const int threads = at::get_num_threads();
  if (n < 2 || threads < 2 || threads > n || !fused_inference(*this) || !features[0].device().is_cpu() ||
      at::in_parallel_region()) {
    for (size_t k = 0; k < heads.size(); ++k) logits[k] = decode(k, features, H, W);
    return logits;
  }
  // One head per thread of the same OpenMP team the encoder used (a second team would spin against
  // it); inside the region ATen's and oneDNN's loops run on the calling thread alone.
  const at::ThreadLocalState state;  // grad / inference mode are thread-local
  std::exception_ptr error;
  std::mutex error_mutex;
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
  for (int64_t k = 0; k < n; ++k) {
    try {
      // this task's own thread count: oneDNN sizes (and we key) its primitives by it, and one built
      // for the whole team would leave the other threads' share of the product undone
      omp_set_num_threads(1);
      at::ThreadLocalStateGuard guard(state);
      logits[static_cast<size_t>(k)] = decode(static_cast<size_t>(k), features, H, W);
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
  return logits;
}

ModelOutput Trans4TransImpl::forward(const torch::Tensor& image, bool return_features) {
  if (image.dim() != 4 || image.size(1) != 3)
    throw Error("model input must be [batch, 3, height, width], got " + c10::str(image.sizes()));
  check_input_size(image.size(2), image.size(3));
  ModelOutput out;
  std::vector<torch::Tensor> features = encoder->forward(image);
  out.logits = decode_all(features, image.size(2), image.size(3));
  if (return_features) out.features = std::move(features);
  return out;
}

std::vector<torch::Tensor> Trans4TransImpl::encoder_parameters() const { return encoder->parameters(); }

std::vector<torch::Tensor> Trans4TransImpl::decoder_parameters() const {
  std::vector<torch::Tensor> out;
  for (const auto& h : heads)
    for (const auto& p : h->parameters()) out.push_back(p);
  return out;
}

void initialize_weights(Trans4Trans& model, uint64_t seed) {
  torch::manual_seed(seed);
  torch::NoGradGuard no_grad;
  const bool v2 = encoder_spec(model->config.encoder).version == 2;
  auto trunc_normal = [](torch::Tensor& t, double std) {
    // truncated at +-2 std like timm's trunc_normal_(std=.02) (bounds a=-2, b=2 in absolute units are wider)
    t.normal_(0.0, std).clamp_(-2.0 * std, 2.0 * std);
  };
  for (auto& m : model->modules(/*include_self=*/true)) {
    if (auto* lin = m->as<torch::nn::LinearImpl>()) {
      trunc_normal(lin->weight, 0.02);
      if (lin->bias.defined()) lin->bias.zero_();
    } else if (auto* ln = m->as<torch::nn::LayerNormImpl>()) {
      ln->weight.fill_(1.0);
      ln->bias.zero_();
    } else if (auto* conv = m->as<torch::nn::Conv2dImpl>()) {
      if (v2) {
        const auto& o = conv->options;
        const int64_t fan_out = o.kernel_size()->at(0) * o.kernel_size()->at(1) * o.out_channels() / o.groups();
        conv->weight.normal_(0.0, std::sqrt(2.0 / fan_out));
        if (conv->bias.defined()) conv->bias.zero_();
      } else {
        conv->reset_parameters();  // the framework default (seeded above)
      }
    }
  }
  for (auto& p : model->encoder->pos_embed) trunc_normal(p, 0.02);
}

}  // namespace t4t
