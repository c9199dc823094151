#include "t4t/model/complexity.h"

namespace t4t {

namespace {
struct BlockCount {
  int64_t macs = 0, attention = 0, params = 0, norm_params = 0;
};

// One transformer block on an H x W token grid: attention (q, sr, kv, proj) and MLP (fc1, dwconv, fc2).
BlockCount count_block(int64_t H, int64_t W, int64_t C, int64_t sr, int64_t hidden, bool depthwise, bool qkv_bias) {
  BlockCount b;
  const int64_t N = H * W;
  const int64_t M = sr > 1 ? (H / sr) * (W / sr) : N;
  b.macs += N * C * C;                         // q
  if (sr > 1) b.macs += M * C * C * sr * sr;   // sr conv
  b.macs += M * C * 2 * C;                     // kv
  b.macs += N * C * C;                         // proj
  b.macs += N * C * hidden;                    // fc1
  if (depthwise) b.macs += N * hidden * 9;     // dwconv 3x3
  b.macs += N * hidden * C;                    // fc2
  b.attention = 2 * N * M * C;                 // q k^T and attn v over all heads
  const int64_t bias = qkv_bias ? 1 : 0;
  b.params += C * C + bias * C;                // q
  b.params += 2 * C * C + bias * 2 * C;        // kv
  b.params += C * C + C;                       // proj
  if (sr > 1) b.params += C * C * sr * sr + C; // sr conv
  b.params += C * hidden + hidden;             // fc1
  if (depthwise) b.params += hidden * 9 + hidden;
  b.params += hidden * C + C;                  // fc2
  b.norm_params = 2 * C * 2 + (sr > 1 ? 2 * C : 0);  // norm1, norm2, attn.norm
  return b;
}
}  // namespace

Complexity count_complexity(const ModelConfig& config, int64_t height, int64_t width) {
  check_input_size(height, width);
  const EncoderSpec& spec = encoder_spec(config.encoder);
  const bool v2 = spec.version == 2;
  Complexity c;
  c.height = height;
  c.width = width;
  int64_t norm_params = 0, pos_params = 0;
  int64_t grid_h[4], grid_w[4];
  int64_t h = height, w = width, in = 3;
  for (int k = 0; k < 4; ++k) {
    LayerCount part{"encoder.stage" + std::to_string(k + 1)};
    const int64_t kernel = v2 ? (k == 0 ? 7 : 3) : (k == 0 ? 4 : 2);
    const int64_t stride = k == 0 ? 4 : 2;
    const int64_t pad = v2 ? kernel / 2 : 0;
    h = (h + 2 * pad - kernel) / stride + 1;
    w = (w + 2 * pad - kernel) / stride + 1;
    grid_h[k] = h;
    grid_w[k] = w;
    const int64_t C = spec.dims[k];
    part.macs += h * w * C * in * kernel * kernel;
    part.params += C * in * kernel * kernel + C;
    norm_params += 2 * C;  // patch_embed norm
    if (!v2) {
      const int grids[4] = {56, 28, 14, 7};
      pos_params += (int64_t(grids[k]) * grids[k] + (k == 3 ? 1 : 0)) * C;
    }
    for (int i = 0; i < spec.depths[k]; ++i) {
      const BlockCount b = count_block(h, w, C, spec.sr_ratios[k], C * spec.mlp_ratios[k], v2, true);
      part.macs += b.macs;
      part.attention_macs += b.attention;
      part.params += b.params;
      norm_params += b.norm_params;
    }
    if (v2) norm_params += 2 * C;  // stage norm
    in = C;
    c.parts.push_back(part);
  }
  const int64_t E = config.emb;
  const int64_t dec_sr[4] = {4, 4, 4, 1};
  for (size_t head = 0; head < config.classes.size(); ++head) {
    LayerCount part{config.classes.size() == 1 ? "fpt_head" : "fpt_head_" + std::to_string(head + 1)};
    for (int k = 0; k < 4; ++k) {
      const int64_t N = grid_h[k] * grid_w[k];
      part.macs += N * spec.dims[k] * E;  // proj.proj
      part.params += spec.dims[k] * E + E;
      norm_params += 2 * E;  // proj.norm
      const BlockCount b = count_block(grid_h[k], grid_w[k], E, dec_sr[k], 2 * E, v2, false);
      part.macs += b.macs;
      part.attention_macs += b.attention;
      part.params += b.params;
      norm_params += b.norm_params;
    }
    const int64_t classes = config.classes[head];
    part.macs += grid_h[0] * grid_w[0] * E * classes;  // pred 1x1 conv
    part.params += E * classes + classes;
    c.parts.push_back(part);
  }
  for (const auto& p : c.parts) {
    c.macs += p.macs;
    c.attention_macs += p.attention_macs;
    c.params += p.params;
  }
  c.params_full = c.params + norm_params + pos_params;
  return c;
}

}  // namespace t4t
