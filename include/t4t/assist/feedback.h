#pragma once
// Feedback: how a decided message reaches the walker.
//   speech     espeak-ng (its library when built with T4T_HAVE_ESPEAK_NG, else the espeak-ng
//              program), to the audio device or to WAV files (a server, CI);
//   tone       synthesised beeps of one fixed pitch: volume, stereo balance and rhythm carry the
//              meaning (closer = faster, more transparent stuff = louder, left = left ear louder);
//   vibration  a pattern of pulses (strength, on, off) to a pluggable haptic sink: the Linux
//              force-feedback rumble of an input device (/dev/input/eventN) or a log.
// Every message also goes to the JSON-lines event log, with the source's time.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "t4t/assist/decision.h"
#include "t4t/assist/settings.h"

namespace t4t {

// 16-bit PCM audio, interleaved channels.
struct Pcm {
  int sample_rate = 22050;
  int channels = 1;
  std::vector<int16_t> samples;
  double duration_s() const;
};
void write_wav(const std::filesystem::path& path, const Pcm& pcm);  // atomic
Pcm read_wav(const std::filesystem::path& path);                    // 16-bit PCM WAV only

// Text to speech with espeak-ng. Throws t4t::Error when neither the library nor the program works.
class SpeechSynth {
 public:
  SpeechSynth(std::string voice = "en", int rate_wpm = 175);
  Pcm synthesize(const std::string& text);
  static std::string backend();  // "libespeak-ng" or "espeak-ng program"

 private:
  std::string voice_;
  int rate_wpm_;
};

// Where PCM goes: the audio device or WAV files.
class AudioOut {
 public:
  virtual ~AudioOut() = default;
  // Plays (or writes) the sound; returns the WAV path written, or "" for the device.
  virtual std::string play(const Pcm& pcm, const std::string& name) = 0;
  virtual std::string describe() const = 0;
};
// "audio" (an audio player program, asynchronous, one sound after the other) | "wav:DIR" | "off"
// (nullptr). "audio" throws t4t::Error when there is no audio device or player.
std::unique_ptr<AudioOut> make_audio_out(const std::string& spec);
// Whether "audio" can work here: an audio device (ALSA, PulseAudio/PipeWire) and a player program.
bool audio_output_available();

// The tone rendering of a message (stereo, one pitch).
Pcm render_tone(const Message& message, const AssistSettings& settings);

struct VibrationPulse {
  double strength = 1.0;  // 0..1
  int on_ms = 150;
  int off_ms = 100;
};
using VibrationPattern = std::vector<VibrationPulse>;
// Rhythm carries the meaning: an obstacle pulses faster the closer it is; a direction is 1 (left),
// 2 (forward) or 3 (right) pulses; transparent stuff is one long pulse.
VibrationPattern vibration_pattern(const Message& message, const AssistSettings& settings);

class HapticSink {
 public:
  virtual ~HapticSink() = default;
  virtual void vibrate(const VibrationPattern& pattern, const Message& message) = 0;
  virtual std::string describe() const = 0;
};

// Linux force feedback (FF_RUMBLE) of an input device, e.g. a gamepad: /dev/input/eventN.
// Throws t4t::Error when the device cannot be opened or has no rumble.
class EvdevRumbleSink : public HapticSink {
 public:
  explicit EvdevRumbleSink(const std::string& device_path);
  ~EvdevRumbleSink() override;
  void vibrate(const VibrationPattern& pattern, const Message& message) override;
  std::string describe() const override { return "evdev rumble " + path_; }

 private:
  std::string path_;
  int fd_ = -1;
  int max_effects_ = 1;
  std::vector<int> effect_ids_;
};

// Keeps the patterns (for tests and helpers) and logs one line per vibration.
class LogHapticSink : public HapticSink {
 public:
  void vibrate(const VibrationPattern& pattern, const Message& message) override;
  std::string describe() const override { return "haptic log"; }
  const std::vector<VibrationPattern>& patterns() const { return patterns_; }

 private:
  std::vector<VibrationPattern> patterns_;
};

// "evdev:/dev/input/eventN" | "log" | "off" (nullptr).
std::unique_ptr<HapticSink> make_haptic_sink(const std::string& spec);

// The JSON-lines event log. Message lines:
//   {"t": SECONDS, "function": "...", "channel": "...", "text": "...", "detail": {...}}
// Frame lines (timing per stage, failures): {"t": SECONDS, "frame": N, "timing_ms": {...}, ...};
// the last line: {"summary": {...}}. Lines go to PATH.partial as they happen (so a crash keeps
// them); close() renames the file to PATH.
class EventLog {
 public:
  explicit EventLog(std::filesystem::path path);
  ~EventLog();
  // Keys keep their order (t first), so the log reads well.
  void write(const nlohmann::ordered_json& line);
  void close();
  static nlohmann::ordered_json message_line(const Message& m);

 private:
  std::filesystem::path path_, partial_;
  std::ofstream out_;
  bool closed_ = false;
};

// Routes each message to its channel's sink. A null sink means that channel is off (the message
// still reaches the event log). Returns what was done, for the log's detail ("wav": path, ...).
class Feedback {
 public:
  Feedback(const AssistSettings& settings, std::unique_ptr<AudioOut> speech, std::unique_ptr<AudioOut> tones,
           std::unique_ptr<HapticSink> haptic);
  ~Feedback();
  nlohmann::json deliver(const Message& message);
  HapticSink* haptic() const { return haptic_.get(); }

 private:
  AssistSettings settings_;
  std::unique_ptr<AudioOut> speech_out_, tone_out_;
  std::unique_ptr<HapticSink> haptic_;
  std::unique_ptr<SpeechSynth> synth_;
  int count_ = 0;
};

}  // namespace t4t
