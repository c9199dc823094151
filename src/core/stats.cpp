#include "t4t/core/stats.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace t4t {

namespace {
// The centre and half-width of the Wilson score interval.
void wilson(long long k, long long n, double z, double& centre, double& half) {
  const double p = static_cast<double>(k) / n, nn = static_cast<double>(n), z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  centre = (p + z2 / (2 * nn)) / denom;
  half = z * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn)) / denom;
}
}  // namespace

double Proportion::lower(double z) const {
  if (n <= 0) return 0.0;
  double c, h;
  wilson(k, n, z, c, h);
  return std::clamp(c - h, 0.0, 1.0);
}

double Proportion::upper(double z) const {
  if (n <= 0) return 1.0;
  double c, h;
  wilson(k, n, z, c, h);
  return std::clamp(c + h, 0.0, 1.0);
}

std::string Proportion::text() const {
  if (n <= 0) return "- (n=0)";
  return fmt::format("{:.1f}% [{:.1f}, {:.1f}] (n={})", 100.0 * rate(), 100.0 * lower(), 100.0 * upper(), n);
}

BoundedSample::BoundedSample(size_t capacity) : capacity_(capacity < 2 ? 2 : capacity) { kept_.reserve(capacity_); }

void BoundedSample::add(double x) {
  if (count_ == 0 || x > max_) max_ = x;
  sum_ += x;
  last_ = x;
  if (count_ % stride_ == 0) {
    kept_.push_back(x);
    if (kept_.size() >= capacity_) {  // keep every other one: the sample stays uniform at twice the stride
      size_t j = 0;
      for (size_t i = 0; i < kept_.size(); i += 2) kept_[j++] = kept_[i];
      kept_.resize(j);
      stride_ *= 2;
    }
  }
  ++count_;
}

double BoundedSample::quantile(double q) const {
  if (kept_.empty()) return 0.0;
  std::vector<double> v = kept_;
  const double clamped = q < 0 ? 0 : (q > 1 ? 1 : q);
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(clamped * static_cast<double>(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace t4t
