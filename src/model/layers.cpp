// Attention, MLP, transformer block and patch embedding: the pieces shared by encoder and decoder.
#include <torch/torch.h>

#include <atomic>

#include "t4t/kernels/attention.h"
#include "t4t/kernels/linear.h"
#include "t4t/kernels/tensor_cache.h"
#include "t4t/model/int8.h"
#include "t4t/model/trans4trans.h"

namespace t4t {

namespace F = torch::nn::functional;

namespace {
std::atomic<bool> g_reference_execution{false};
}  // namespace

void set_reference_execution(bool on) { g_reference_execution = on; }
bool reference_execution() { return g_reference_execution; }

bool fused_inference(const torch::nn::Module& module) { return !module.is_training() && !reference_execution(); }

torch::Tensor apply_norm(torch::nn::LayerNorm& norm, const torch::Tensor& x) {
  if (!fused_inference(*norm) || !norm->options.elementwise_affine() || norm->options.normalized_shape().size() != 1)
    return norm(x);
  return kernels::layer_norm(x.is_contiguous() ? x : x.contiguous(), norm->weight, norm->bias, norm->options.eps());
}

using kernels::Epilogue;
namespace {
torch::Tensor bias_of(const torch::nn::Linear& l) { return l->options.bias() ? l->bias : torch::Tensor(); }
}  // namespace

torch::Tensor inference_linear(const torch::nn::Linear& l, const torch::Tensor& x, Epilogue e) {
  if (const auto p = int8_product_for(l->weight)) return kernels::linear_int8(x, p->weight, p->input_scale, bias_of(l), e);
  observe_product_input(l->weight, x);
  return kernels::linear(x, l->weight, bias_of(l), e);
}

torch::Tensor inference_linear_residual(const torch::nn::Linear& l, const torch::Tensor& x, const torch::Tensor& residual,
                                        bool reuse) {
  if (const auto p = int8_product_for(l->weight))
    return kernels::linear_int8(x, p->weight, p->input_scale, bias_of(l), Epilogue::None, residual, reuse);
  observe_product_input(l->weight, x);
  return kernels::linear_residual(x, l->weight, bias_of(l), residual, reuse);
}

torch::Tensor tokens_to_grid(const torch::Tensor& tokens, int64_t H, int64_t W) {
  if (reference_execution()) return tokens.transpose(1, 2).reshape({tokens.size(0), tokens.size(2), H, W});
  const torch::Tensor t = tokens.is_contiguous() ? tokens : tokens.contiguous();
  return t.view({t.size(0), H, W, t.size(2)}).permute({0, 3, 1, 2});
}

torch::Tensor grid_to_tokens(const torch::Tensor& grid) {
  if (reference_execution()) return grid.flatten(2).transpose(1, 2);
  return grid.permute({0, 2, 3, 1}).reshape({grid.size(0), grid.size(2) * grid.size(3), grid.size(1)});
}

bool is_patch_conv(const torch::nn::Conv2dImpl& conv) {
  const auto& o = conv.options;
  const auto* padding = c10::get_if<torch::ExpandingArray<2>>(&o.padding());
  return *o.kernel_size() == *o.stride() && padding != nullptr && (**padding)[0] == 0 && (**padding)[1] == 0 &&
         (*o.dilation())[0] == 1 && (*o.dilation())[1] == 1 && o.groups() == 1;
}

torch::Tensor channels_last_patch_matrix(const torch::Tensor& w) {
  return w.permute({0, 2, 3, 1}).contiguous().view({w.size(0), -1});
}

namespace {

// channels_last_patch_matrix(w): the order of patches gathered from channels-last tokens, whose runs
// of C values are contiguous. Cached per weight (and its version:
// in-place updates count), since permuting a large weight costs more than its product; entries
// only the cache still refers to (a destroyed model's) are dropped.
torch::Tensor channels_last_patch_weight(const torch::Tensor& w) {
  static kernels::DerivedTensorCache cache(256);
  return cache.get(w, [](const torch::Tensor& source) { return channels_last_patch_matrix(source); });
}

// conv(x) with the weight in channels-last memory, made once per weight (and version): for
// channels-last x ATen otherwise copies a plain weight to that layout on every call (0.5-1 ms a
// frame for patch_embed4's at 512x512), and for an NCHW image the channels-last weight makes the
// output channels-last tokens (no copy after it). Padding modes other than zeros and string
// paddings take conv(x) itself.
torch::Tensor conv_channels_last(torch::nn::Conv2d& conv, const torch::Tensor& x) {
  const auto& o = conv->options;
  const auto* padding = c10::get_if<torch::ExpandingArray<2>>(&o.padding());
  if (x.dim() != 4 || padding == nullptr || !c10::get_if<torch::enumtype::kZeros>(&o.padding_mode()))
    return conv->forward(x);
  static kernels::DerivedTensorCache cache(256);
  const torch::Tensor weight = cache.get(conv->weight, [](const torch::Tensor& source) {
    return source.contiguous(at::MemoryFormat::ChannelsLast);
  });
  // an NCHW input (the image) is made channels-last first: given NCHW, the float32 convolution ran
  // at half the speed (patch_embed1 at 256x256, two threads: 466 us against 208 + 36 for the copy)
  const torch::Tensor input = x.is_contiguous() && x.size(1) > 1 ? x.contiguous(at::MemoryFormat::ChannelsLast) : x;
  return torch::conv2d(input, weight, o.bias() ? conv->bias : torch::Tensor(), *o.stride(), **padding, *o.dilation(),
                       o.groups());
}

// A depthwise 3x3 convolution with zero padding 1, stride 1 and no dilation (kernels::depthwise_conv3x3's)
bool is_depthwise_3x3(const torch::nn::Conv2d& conv) {
  const auto& o = conv->options;
  const auto* padding = c10::get_if<torch::ExpandingArray<2>>(&o.padding());
  const auto one = [](const torch::ExpandingArray<2>& a) { return a->at(0) == 1 && a->at(1) == 1; };
  return padding && one(*padding) && c10::get_if<torch::enumtype::kZeros>(&o.padding_mode()) &&
         o.kernel_size()->at(0) == 3 && o.kernel_size()->at(1) == 3 && one(o.stride()) && one(o.dilation()) &&
         o.groups() == o.in_channels() && o.out_channels() == o.in_channels();
}

// Such a conv is one matrix product over its non-overlapping patches: no im2col, no weight reorder
// per call, and the result comes out as tokens. Patches are gathered in the order the memory has:
// (kh, kw, C) from channels-last grids (tokens), the weight's own (C, kh, kw) from NCHW (an image).
// grid: [B, C, H, W]; returns [B, Ho * Wo, Cout].
torch::Tensor patch_conv_tokens(const torch::nn::Conv2d& conv, const torch::Tensor& grid, int64_t& Ho, int64_t& Wo) {
  const int64_t kh = (*conv->options.kernel_size())[0], kw = (*conv->options.kernel_size())[1];
  const int64_t B = grid.size(0), C = grid.size(1), Cout = conv->weight.size(0);
  Ho = grid.size(2) / kh;
  Wo = grid.size(3) / kw;
  const torch::Tensor g = grid.narrow(2, 0, Ho * kh).narrow(3, 0, Wo * kw);  // as the conv: the rest is dropped
  const torch::Tensor bias = conv->options.bias() ? conv->bias : torch::Tensor();
  const bool channels_last = C > 1 && grid.stride(1) == 1;
  // a square kernel over a float32 or bfloat16 grid: t4t's gathers (runs of kw * C values from
  // channels-last tokens, of kw values from an NCHW image), else ATen's reshape
  const bool gather = kh == kw && (grid.scalar_type() == torch::kFloat || grid.scalar_type() == torch::kBFloat16);
  if (channels_last) {
    const torch::Tensor patches =
        gather ? kernels::gather_patches(grid.permute({0, 2, 3, 1}), kh, kh, 0)
               : g.reshape({B, C, Ho, kh, Wo, kw}).permute({0, 2, 4, 3, 5, 1}).reshape({B, Ho * Wo, kh * kw * C});
    if (const auto p = int8_product_for(conv->weight))
      return kernels::linear_int8(patches, p->weight, p->input_scale, bias);
    observe_product_input(conv->weight, patches);
    return kernels::linear(patches, channels_last_patch_weight(conv->weight), bias);
  }
  const torch::Tensor patches =
      gather ? kernels::gather_patches_nchw(grid, kh)
             : g.reshape({B, C, Ho, kh, Wo, kw}).permute({0, 2, 4, 1, 3, 5}).reshape({B, Ho * Wo, C * kh * kw});
  return kernels::linear(patches, conv->weight.reshape({Cout, -1}), bias);
}
}  // namespace

AttentionImpl::AttentionImpl(int64_t dim, int64_t heads_, int64_t sr_ratio_, bool qkv_bias)
    : heads(heads_), sr_ratio(sr_ratio_), scale(std::pow(static_cast<double>(dim / heads_), -0.5)) {
  q = register_module("q", torch::nn::Linear(torch::nn::LinearOptions(dim, dim).bias(qkv_bias)));
  kv = register_module("kv", torch::nn::Linear(torch::nn::LinearOptions(dim, 2 * dim).bias(qkv_bias)));
  proj = register_module("proj", torch::nn::Linear(dim, dim));
  if (sr_ratio > 1) {
    sr = register_module("sr", torch::nn::Conv2d(torch::nn::Conv2dOptions(dim, dim, sr_ratio).stride(sr_ratio)));
    norm = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim}).eps(1e-5)));
  }
}

