#include "t4t/core/fs.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <fstream>
#include <sstream>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "t4t/core/error.h"

namespace t4t {

namespace {
fs::path temporary_beside(const fs::path& path) {
  static std::atomic<int> counter{0};
  fs::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  return tmp;
}
}  // namespace

void sync_file(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error("cannot sync '" + path.string() + "' to disk: " + std::strerror(errno));
  int r;
  while ((r = ::fsync(fd)) != 0 && errno == EINTR) {
  }
  const int err = errno;
  ::close(fd);
  if (r != 0) throw Error("cannot sync '" + path.string() + "' to disk: " + std::strerror(err));
}

void sync_directory(const fs::path& dir) {
  const fs::path d = dir.empty() ? fs::path(".") : dir;
  const int fd = ::open(d.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw Error("cannot sync folder '" + d.string() + "' to disk: " + std::strerror(errno));
  int r;
  while ((r = ::fsync(fd)) != 0 && errno == EINTR) {
  }
  const int err = errno;
  ::close(fd);
  // some file systems cannot sync a folder (EINVAL): the rename is then as durable as they make it
  if (r != 0 && err != EINVAL) throw Error("cannot sync folder '" + d.string() + "' to disk: " + std::strerror(err));
}

void write_atomically(const fs::path& path, const std::function<void(const fs::path& tmp)>& write) {
  if (path.has_parent_path() && !fs::exists(path.parent_path())) ensure_directory(path.parent_path());
  const fs::path tmp = temporary_beside(path);
  try {
    write(tmp);
    // the data reaches the disk before the name does, and the new name before we return: after a
    // power loss `path` is the old file or the whole new one, never a file of zeros or a part
    sync_file(tmp);
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) throw Error("cannot write '" + path.string() + "': " + ec.message());
    sync_directory(path.parent_path());
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
}

void write_file_atomically(const fs::path& path, const std::string& bytes) {
  write_atomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw Error("cannot open '" + tmp.string() + "' for writing");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw Error("cannot write '" + tmp.string() + "' (disk full?)");
  });
}

std::string read_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error("file not found: '" + path.string() + "'");
  if (fs::is_directory(path, ec)) throw Error("'" + path.string() + "' is a folder, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open '" + path.string() + "' for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void ensure_directory(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw Error("cannot create folder '" + dir.string() + "': " + ec.message());
}

std::vector<fs::path> list_files(const fs::path& dir, const std::vector<std::string>& extensions) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error("folder not found: '" + dir.string() + "'");
  std::vector<fs::path> out;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (extensions.empty() || std::find(extensions.begin(), extensions.end(), ext) != extensions.end())
      out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace t4t
