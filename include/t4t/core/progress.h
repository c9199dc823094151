#pragma once
// A terminal progress bar with rate and ETA, for every long job (training, evaluation, benchmarks,
// dataset generation). Writes to stderr; on a non-terminal (CI, a log) it prints a line every few
// seconds instead of redrawing.
#include <chrono>
#include <cstdint>
#include <string>

namespace t4t {

class ProgressBar {
 public:
  ProgressBar(std::string label, int64_t total, std::string unit = "it");
  ~ProgressBar();
  // Advances by n and sets the trailing text (e.g. "loss 0.412 lr 1.0e-04").
  void advance(int64_t n = 1, const std::string& postfix = "");
  void set_postfix(const std::string& postfix);
  void finish();
  double rate() const;  // units per second so far

 private:
  void draw(bool final_draw);
  std::string label_, unit_, postfix_;
  int64_t total_ = 0, done_ = 0;
  std::chrono::steady_clock::time_point start_, last_draw_;
  bool tty_ = false, finished_ = false;
};

// "1h02m", "3m05s", "12.3s"
std::string format_duration(double seconds);

}  // namespace t4t