torch::Tensor AttentionImpl::forward(const torch::Tensor& x, int64_t H, int64_t W) {
  if (fused_inference(*this)) return forward_residual(x, torch::Tensor(), H, W, false);
  const torch::Tensor queries = q(x);  // [B, N, C], heads interleaved in C
  torch::Tensor keys_values;           // [B, M, 2C]
  if (sr_ratio > 1) {
    torch::Tensor reduced = grid_to_tokens(sr(tokens_to_grid(x, H, W)));
    keys_values = kv(norm(reduced));
  } else {
    keys_values = kv(x);
  }
  return proj(reference_execution() ? kernels::attention_reference(queries, keys_values, heads, scale)
                                     : kernels::attention(queries, keys_values, heads, scale));
}

torch::Tensor AttentionImpl::forward_residual(const torch::Tensor& x, const torch::Tensor& residual, int64_t H,
                                              int64_t W, bool reuse) {
  if (!fused_inference(*this)) return residual + forward(x, H, W);
  const torch::Tensor queries = inference_linear(q, x);
  torch::Tensor reduced;
  if (sr_ratio > 1) {
    int64_t h = 0, w = 0;
    const torch::Tensor grid = tokens_to_grid(x, H, W);
    reduced = apply_norm(norm, is_patch_conv(*sr) ? patch_conv_tokens(sr, grid, h, w) : grid_to_tokens(sr(grid)));
  }
  const torch::Tensor keys_values = inference_linear(kv, sr_ratio > 1 ? reduced : x);
  // in the int8 mode (its products registered) the attention's products run in int8 too
  const torch::Tensor heads_out = int8_product_for(q->weight)
                                      ? kernels::attention_int8(queries, keys_values, heads, scale)
                                      : kernels::attention(queries, keys_values, heads, scale);
  if (!residual.defined()) return inference_linear(proj, heads_out);
  return inference_linear_residual(proj, heads_out, residual, reuse);
}

