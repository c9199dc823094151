// libFuzzer target: training configs (src/core/config.cpp). One input is up to three YAML files and
// a list of KEY=VALUE overrides: a.yaml, b.yaml, sub/c.yaml (so `_BASE_: b.yaml`, `_BASE_: [b.yaml,
// sub/c.yaml]`, `_BASE_: ../a.yaml` and cycles can be written), then override lines. load_config
// must end in a Config or a t4t::Error; a Config must write out (config_to_yaml) as YAML that reads
// back to the same text.
#include <sstream>

#include "fuzz_util.h"
#include "t4t/core/config.h"
#include "t4t/core/error.h"

using namespace t4t;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto parts = fuzz::split_parts(std::string(reinterpret_cast<const char*>(data), size), 4);
  const auto dir = fuzz::fresh_dir();
  const char* names[] = {"a.yaml", "b.yaml", "sub/c.yaml"};
  for (size_t i = 0; i < parts.size() && i < 3; ++i) fuzz::put(dir / names[i], parts[i]);
  std::vector<std::string> overrides;
  if (parts.size() == 4) {
    std::istringstream in(parts[3]);
    for (std::string line; std::getline(in, line);) overrides.push_back(line);
  }
  Config c;
  try {
    c = load_config(dir / "a.yaml", overrides);
  } catch (const Error&) {
    return 0;
  }
  try {
    (void)model_architecture(c);
  } catch (const Error&) {
  }
  (void)is_dual_head(c);
  (void)uses_scale_crop(c);
  (void)decoder_learning_rate(c);
  const std::string yaml = config_to_yaml(c);
  Config back;
  try {
    apply_config_text(back, yaml, "written");
  } catch (const Error& e) {
    fuzz::bug(std::string("config_to_yaml wrote what cannot be read back: ") + e.what() + "\n" + yaml);
  }
  if (config_to_yaml(back) != yaml) fuzz::bug("config_to_yaml does not read back the same:\n" + yaml);
  return 0;
}
