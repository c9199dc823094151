#include "assist/sources/common.h"

#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "t4t/assist/source.h"
#include "t4t/core/error.h"
#include "t4t/core/image_io.h"

namespace t4t {

cv::Size Frame::size() const {
  if (!bgr.empty()) return bgr.size();
  if (!depth_m.empty()) return depth_m.size();
  if (masks && !masks->transparency.empty()) return masks->transparency.size();
  return {};
}

cv::Mat depth_to_metres(const cv::Mat& raw16, double units_per_metre) {
  check(raw16.type() == CV_16UC1, "depth must be a 16-bit single-channel image");
  check(units_per_metre > 0, "depth scale must be > 0 units per metre");
  cv::Mat m;
  raw16.convertTo(m, CV_32F, 1.0 / units_per_metre);  // 0 stays 0: no measurement
  return m;
}

namespace detail {

cv::Mat read_depth_metres(const std::filesystem::path& path, double units_per_metre) {
  cv::Mat raw = read_image(path, cv::IMREAD_UNCHANGED);
  if (raw.type() != CV_16UC1)
    throw Error("depth image '" + path.string() + "' is not 16-bit single-channel (got " +
                std::to_string(raw.channels()) + " channel(s) of " + std::to_string(raw.elemSize1() * 8) +
                " bits); depth must be 16-bit PNG");
  return depth_to_metres(raw, units_per_metre);
}

cv::Mat read_colour(const std::filesystem::path& path) { return read_image(path, cv::IMREAD_COLOR); }

void check_same_size(const cv::Mat& a, const std::string& a_name, const cv::Mat& b, const std::string& b_name) {
  if (a.size() == b.size()) return;
  throw Error(a_name + " is " + std::to_string(a.cols) + "x" + std::to_string(a.rows) + " but " + b_name + " is " +
              std::to_string(b.cols) + "x" + std::to_string(b.rows) + " (they must be the same size)");
}

static std::vector<std::string> read_lines(const std::filesystem::path& path) {
  std::istringstream in(read_file(path));
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

static bool blank_or_comment(const std::string& line) {
  const auto p = line.find_first_not_of(" \t");
  return p == std::string::npos || line[p] == '#';
}

std::vector<std::pair<std::string, double>> read_name_time_list(const std::filesystem::path& path) {
  std::vector<std::pair<std::string, double>> out;
  const auto lines = read_lines(path);
  for (size_t i = 0; i < lines.size(); ++i) {
    if (blank_or_comment(lines[i])) continue;
    std::istringstream ls(lines[i]);
    std::string name, seconds, extra;
    ls >> name >> seconds;
    double t = 0;
    bool ok = !name.empty() && !seconds.empty() && !(ls >> extra);
    if (ok) {
      try {
        size_t used = 0;
        t = std::stod(seconds, &used);
        ok = used == seconds.size();
      } catch (const std::exception&) {
        ok = false;
      }
    }
    if (!ok)
      throw Error(path.string() + ":" + std::to_string(i + 1) + ": expected 'NAME SECONDS' (e.g. '000001 0.05'), got '" +
                  lines[i] + "'");
    out.emplace_back(name, t);
  }
  return out;
}

std::vector<std::pair<double, std::string>> read_tum_list(const std::filesystem::path& path) {
  std::vector<std::pair<double, std::string>> out;
  const auto lines = read_lines(path);
  for (size_t i = 0; i < lines.size(); ++i) {
    if (blank_or_comment(lines[i])) continue;
    std::istringstream ls(lines[i]);
    std::string stamp, file;
    ls >> stamp >> file;
    double t = 0;
    bool ok = !stamp.empty() && !file.empty();
    if (ok) {
      try {
        size_t used = 0;
        t = std::stod(stamp, &used);
        ok = used == stamp.size();
      } catch (const std::exception&) {
        ok = false;
      }
    }
    if (!ok)
      throw Error(path.string() + ":" + std::to_string(i + 1) +
                  ": expected 'TIMESTAMP FILE' (e.g. '1305031102.175304 rgb/1305031102.175304.png'), got '" +
                  lines[i] + "'");
    out.emplace_back(t, file);
  }
  return out;
}

}  // namespace detail
}  // namespace t4t