MlpImpl::MlpImpl(int64_t dim, int64_t hidden, bool depthwise, Activation act_) : act(act_) {
  fc1 = register_module("fc1", torch::nn::Linear(dim, hidden));
  if (depthwise) {
    // the reference wraps the conv in a DWConv module: key "dwconv.dwconv"
    auto wrapper = std::make_shared<torch::nn::Module>();
    dwconv = wrapper->register_module(
        "dwconv", torch::nn::Conv2d(torch::nn::Conv2dOptions(hidden, hidden, 3).padding(1).groups(hidden)));
    register_module("dwconv", wrapper);
  }
  fc2 = register_module("fc2", torch::nn::Linear(hidden, dim));
}

torch::Tensor MlpImpl::forward_residual(const torch::Tensor& x, const torch::Tensor& residual, int64_t H,
                                        int64_t W, bool reuse) {
  if (!fused_inference(*this)) return residual.defined() ? residual + forward(x, H, W) : forward(x, H, W);
  torch::Tensor h;
  if (dwconv) {  // v2: the activation follows the depthwise conv
    h = inference_linear(fc1, x);
    if (h.scalar_type() == torch::kBFloat16 && is_depthwise_3x3(dwconv)) {
      // reduced precision: convolution and activation in one pass, rounded once
      const torch::Tensor bias = dwconv->options.bias() ? dwconv->bias : torch::Tensor();
      const Epilogue e = act == Activation::Gelu ? Epilogue::Gelu : Epilogue::Hardswish;
      if (const auto p = int8_product_for(fc2->weight)) {
        // the int8 mode: the activations quantised for fc2 in the same pass (no bfloat16 copy of them)
        const torch::Tensor hq = kernels::depthwise_conv3x3(h.contiguous(), dwconv->weight, bias, H, W, e, p->input_scale);
        return kernels::linear_int8_quantized(hq, p->weight, p->input_scale, bias_of(fc2), h.scalar_type(),
                                              Epilogue::None, residual, reuse);
      }
      h = kernels::depthwise_conv3x3(h.contiguous(), dwconv->weight, bias, H, W, e);
    } else {
      h = grid_to_tokens(conv_channels_last(dwconv, tokens_to_grid(h, H, W)));
      h = act == Activation::Gelu ? kernels::gelu(h) : kernels::hardswish_(h);
    }
  } else {       // v1: the activation is the product's epilogue
    h = inference_linear(fc1, x, act == Activation::Gelu ? Epilogue::Gelu : Epilogue::Hardswish);
  }
  if (!residual.defined()) return inference_linear(fc2, h);
  return inference_linear_residual(fc2, h, residual, reuse);
}

