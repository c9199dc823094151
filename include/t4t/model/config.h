#pragma once
// Model configuration and the encoder zoo, without torch: the CLI, the complexity counter and
// the config files use these.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace t4t {

// ------------------------------------------------------------------------------------------------
// Configuration

struct EncoderSpec {
  std::string name;
  int version = 1;  // 1: PVT v1 (position embeddings), 2: PVT v2 (overlapping patches, dwconv)
  std::array<int, 4> depths{};
  std::array<int, 4> mlp_ratios{};
  std::array<int, 4> dims{64, 128, 320, 512};
  std::array<int, 4> heads{1, 2, 5, 8};
  std::array<int, 4> sr_ratios{8, 4, 2, 1};
};

// pvt_tiny, pvt_small, pvt_medium, pvt_large, pvtv2_b1, pvtv2_b2, pvtv2_b3.
// Throws t4t::Error listing the known names for anything else.
const EncoderSpec& encoder_spec(const std::string& name);
std::vector<std::string> encoder_names();

struct ModelConfig {
  std::string encoder = "pvt_tiny";
  std::vector<int> classes = {12, 13};  // one decoder head per entry
  int emb = 64;                         // decoder embedding width E
  double drop_path = 0.1;               // training only: encoder stochastic depth, linear over blocks
  std::string describe() const;         // "pvt_tiny, E=64, heads 12,13"
};

// The smallest side a model accepts.
constexpr int64_t kMinInputSide = 64;
// Throws t4t::Error unless both sides are multiples of 32 and at least kMinInputSide.
void check_input_size(int64_t height, int64_t width);

}  // namespace t4t
