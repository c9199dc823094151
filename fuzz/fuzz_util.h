// Helpers shared by the fuzz targets: a private scratch folder per process, inputs split into the
// files of a small tree, and the rule that an input ends in a value or a t4t::Error.
#pragma once
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace t4t::fuzz {

// Parts of one input are separated by this line (mutations keep it more often than a length prefix).
inline constexpr const char* kSeparator = "\n--8<--\n";

inline std::vector<std::string> split_parts(const std::string& bytes, size_t max_parts) {
  std::vector<std::string> parts;
  const std::string sep = kSeparator;
  size_t at = 0;
  while (parts.size() + 1 < max_parts) {
    const size_t next = bytes.find(sep, at);
    if (next == std::string::npos) break;
    parts.push_back(bytes.substr(at, next - at));
    at = next + sep.size();
  }
  parts.push_back(bytes.substr(at));
  return parts;
}

inline std::string join_parts(const std::vector<std::string>& parts) {
  std::string out;
  for (size_t i = 0; i < parts.size(); ++i) out += (i ? kSeparator : "") + parts[i];
  return out;
}

// A scratch folder of this process (removed and made again by fresh_dir()).
inline const std::filesystem::path& scratch_root() {
  static const std::filesystem::path root = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::filesystem::path p = std::filesystem::path(tmp && *tmp ? tmp : "/tmp") /
                              ("t4t_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(p);
    return p;
  }();
  return root;
}

inline std::filesystem::path fresh_dir(const std::string& name = "in") {
  const auto dir = scratch_root() / name;
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void put(const std::filesystem::path& path, const std::string& bytes) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// A broken promise of the code under test (not a refused input): report it and abort, so that
// libFuzzer keeps the input as a crasher.
[[noreturn]] inline void bug(const std::string& what) {
  std::fprintf(stderr, "FUZZ BUG: %s\n", what.c_str());
  std::abort();
}

}  // namespace t4t::fuzz