torch::Tensor MlpImpl::forward_norm_residual(torch::nn::LayerNorm& norm, torch::Tensor x, int64_t H,
                                             int64_t W) {
  const int64_t C = x.size(-1), rows = x.numel() / C, hidden = fc1->weight.size(0);
  constexpr int64_t kTileHiddenFloats = int64_t{1} << 20;  // 4 MB of hidden activations per tile
  if (dwconv || !fused_inference(*this) || !x.is_contiguous() || rows * hidden <= 2 * kTileHiddenFloats)
    return forward_residual(apply_norm(norm, x), x, H, W, /*reuse=*/true);
  const int64_t tile = std::max<int64_t>(256, kTileHiddenFloats / hidden);
  const torch::Tensor flat = x.view({rows, C});
  for (int64_t r = 0; r < rows; r += tile) {
    torch::Tensor part = flat.narrow(0, r, std::min(tile, rows - r));  // contiguous rows of x
    const torch::Tensor sum = forward_residual(apply_norm(norm, part), part, H, W, /*reuse=*/true);
    if (sum.data_ptr() != part.data_ptr()) part.copy_(sum);  // a path that did not reuse part's memory
  }
  return x;
}

torch::Tensor MlpImpl::forward(const torch::Tensor& x, int64_t H, int64_t W) {
  if (fused_inference(*this)) return forward_residual(x, torch::Tensor(), H, W, false);
  torch::Tensor h = fc1(x);
  if (dwconv) {
    h = grid_to_tokens(dwconv(tokens_to_grid(h, H, W)));
  }
  h = act == Activation::Gelu ? torch::gelu(h) : torch::hardswish(h);
  return fc2(h);
}

