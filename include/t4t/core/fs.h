#pragma once
// File helpers: every file the project writes goes to a temporary name first and is renamed into
// place, so a crash or Ctrl-C never leaves a half-written result.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace t4t {

namespace fs = std::filesystem;

// Calls write(tmp_path) with a temporary path beside `path`, fsyncs it, renames it to `path` and
// fsyncs the folder, so that after a crash or a power loss `path` holds the old or the whole new file.
// If write throws, the temporary file is removed and the old `path` stays untouched.
void write_atomically(const fs::path& path, const std::function<void(const fs::path& tmp)>& write);

// fsync of a file's data (by its path) and of a folder's entries; throw t4t::Error naming them.
// For files written in place (an appended log): sync at the points a power loss must not lose.
void sync_file(const fs::path& path);
void sync_directory(const fs::path& dir);
// Writes bytes/text atomically.
void write_file_atomically(const fs::path& path, const std::string& bytes);

// Reads a whole file; throws t4t::Error naming the file when it cannot be read.
std::string read_file(const fs::path& path);

// Creates a directory (and parents); throws t4t::Error naming it on failure.
void ensure_directory(const fs::path& dir);

// Files of a folder with one of the given extensions (lower-case, with dot), sorted by name.
std::vector<fs::path> list_files(const fs::path& dir, const std::vector<std::string>& extensions);

}  // namespace t4t
