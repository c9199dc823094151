#pragma once
// A measured rate with its uncertainty: k successes out of n trials and the Wilson score interval
// (95% by default), which stays inside [0, 1] and is honest for small n and for rates near 0 or 1
// (13/13 has a lower bound of 0.77, not 1).
#include <string>

namespace t4t {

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
