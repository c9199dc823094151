// libFuzzer target: the checkpoint reader (zip container, pickle VM, tensor rebuilding) on any bytes.
// Every input must end in a value or a t4t::Error; a crash, an abort, a sanitizer report or an
// escaping exception of another type is a bug. Build and run: make fuzz FUZZ_SECONDS=300
#include <cstddef>
#include <cstdint>
#include <string>

#include "t4t/checkpoint/checkpoint.h"
#include "t4t/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    auto root = t4t::read_torch_bytes(bytes, "fuzz-input");
    try {
      t4t::state_dict_from(root, "fuzz-input");
    } catch (const t4t::Error&) {
    }
  } catch (const t4t::Error&) {
  }
  return 0;
}
