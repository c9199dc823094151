// Which Trans4Trans a state dict holds, from its keys and shapes alone.
#include "t4t/checkpoint/model_config.h"

#include <array>
#include <filesystem>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>

#include <fmt/format.h>

#include "t4t/core/error.h"

namespace t4t {
namespace {

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

// The decoder heads by index: "fpt_head" alone (one head) or "fpt_head_1", "fpt_head_2", ...
std::map<int, const at::Tensor*> head_predictions(const StateDict& sd, const std::string& source) {
  std::map<int, const at::Tensor*> heads;
  for (const auto& [k, t] : sd.entries) {
    if (k == "fpt_head.pred.weight") {
      heads[1] = &t;
      continue;
    }
    if (!starts_with(k, "fpt_head_")) continue;
    const size_t dot = k.find('.');
    if (dot == std::string::npos || k.substr(dot) != ".pred.weight") continue;
    const std::string index = k.substr(9, dot - 9);
    if (index.empty() || index.find_first_not_of("0123456789") != std::string::npos || index.size() > 3)
      throw Error(fmt::format("'{}': head key '{}' has no head number (expected fpt_head_1, fpt_head_2, ...)", source, k));
    heads[std::stoi(index)] = &t;
  }
  if (heads.count(1) && sd.find("fpt_head.pred.weight") && heads.size() > 1)
    throw Error(fmt::format("'{}' has both 'fpt_head' and numbered heads 'fpt_head_N'", source));
  int expected = 1;
  for (const auto& [i, t] : heads) {
    if (i != expected) throw Error(fmt::format("'{}' has no head fpt_head_{} but has fpt_head_{}", source, expected, i));
    ++expected;
    if (t->dim() != 4 || t->size(2) != 1 || t->size(3) != 1)
      throw Error(fmt::format("'{}': head {}'s pred.weight is {}, expected a 1x1 convolution [classes, E, 1, 1]", source, i,
                              c10::str(t->sizes())));
  }
  return heads;
}

}  // namespace

ModelConfig model_config_of(const StateDict& sd, const std::string& source) {
  const at::Tensor* embed = sd.find("encoder.patch_embed1.proj.weight");
  const auto heads = head_predictions(sd, source);
  if (!embed || heads.empty())
    throw Error(fmt::format("'{}' is no Trans4Trans state dict: it has {} (expected encoder.patch_embed1.proj.weight "
                            "and fpt_head.pred.weight or fpt_head_1.pred.weight, ...)",
                            source, sd.entries.empty() ? std::string("no tensors") : "'" + sd.entries.front().first + "', ..."));
  const int version = sd.find("encoder.pos_embed1") ? 1 : 2;  // PVT v2 replaced position embeddings by depthwise convolutions
  std::array<int, 4> depths{}, dims{}, mlp_ratios{};
  for (int k = 0; k < 4; ++k) {
    const std::string stage = "encoder.block" + std::to_string(k + 1) + ".";
    std::set<int> blocks;
    for (const auto& [key, t] : sd.entries) {
      if (!starts_with(key, stage)) continue;
      const std::string rest = key.substr(stage.size());
      const size_t dot = rest.find('.');
      const std::string index = rest.substr(0, dot);
      if (!index.empty() && index.size() < 4 && index.find_first_not_of("0123456789") == std::string::npos)
        blocks.insert(std::stoi(index));
    }
    depths[k] = static_cast<int>(blocks.size());
    const at::Tensor* pe = sd.find("encoder.patch_embed" + std::to_string(k + 1) + ".proj.weight");
    dims[k] = pe && pe->dim() == 4 ? static_cast<int>(pe->size(0)) : 0;
    const at::Tensor* fc1 = sd.find(stage + "0.mlp.fc1.weight");
    mlp_ratios[k] = fc1 && fc1->dim() == 2 && fc1->size(1) > 0 ? static_cast<int>(fc1->size(0) / fc1->size(1)) : 0;
  }
  std::string encoder;
  for (const std::string& name : encoder_names()) {
    const EncoderSpec& s = encoder_spec(name);
    if (s.version == version && s.depths == depths && s.dims == dims && s.mlp_ratios == mlp_ratios) encoder = name;
  }
  if (encoder.empty())
    throw Error(fmt::format("'{}': its encoder (PVT v{}, blocks {}, widths {}, MLP ratios {}) is none of the known ones ({})", source,
                            version, fmt::join(depths, ","), fmt::join(dims, ","), fmt::join(mlp_ratios, ","),
                            fmt::join(encoder_names(), ", ")));
  ModelConfig c;
  c.encoder = encoder;
  c.classes.clear();
  for (const auto& [i, t] : heads) {
    c.classes.push_back(static_cast<int>(t->size(0)));
    if (i == 1) c.emb = static_cast<int>(t->size(1));
    else if (t->size(1) != c.emb)
      throw Error(fmt::format("'{}': head {} is {} wide, head 1 {}: one decoder width E for all heads is expected", source, i,
                              t->size(1), c.emb));
  }
  return c;
}

std::optional<std::pair<int64_t, int64_t>> input_size_beside(const std::string& checkpoint) {
  const std::filesystem::path file = std::filesystem::path(checkpoint).parent_path() / "size.txt";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) return std::nullopt;
  std::ifstream in(file);
  std::string text;
  in >> text;
  long h = 0, w = 0;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%ldx%ld%c", &h, &w, &extra) != 2 || h <= 0 || w <= 0)
    throw Error(fmt::format("'{}' holds '{}', expected the model's input size as HEIGHTxWIDTH (e.g. 256x256)", file.string(), text));
  return std::make_pair(h, w);
}

}  // namespace t4t
