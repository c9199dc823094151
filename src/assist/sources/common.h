#pragma once
// Helpers shared by the file-based sources (internal).
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

namespace t4t::detail {

// A 16-bit depth PNG as metres; throws t4t::Error naming the file when it is missing, corrupt or
// not 16-bit single-channel.
cv::Mat read_depth_metres(const std::filesystem::path& path, double units_per_metre);
// A colour image; throws t4t::Error naming the file.
cv::Mat read_colour(const std::filesystem::path& path);
// Throws t4t::Error naming `what` and both sizes when they differ.
void check_same_size(const cv::Mat& a, const std::string& a_name, const cv::Mat& b, const std::string& b_name);

// "NAME SECONDS" lines (# comments, blank lines skipped); throws t4t::Error naming file and line.
std::vector<std::pair<std::string, double>> read_name_time_list(const std::filesystem::path& path);
// TUM RGB-D lists: "TIMESTAMP PATH" lines; throws t4t::Error naming file and line.
std::vector<std::pair<double, std::string>> read_tum_list(const std::filesystem::path& path);

}  // namespace t4t::detail
