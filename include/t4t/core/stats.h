#pragma once
// Measurements summarised: a rate with its uncertainty (Proportion: k successes out of n trials and
// the Wilson score interval, 95% by default, which stays inside [0, 1] and is honest for small n and
// for rates near 0 or 1: 13/13 has a lower bound of 0.77, not 1), and a stream of values in bounded
// memory (BoundedSample).
#include <cstddef>
#include <string>
#include <vector>

namespace t4t {

// A stream of measurements in bounded memory: count, mean and maximum exact; the values themselves
// while they fit in `capacity`, then every 2nd, 4th, ... one (each compaction halves the kept
// values and doubles the stride), a uniform sample of the whole stream for its percentiles. A
// wearable runs all day: per-frame timings kept whole would grow without end.
class BoundedSample {
 public:
  explicit BoundedSample(size_t capacity = size_t{1} << 16);
  void add(double x);
  size_t count() const { return count_; }
  double mean() const { return count_ ? sum_ / static_cast<double>(count_) : 0.0; }
  double max() const { return count_ ? max_ : 0.0; }
  double last() const { return last_; }
  // the kept values in the stream's order (all of them while count() <= capacity)
  const std::vector<double>& kept() const { return kept_; }
  // the q-quantile (0..1) of the kept values: the value at rank round(q (n - 1)) of the sorted sample
  double quantile(double q) const;

 private:
  size_t capacity_, stride_ = 1, count_ = 0;
  double sum_ = 0, max_ = 0, last_ = 0;
  std::vector<double> kept_;
};

struct Proportion {
  long long k = 0, n = 0;
  double rate() const { return n > 0 ? static_cast<double>(k) / n : 0.0; }
  // The Wilson score interval for z standard deviations (1.96: 95%); [0, 1] when n == 0.
  double lower(double z = 1.96) const;
  double upper(double z = 1.96) const;
  // "92.3% [85.1, 96.2] (n=130)"; "- (n=0)" without trials.
  std::string text() const;
  Proportion& operator+=(const Proportion& o) {
    k += o.k, n += o.n;
    return *this;
  }
};

}  // namespace t4t
