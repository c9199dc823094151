#include "t4t/core/paths.h"

#include <cstdlib>

namespace t4t {

std::filesystem::path source_dir() {
  if (const char* e = std::getenv("T4T_SOURCE_DIR")) return e;
#ifdef T4T_SOURCE_DIR
  if (std::filesystem::exists(T4T_SOURCE_DIR)) return T4T_SOURCE_DIR;
#endif
  return std::filesystem::current_path();
}

std::filesystem::path shared_dir() {
  if (const char* e = std::getenv("T4T_SHARED_DIR")) return e;
  return source_dir() / ".." / "shared";
}

}  // namespace t4t
