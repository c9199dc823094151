#include "t4t/core/paths.h"

#include <cstdlib>

namespace t4t {

namespace fs = std::filesystem;

fs::path source_dir() {
  if (const char* e = std::getenv("T4T_SOURCE_DIR")) return e;
#ifdef T4T_SOURCE_DIR
  if (fs::exists(T4T_SOURCE_DIR)) return T4T_SOURCE_DIR;
#endif
  return fs::current_path();
}

fs::path shared_dir() {
  if (const char* e = std::getenv("T4T_SHARED_DIR")) return e;
  return source_dir() / ".." / "shared";
}

fs::path data_dir() {
  if (const char* e = std::getenv("T4T_DATA_DIR"); e && *e) return e;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "t4t";
    if (fs::is_directory(installed, ec)) return installed;
  }
  return source_dir();
}

fs::path demo_checkpoint() { return data_dir() / "models" / "demo" / "t4t_demo.pth"; }

fs::path web_assets_dir() { return data_dir() / "web" / "assist"; }

fs::path stanford_label_maps_dir() {
  const fs::path own = data_dir() / "data" / "stanford2d3d";
  std::error_code ec;
  if (fs::is_directory(own, ec)) return own;
  return shared_dir() / "data" / "stanford2d3d";
}

}  // namespace t4t
