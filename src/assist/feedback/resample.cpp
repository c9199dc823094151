// Audio at another sample rate and channel count: a Kaiser-windowed sinc filter evaluated at each
// output sample's position, from a table of the filter's right half.
#include <algorithm>
#include <cmath>

#include "t4t/assist/feedback.h"
#include "t4t/core/error.h"

namespace t4t {
namespace {

// The modified Bessel function of the first kind, order 0 (its series; converges fast for x < 40).
double bessel_i0(double x) {
  double sum = 1, term = 1;
  const double q = x * x / 4;
  for (int k = 1; k < 200 && term > sum * 1e-17; ++k) {
    term *= q / (static_cast<double>(k) * k);
    sum += term;
  }
  return sum;
}

}  // namespace

Pcm resample_mono(const Pcm& pcm, int sample_rate) {
  check(sample_rate > 0 && pcm.sample_rate > 0 && pcm.channels > 0,
        "resample_mono: rates and channels must be positive");
  if (pcm.channels == 1 && pcm.sample_rate == sample_rate) return pcm;
  const size_t c = static_cast<size_t>(pcm.channels), n_in = pcm.samples.size() / c;
  std::vector<float> mono(n_in);
  for (size_t i = 0; i < n_in; ++i) {
    float sum = 0;
    for (size_t k = 0; k < c; ++k) sum += pcm.samples[i * c + k];
    mono[i] = sum / static_cast<float>(c);
  }
  Pcm out;
  out.sample_rate = sample_rate;
  out.channels = 1;
  if (pcm.sample_rate == sample_rate) {
    out.samples.resize(n_in);
    for (size_t i = 0; i < n_in; ++i)
      out.samples[i] = static_cast<int16_t>(std::lround(std::clamp(mono[i], -32768.f, 32767.f)));
    return out;
  }
  // Cut-off in cycles per input sample: 0.95 of the lower of the two Nyquist frequencies.
  const double ratio = static_cast<double>(sample_rate) / pcm.sample_rate;
  const double fc = 0.475 * std::min(1.0, ratio);
  constexpr int kZeroCrossings = 32;     // of the sinc on each side
  constexpr int kPhases = 512;           // table entries per input sample
  constexpr double kBeta = 8.0;          // Kaiser window: about 80 dB stop band
  const double half = kZeroCrossings / (2 * fc);  // half-width, input samples
  const size_t entries = static_cast<size_t>(std::ceil(half * kPhases)) + 2;
  std::vector<float> table(entries);
  const double i0_beta = bessel_i0(kBeta);
  constexpr double kPi = 3.14159265358979323846;
  for (size_t j = 0; j < entries; ++j) {
    const double u = static_cast<double>(j) / kPhases;
    if (u >= half) continue;
    const double a = 2 * fc * u, r = u / half;
    const double sinc = a == 0 ? 1 : std::sin(kPi * a) / (kPi * a);
    table[j] = static_cast<float>(2 * fc * sinc * bessel_i0(kBeta * std::sqrt(1 - r * r)) / i0_beta);
  }
  const size_t n_out = static_cast<size_t>(std::floor(static_cast<double>(n_in) * ratio));
  out.samples.resize(n_out);
  for (size_t n = 0; n < n_out; ++n) {
    const double x = static_cast<double>(n) / ratio;
    const long lo = std::max(0L, static_cast<long>(std::ceil(x - half)));
    const long hi = std::min(static_cast<long>(n_in) - 1, static_cast<long>(std::floor(x + half)));
    double sum = 0;
    for (long k = lo; k <= hi; ++k) {
      const double pos = std::fabs(x - static_cast<double>(k)) * kPhases;
      const size_t j = static_cast<size_t>(pos);
      const double f = pos - static_cast<double>(j);
      sum += (table[j] * (1 - f) + table[j + 1] * f) * mono[static_cast<size_t>(k)];
    }
    out.samples[n] = static_cast<int16_t>(std::lround(std::clamp(sum, -32768.0, 32767.0)));
  }
  return out;
}

}  // namespace t4t