BlockImpl::BlockImpl(int64_t dim, int64_t heads, int64_t mlp_hidden, int64_t sr_ratio, bool qkv_bias, bool depthwise,
                     Activation act, double drop_path_)
    : drop_path(drop_path_) {
  norm1 = register_module("norm1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim}).eps(1e-6)));
  attn = register_module("attn", Attention(dim, heads, sr_ratio, qkv_bias));
  norm2 = register_module("norm2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim}).eps(1e-6)));
  mlp = register_module("mlp", Mlp(dim, mlp_hidden, depthwise, act));
}

namespace {
// Stochastic depth: drops the whole residual branch per sample while training.
torch::Tensor drop_residual(const torch::Tensor& branch, double rate, bool training) {
  if (!training || rate <= 0.0) return branch;
  const double keep = 1.0 - rate;
  std::vector<int64_t> shape(branch.dim(), 1);
  shape[0] = branch.size(0);
  torch::Tensor mask = torch::empty(shape, branch.options()).bernoulli_(keep);
  return branch * mask / keep;
}
}  // namespace

torch::Tensor BlockImpl::forward(torch::Tensor x, int64_t H, int64_t W) {
  if (fused_inference(*this)) {
    // x's memory can take the sum when nothing else refers to it (the caller moved it in)
    const bool sole_owner = x.use_count() == 1 && x.storage().use_count() == 1;
    x = attn->forward_residual(apply_norm(norm1, x), x, H, W, sole_owner);
    return mlp->forward_norm_residual(norm2, std::move(x), H, W);  // x is ours now
  }
  x = x + drop_residual(attn(norm1(x), H, W), drop_path, is_training());
  x = x + drop_residual(mlp(norm2(x), H, W), drop_path, is_training());
  return x;
}

PatchEmbedImpl::PatchEmbedImpl(int64_t in, int64_t out, int64_t kernel, int64_t stride, int64_t padding) {
  proj = register_module("proj", torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, kernel).stride(stride).padding(padding)));
  norm = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({out}).eps(1e-5)));
}

namespace {
// A square convolution with one stride and zero padding on both axes, no dilation, no groups (the
// overlapping patch embeddings of PVTv2: 3x3, stride 2, padding 1), reading a channels-last grid.
bool gathers_patches(const torch::nn::Conv2dImpl& conv, const torch::Tensor& x) {
  const auto& o = conv.options;
  const auto* padding = c10::get_if<torch::ExpandingArray<2>>(&o.padding());
  return padding != nullptr && (**padding)[0] == (**padding)[1] && c10::get_if<torch::enumtype::kZeros>(&o.padding_mode()) &&
         (*o.kernel_size())[0] == (*o.kernel_size())[1] && (*o.stride())[0] == (*o.stride())[1] &&
         (*o.dilation())[0] == 1 && (*o.dilation())[1] == 1 && o.groups() == 1 && x.dim() == 4 && x.size(1) > 1 &&
         x.stride(1) == 1 && (x.scalar_type() == torch::kFloat || x.scalar_type() == torch::kBFloat16);
}
}  // namespace

torch::Tensor PatchEmbedImpl::forward(const torch::Tensor& x, int64_t& H, int64_t& W) {
  if (fused_inference(*this) && is_patch_conv(*proj)) return apply_norm(norm, patch_conv_tokens(proj, x, H, W));
  if (fused_inference(*this) && gathers_patches(*proj, x)) {
    // the overlapping patch embeddings as one product over gathered patches, like the patch
    // convolutions: the weight packed for it once (ATen's convolution reordered it on every call:
    // patch_embed4 at 256x256 ran at a fifth of the product's speed)
    const auto& o = proj->options;
    const int64_t k = (*o.kernel_size())[0], s = (*o.stride())[0];
    const int64_t pad = (**c10::get_if<torch::ExpandingArray<2>>(&o.padding()))[0];
    const torch::Tensor bias = o.bias() ? proj->bias : torch::Tensor();
    H = (x.size(2) + 2 * pad - k) / s + 1;
    W = (x.size(3) + 2 * pad - k) / s + 1;
    const torch::Tensor grid = x.permute({0, 2, 3, 1});  // [B, H, W, C], contiguous
    if (const auto p = int8_product_for(proj->weight)) {
      // the int8 mode: the grid quantised once, its patches gathered in int8 and multiplied
      const torch::Tensor patches = kernels::gather_patches(kernels::quantize_int8(grid, p->input_scale), k, s, pad);
      return apply_norm(norm, kernels::linear_int8_quantized(patches, p->weight, p->input_scale, bias, x.scalar_type()));
    }
    observe_product_input(proj->weight, x);
    return apply_norm(norm, kernels::linear(kernels::gather_patches(grid, k, s, pad),
                                            channels_last_patch_weight(proj->weight), bias));
  }
  torch::Tensor y = fused_inference(*this) ? conv_channels_last(proj, x) : proj(x);
  H = y.size(2);
  W = y.size(3);
  return apply_norm(norm, grid_to_tokens(y));
}

}  // namespace t4t
