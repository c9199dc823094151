#pragma once
// Where the project's own files are: the source tree (configs, bundled samples, shipped weights)
// and ../shared (specs, fixtures, the Stanford2D3D label maps).
#include <filesystem>
#include <string>

namespace t4t {

// T4T_SOURCE_DIR env var if set, else the source dir compiled in, else the current dir.
std::filesystem::path source_dir();
// T4T_SHARED_DIR env var if set, else <source_dir>/../shared.
std::filesystem::path shared_dir();

}  // namespace t4t
