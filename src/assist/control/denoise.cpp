#include "assist/control/denoise.h"

#include <algorithm>
#include <cmath>
#include <complex>

#include "t4t/core/error.h"

namespace t4t::detail {
namespace {

constexpr int kN = 512;    // 32 ms at 16 kHz
constexpr int kHop = 256;  // 50% overlap: periodic Hann windows sum to 1
constexpr int kBins = kN / 2 + 1;
constexpr double kPi = 3.14159265358979323846;

using Complex = std::complex<double>;

// In place, radix 2; `inverse` without the 1/N.
void fft(std::vector<Complex>& a, bool inverse) {
  const size_t n = a.size();
  for (size_t i = 1, j = 0; i < n; ++i) {
    size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (size_t len = 2; len <= n; len <<= 1) {
    const double ang = 2 * kPi / static_cast<double>(len) * (inverse ? 1 : -1);
    const Complex wl(std::cos(ang), std::sin(ang));
    for (size_t i = 0; i < n; i += len) {
      Complex w(1);
      for (size_t k = 0; k < len / 2; ++k) {
        const Complex u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
        w *= wl;
      }
    }
  }
}

const std::vector<double>& hann() {
  static const std::vector<double> w = [] {
    std::vector<double> v(kN);
    for (int i = 0; i < kN; ++i) v[i] = 0.5 - 0.5 * std::cos(2 * kPi * i / kN);
    return v;
  }();
  return w;
}

// The spectrum of the frame of `x` starting at `at` (zeros past either end), kBins bins.
void spectrum(const std::vector<int16_t>& x, long at, std::vector<Complex>& buf) {
  buf.assign(kN, Complex(0));
  const auto& w = hann();
  for (int i = 0; i < kN; ++i) {
    const long k = at + i;
    if (k >= 0 && k < static_cast<long>(x.size())) buf[i] = Complex(x[k] * w[i], 0);
  }
  fft(buf, false);
}

// The exponential integral E1(v), v > 0.
double e1(double v) { return -std::expint(-std::max(v, 1e-10)); }

}  // namespace

void check_denoise_settings(const DenoiseSettings& s, const std::string& where) {
  check(std::isfinite(s.smoothing) && s.smoothing >= 0 && s.smoothing < 1,
        where + ".smoothing must be in [0, 1)");
  check(std::isfinite(s.min_prior_snr_db) && s.min_prior_snr_db <= 0 && s.min_prior_snr_db >= -60,
        where + ".min_prior_snr_db must be in [-60, 0] dB");
  check(std::isfinite(s.min_gain_db) && s.min_gain_db <= 0 && s.min_gain_db >= -60,
        where + ".min_gain_db must be in [-60, 0] dB");
}

std::vector<int16_t> denoise(const std::vector<int16_t>& audio, const std::vector<int16_t>& noise,
                             const DenoiseSettings& s) {
  if (audio.size() < static_cast<size_t>(2 * kN)) return audio;
  const double alpha = std::clamp(s.smoothing, 0.0, 0.999);
  const double xi_min = std::pow(10.0, std::clamp(s.min_prior_snr_db, -60.0, 0.0) / 10);
  const double g_min = std::pow(10.0, std::clamp(s.min_gain_db, -60.0, 0.0) / 20);
  constexpr double kFloor = 1e-2;  // of the noise power: digital silence would give 0
  std::vector<Complex> buf;

  // The noise spectrum to start from: the pause before the utterance, else its quietest fifth.
  std::vector<double> lambda(kBins, 0.0);
  const long noise_frames = noise.size() >= static_cast<size_t>(kN) ? static_cast<long>((noise.size() - kN) / kHop + 1) : 0;
  if (noise_frames >= 4) {
    for (long f = 0; f < noise_frames; ++f) {
      spectrum(noise, f * kHop, buf);
      for (int k = 0; k < kBins; ++k) lambda[k] += std::norm(buf[k]) / static_cast<double>(noise_frames);
    }
  } else {
    const long frames = static_cast<long>((audio.size() - kN) / kHop + 1);
    std::vector<std::pair<double, long>> energy;
    for (long f = 0; f < frames; ++f) {
      double e = 0;
      for (int i = 0; i < kN; ++i) e += static_cast<double>(audio[f * kHop + i]) * audio[f * kHop + i];
      energy.emplace_back(e, f);
    }
    std::sort(energy.begin(), energy.end());
    const size_t quiet = std::max<size_t>(1, energy.size() / 5);
    for (size_t q = 0; q < quiet; ++q) {
      spectrum(audio, energy[q].second * kHop, buf);
      for (int k = 0; k < kBins; ++k) lambda[k] += std::norm(buf[k]) / static_cast<double>(quiet);
    }
  }
  for (double& l : lambda) l = std::max(l, kFloor);

  // Frames from -kHop so that every sample is covered by two windows.
  const long n = static_cast<long>(audio.size());
  std::vector<double> out(audio.size(), 0.0), wsum(audio.size(), 0.0);
  std::vector<double> prev(kBins, 1.0);     // G^2 gamma of the last frame
  std::vector<double> presence(kBins, 0.0);  // smoothed speech presence probability
  std::vector<Complex> full(kN);
  const auto& w = hann();
  const double xi_h1 = std::pow(10.0, 15.0 / 10);  // the SNR a frame with speech is assumed to have
  for (long at = -kHop; at < n; at += kHop) {
    spectrum(audio, at, buf);
    for (int k = 0; k < kBins; ++k) {
      const double p = std::norm(buf[k]);
      if (s.track_noise) {
        const double g = std::min(p / lambda[k], 1e4);
        double spp = 1.0 / (1.0 + (1.0 + xi_h1) * std::exp(-g * xi_h1 / (1.0 + xi_h1)));
        presence[k] = 0.9 * presence[k] + 0.1 * spp;
        if (presence[k] > 0.99) spp = std::min(spp, 0.99);  // never stuck on "speech"
        lambda[k] = std::max(kFloor, 0.8 * lambda[k] + 0.2 * ((1 - spp) * p + spp * lambda[k]));
      }
      const double gamma = std::min(p / lambda[k], 1e6);
      const double xi = std::max(xi_min, alpha * prev[k] + (1 - alpha) * std::max(gamma - 1, 0.0));
      const double v = xi * gamma / (1 + xi);
      const double gain = std::clamp(xi / (1 + xi) * std::exp(0.5 * e1(v)), g_min, 1.0);
      prev[k] = gain * gain * gamma;
      buf[k] *= gain;
    }
    for (int k = 0; k < kBins; ++k) full[k] = buf[k];
    for (int k = kBins; k < kN; ++k) full[k] = std::conj(buf[kN - k]);
    fft(full, true);
    for (int i = 0; i < kN; ++i) {
      const long t = at + i;
      if (t < 0 || t >= n) continue;
      out[t] += full[i].real() / kN;
      wsum[t] += w[i];
    }
  }
  std::vector<int16_t> result(audio.size());
  for (size_t i = 0; i < out.size(); ++i) {
    const double v = wsum[i] > 1e-3 ? out[i] / std::max(wsum[i], 0.5) : 0.0;
    result[i] = static_cast<int16_t>(std::lround(std::clamp(v, -32768.0, 32767.0)));
  }
  return result;
}

}  // namespace t4t::detail
