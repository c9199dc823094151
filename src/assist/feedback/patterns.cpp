// Tones and vibration patterns: the meaning is in volume, stereo balance and rhythm, never in the
// pitch (the user study: pitch changes are hard to judge and tiring).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "t4t/assist/feedback.h"

namespace t4t {

namespace {
double detail_number(const Message& m, const char* key, double fallback) {
  auto it = m.detail.find(key);
  return (it != m.detail.end() && it->is_number()) ? it->get<double>() : fallback;
}
// 0 = left, 1 = forward/ahead (or none), 2 = right; a blocked path has no direction
int direction_of(const Message& m) {
  if (!m.blocked_by.empty() || m.third < 0 || m.third >= kNumThirds) return kForward;
  return m.third;
}
int count_of(const Message& m) {
  int n = 0;
  for (const auto& [name, c] : m.counts) n += c;
  return n;
}

struct Beep {
  double volume;  // 0..1
  int on_ms, off_ms;
};

std::vector<Beep> tone_beeps(const Message& m, const AssistSettings& s) {
  switch (m.function) {
    case AssistFunction::obstacle: {
      // closer = faster: the gap shrinks from 500 ms (at the threshold) to 60 ms (touching)
      const double closeness = std::clamp(m.distance_m.value_or(s.obstacle_m) / s.obstacle_m, 0.0, 1.0);
      return std::vector<Beep>(4, Beep{1.0, 80, static_cast<int>(60 + 440 * closeness)});
    }
    case AssistFunction::transparency: {
      // one long tone, louder the more of the image is glass
      const double ratio = std::clamp(detail_number(m, "ratio", 0.5), 0.0, 1.0);
      return {Beep{0.3 + 0.7 * ratio, 600, 0}};
    }
    case AssistFunction::walkable:
      if (!m.blocked_by.empty()) return {Beep{1.0, 600, 0}};  // glass, not a direction
      return {Beep{0.8, 120, 120}, Beep{0.8, 120, 0}};
    case AssistFunction::count: {
      const int n = std::clamp(count_of(m), 0, 10);
      if (n == 0) return {Beep{0.3, 300, 0}};
      return std::vector<Beep>(n, Beep{0.8, 100, 150});
    }
    default: {  // object, search: rhythm by distance (5 m and more: slow)
      const double d = std::clamp(m.distance_m.value_or(5.0) / 5.0, 0.0, 1.0);
      return std::vector<Beep>(3, Beep{0.7, 80, static_cast<int>(80 + 420 * d)});
    }
  }
}
}  // namespace

Pcm render_tone(const Message& m, const AssistSettings& s) {
  Pcm pcm;
  pcm.sample_rate = s.audio_sample_rate;
  pcm.channels = 2;
  const int dir = direction_of(m);
  // stereo balance carries the direction: the far ear gets a quarter of the volume
  const double left_gain = dir == 2 ? 0.25 : 1.0, right_gain = dir == 0 ? 0.25 : 1.0;
  const double sr = pcm.sample_rate;
  const double ramp = 0.005 * sr;  // 5 ms fade in/out: no clicks
  const double two_pi_f = 2.0 * M_PI * s.tone_frequency_hz;
  for (const Beep& b : tone_beeps(m, s)) {
    const int on = static_cast<int>(b.on_ms * sr / 1000.0), off = static_cast<int>(b.off_ms * sr / 1000.0);
    const double amp = 32767.0 * 0.9 * s.tone_volume * b.volume;
    for (int i = 0; i < on; ++i) {
      const double env = std::min({1.0, i / ramp, (on - 1 - i) / ramp});
      const double v = amp * env * std::sin(two_pi_f * i / sr);
      pcm.samples.push_back(static_cast<int16_t>(std::lround(v * left_gain)));
      pcm.samples.push_back(static_cast<int16_t>(std::lround(v * right_gain)));
    }
    pcm.samples.insert(pcm.samples.end(), static_cast<size_t>(off) * 2, 0);
  }
  return pcm;
}

VibrationPattern vibration_pattern(const Message& m, const AssistSettings& s) {
  switch (m.function) {
    case AssistFunction::obstacle: {
      const double closeness = std::clamp(m.distance_m.value_or(s.obstacle_m) / s.obstacle_m, 0.0, 1.0);
      return VibrationPattern(3, VibrationPulse{1.0, 150, static_cast<int>(50 + 350 * closeness)});
    }
    case AssistFunction::transparency:
      return {VibrationPulse{std::clamp(detail_number(m, "ratio", 0.5), 0.3, 1.0), 800, 0}};
    case AssistFunction::count: {
      const int n = std::clamp(count_of(m), 1, 10);
      return VibrationPattern(n, VibrationPulse{0.6, 120, 150});
    }
    case AssistFunction::walkable:
      if (!m.blocked_by.empty()) return {VibrationPulse{1.0, 800, 0}};
      [[fallthrough]];
    default:  // a direction: 1 pulse left, 2 forward/ahead, 3 right
      return VibrationPattern(direction_of(m) + 1,
                              VibrationPulse{m.function == AssistFunction::walkable ? 0.7 : 0.5, 200, 150});
  }
}

Pcm render_vibration_tone(const VibrationPattern& pattern, const AssistSettings& s) {
  Pcm pcm;
  pcm.sample_rate = s.audio_sample_rate;
  pcm.channels = 1;
  const double sr = pcm.sample_rate, ramp = 0.005 * sr, two_pi_f = 2.0 * M_PI * s.tone_frequency_hz;
  for (const VibrationPulse& p : pattern) {
    const int on = static_cast<int>(p.on_ms * sr / 1000.0), off = static_cast<int>(p.off_ms * sr / 1000.0);
    const double amp = 32767.0 * 0.9 * s.tone_volume * std::clamp(p.strength, 0.0, 1.0);
    for (int i = 0; i < on; ++i) {
      const double env = std::min({1.0, i / ramp, (on - 1 - i) / ramp});
      pcm.samples.push_back(static_cast<int16_t>(std::lround(amp * env * std::sin(two_pi_f * i / sr))));
    }
    pcm.samples.insert(pcm.samples.end(), static_cast<size_t>(off), 0);
  }
  return pcm;
}

Pcm render_earcon(Earcon e, int sample_rate, double volume) {
  // Two notes a fifth apart, unlike every message tone (one fixed pitch): falling for "something
  // stopped working", rising for "it works again".
  Pcm pcm;
  pcm.sample_rate = sample_rate;
  pcm.channels = 1;
  const double sr = sample_rate, ramp = 0.005 * sr;
  // A command's acknowledgement: one short high blip; a refusal: two short low ones.
  std::vector<double> notes = {e == Earcon::fault_start ? 990.0 : 660.0, e == Earcon::fault_start ? 660.0 : 990.0};
  double on_s = 0.14;
  if (e == Earcon::ack) notes = {1320.0}, on_s = 0.06;
  if (e == Earcon::refused) notes = {330.0, 330.0}, on_s = 0.08;
  for (double f : notes) {
    const int on = static_cast<int>(on_s * sr), off = static_cast<int>(0.04 * sr);
    const double amp = 32767.0 * 0.9 * std::clamp(volume, 0.0, 1.0);
    for (int i = 0; i < on; ++i) {
      const double env = std::min({1.0, i / ramp, (on - 1 - i) / ramp});
      pcm.samples.push_back(static_cast<int16_t>(std::lround(amp * env * std::sin(2.0 * M_PI * f * i / sr))));
    }
    pcm.samples.insert(pcm.samples.end(), static_cast<size_t>(off), 0);
  }
  return pcm;
}

}  // namespace t4t
