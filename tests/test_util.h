#pragma once
// Helpers shared by the tests: temporary folders, paths of the shared fixtures and of the build.
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <unistd.h>

#include "t4t/core/paths.h"

namespace t4t {

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("t4t_test_" + std::to_string(::getpid()) + "_" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline std::filesystem::path reference_dir() { return shared_dir() / "fixtures" / "reference"; }

// The build folder (set by ctest), for running the t4t binary in CLI tests.
inline std::filesystem::path build_dir() {
  if (const char* e = std::getenv("T4T_BUILD_DIR")) return e;
  return std::filesystem::current_path();
}

// Runs a shell command, returns its exit status; stdout+stderr go to `output`.
int run_command(const std::string& cmd, std::string* output = nullptr);

}  // namespace t4t
