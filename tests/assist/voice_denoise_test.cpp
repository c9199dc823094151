// The voice input's noise suppression (assist/control/denoise.h) on synthetic signals: a voiced
// "vowel" (harmonics of 150 Hz, in bursts) under white noise comes out cleaner, the noise alone far
// quieter, the vowel itself nearly as loud; any input comes back the same length without a throw.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "assist/control/denoise.h"
#include "t4t/core/error.h"

namespace t4t {
namespace {

constexpr double kPi = 3.14159265358979323846;

// 0.3 s bursts of harmonics of 150 Hz (falling 6 dB an octave) every 0.6 s.
std::vector<double> vowels(size_t n) {
  std::vector<double> x(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const double t = i / 16000.0;
    if (std::fmod(t, 0.6) >= 0.3) continue;
    const double env = std::sin(kPi * std::fmod(t, 0.6) / 0.3);
    for (int h = 1; h <= 20; ++h) x[i] += 3000.0 / h * env * std::sin(2 * kPi * 150 * h * t);
  }
  return x;
}

std::vector<double> white(size_t n, double rms, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, rms);
  std::vector<double> x(n);
  for (auto& v : x) v = g(rng);
  return x;
}

std::vector<int16_t> to_pcm(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<int16_t> out(a.size());
  for (size_t i = 0; i < a.size(); ++i) out[i] = static_cast<int16_t>(std::lround(std::clamp(a[i] + b[i], -32768.0, 32767.0)));
  return out;
}

double power(const std::vector<double>& x) {
  double e = 0;
  for (double v : x) e += v * v;
  return e / std::max<size_t>(1, x.size());
}

// SNR of `y` against the clean signal `ref`, dB.
double snr_db(const std::vector<int16_t>& y, const std::vector<double>& ref) {
  double s = 0, e = 0;
  for (size_t i = 0; i < y.size(); ++i) s += ref[i] * ref[i], e += (y[i] - ref[i]) * (y[i] - ref[i]);
  return 10 * std::log10(s / e);
}

TEST(VoiceDenoise, WhiteNoiseComesOutQuieterAndTheVowelsStay) {
  const size_t n = 3 * 16000;
  const auto clean = vowels(n);
  const double rms = std::sqrt(power(clean)) / std::pow(10.0, 5.0 / 20);  // 5 dB SNR
  const auto noise = white(n, rms, 1);
  const auto noisy = to_pcm(clean, noise);
  const auto before = to_pcm(std::vector<double>(16000, 0.0), white(16000, rms, 2));  // the pause before
  for (const bool with_pause : {true, false}) {
    const auto out = detail::denoise(noisy, with_pause ? before : std::vector<int16_t>{});
    ASSERT_EQ(out.size(), noisy.size());
    const double gained = snr_db(out, clean) - snr_db(noisy, clean);
    EXPECT_GT(gained, 5.0) << "with the pause: " << with_pause;
    // between the bursts (0.35-0.55 s of each 0.6 s): the noise is suppressed by at least 12 dB
    double in = 0, left = 0, kept = 0, orig = 0;
    for (size_t i = 0; i < n; ++i) {
      const double ph = std::fmod(i / 16000.0, 0.6);
      if (ph > 0.35 && ph < 0.55) in += double(noisy[i]) * noisy[i], left += double(out[i]) * out[i];
      if (ph > 0.1 && ph < 0.2) kept += double(out[i]) * out[i], orig += clean[i] * clean[i];
    }
    EXPECT_LT(10 * std::log10(left / in), -12.0) << "with the pause: " << with_pause;
    // the middle of each burst keeps its level within 2 dB
    EXPECT_NEAR(10 * std::log10(kept / orig), 0.0, 2.0) << "with the pause: " << with_pause;
  }
}

TEST(VoiceDenoise, CleanSpeechIsHardlyTouched) {
  const size_t n = 2 * 16000;
  const auto clean = vowels(n);
  const auto pcm = to_pcm(clean, white(n, 3.0, 3));  // a faint floor, 60 dB down
  EXPECT_GT(snr_db(detail::denoise(pcm, {}), clean), 25.0);
}

TEST(VoiceDenoise, AnyInputGivesTheSameLengthBack) {
  const std::vector<std::vector<int16_t>> inputs = {
      {}, std::vector<int16_t>(100, 7), std::vector<int16_t>(16000, 0), std::vector<int16_t>(1023, -32768)};
  for (const auto& in : inputs) EXPECT_EQ(detail::denoise(in, {}).size(), in.size());
  std::vector<int16_t> square(16000);
  for (size_t i = 0; i < square.size(); ++i) square[i] = (i / 40) % 2 ? 32767 : -32768;
  EXPECT_EQ(detail::denoise(square, square).size(), square.size());
  EXPECT_EQ(detail::denoise(std::vector<int16_t>(16000, 0), std::vector<int16_t>(5000, 0)),
            std::vector<int16_t>(16000, 0));
}

TEST(VoiceDenoise, BadSettingsNameTheKey) {
  detail::DenoiseSettings s;
  s.min_gain_db = 3;
  try {
    detail::check_denoise_settings(s, "control.voice.denoise");
    FAIL() << "a gain floor over 0 dB was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("control.voice.denoise.min_gain_db"), std::string::npos) << e.what();
  }
  s = {};
  s.smoothing = 1.5;
  EXPECT_THROW(detail::check_denoise_settings(s, "x"), Error);
  EXPECT_NO_THROW(detail::check_denoise_settings(detail::DenoiseSettings{}, "x"));
}

}  // namespace
}  // namespace t4t
