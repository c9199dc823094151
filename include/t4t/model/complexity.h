#pragma once
// Parameters and multiply-accumulates of a model at an input size, counted analytically from the
// architecture, in two conventions:
//  - the paper's (Table I): MACs of Conv2d and Linear layers only; parameters without position
//    embeddings and LayerNorms;
//  - full: plus the attention matrix products (q k^T and attn v) and all parameters.
#include <cstdint>
#include <string>
#include <vector>

#include "t4t/model/config.h"

namespace t4t {

struct LayerCount {
  std::string name;   // "encoder.stage1", "fpt_head_1", ...
  int64_t macs = 0;   // Conv2d + Linear
  int64_t attention_macs = 0;
  int64_t params = 0;  // paper convention
};

struct Complexity {
  int64_t height = 0, width = 0;
  int64_t macs = 0;            // paper convention ("GFLOPs" in the paper are these MACs)
  int64_t attention_macs = 0;  // attention products, left out by the paper
  int64_t params = 0;          // paper convention
  int64_t params_full = 0;     // every parameter
  std::vector<LayerCount> parts;
  int64_t full_macs() const { return macs + attention_macs; }
};

Complexity count_complexity(const ModelConfig& config, int64_t height, int64_t width);

}  // namespace t4t
