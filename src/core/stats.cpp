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

}  // namespace t4t
