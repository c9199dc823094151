#include "t4t/core/progress.h"

#include <cstdio>
#include <unistd.h>

#include <fmt/format.h>

namespace t4t {

std::string format_duration(double s) {
  if (s < 0 || s != s) return "?";
  if (s < 60) return fmt::format("{:.1f}s", s);
  const int64_t t = static_cast<int64_t>(s + 0.5);
  if (t < 3600) return fmt::format("{}m{:02d}s", t / 60, static_cast<int>(t % 60));
  return fmt::format("{}h{:02d}m", t / 3600, static_cast<int>((t % 3600) / 60));
}

ProgressBar::ProgressBar(std::string label, int64_t total, std::string unit)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total) {
  start_ = last_draw_ = std::chrono::steady_clock::now();
  tty_ = ::isatty(fileno(stderr));
}

ProgressBar::~ProgressBar() {
  if (!finished_) finish();
}

double ProgressBar::rate() const {
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  return el > 0 ? done_ / el : 0.0;
}

void ProgressBar::set_postfix(const std::string& postfix) { postfix_ = postfix; }

void ProgressBar::advance(int64_t n, const std::string& postfix) {
  done_ += n;
  if (!postfix.empty()) postfix_ = postfix;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_draw_).count();
  if ((tty_ && since > 0.1) || (!tty_ && since > 5.0) || done_ == total_) {
    last_draw_ = now;
    draw(false);
  }
}

void ProgressBar::finish() {
  if (finished_) return;
  finished_ = true;
  // on a log (no terminal) the line for the last unit was already printed by advance()
  if (!tty_ && done_ == total_ && total_ > 0) return;
  draw(true);
}

void ProgressBar::draw(bool final_draw) {
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double r = el > 0 ? done_ / el : 0.0;
  const double eta = (r > 0 && total_ > 0) ? (total_ - done_) / r : -1;
  std::string bar;
  if (total_ > 0) {
    const int width = 24;
    const int filled = static_cast<int>(width * std::min<double>(1.0, double(done_) / total_));
    bar = "[" + std::string(filled, '#') + std::string(width - filled, '.') + "] ";
  }
  const std::string rate_s = r >= 1 || r == 0 ? fmt::format("{:.2f} {}/s", r, unit_) : fmt::format("{:.2f} s/{}", 1.0 / r, unit_);
  const std::string line = fmt::format("{} {}{}/{} {} elapsed {} eta {} {}", label_, bar, done_, total_, rate_s,
                                       format_duration(el), final_draw ? "0s" : format_duration(eta), postfix_);
  if (tty_) std::fprintf(stderr, "\r\033[K%s%s", line.c_str(), final_draw ? "\n" : "");
  else std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
}

}  // namespace t4t
