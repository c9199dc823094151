#pragma once
// Feedback: how a decided message reaches the walker.
//   speech     espeak-ng (its library when built with T4T_HAVE_ESPEAK_NG, else the espeak-ng
//              program), to the audio device or to WAV files (a server, CI);
//   tone       synthesised beeps of one fixed pitch: volume, stereo balance and rhythm carry the
//              meaning (closer = faster, more transparent stuff = louder, left = left ear louder);
//   vibration  a pattern of pulses (strength, on, off) to a pluggable haptic sink: the Linux
//              force-feedback rumble of an input device (/dev/input/eventN) or a log.
// Every message also goes to the JSON-lines event log, with the source's time.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <thread>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "t4t/assist/decision.h"
#include "t4t/assist/faults.h"
#include "t4t/assist/scheduler.h"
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
// PCM of 8, 16, 24 or 32 bits or float of 32 or 64 bits, read as 16 bits.
Pcm read_wav(const std::filesystem::path& path);
// `pcm` as one channel at `sample_rate`: the channels averaged, then resampled by a Kaiser-windowed
// sinc filter (pass band to 0.95 of the lower Nyquist frequency, about 80 dB stop band). The same
// Pcm back when it is already so.
Pcm resample_mono(const Pcm& pcm, int sample_rate);

// Text to speech with espeak-ng. Throws t4t::Error when neither the library nor the program works.
class SpeechSynth {
 public:
  SpeechSynth(std::string voice = "en", int rate_wpm = 175);
  Pcm synthesize(const std::string& text);
  void set_rate(int rate_wpm) { rate_wpm_ = rate_wpm; }
  static std::string backend();  // "libespeak-ng" or "espeak-ng program"

 private:
  std::string voice_;
  int rate_wpm_;
};

// Where PCM goes: the audio device or WAV files. The feedback's audio track decides when a sound
// starts; play() never waits for it to end.
class AudioOut {
 public:
  virtual ~AudioOut() = default;
  // Starts the sound (or writes it); returns the WAV path written, or "" for the device. Throws
  // t4t::Error when the output cannot take it.
  virtual std::string play(const Pcm& pcm, const std::string& name) = 0;
  // Cuts the sound in progress after `played_s` seconds (a WAV file is rewritten to what was heard).
  virtual void stop(double played_s) {}
  // An error of the device since the last call ("" = none): a player that failed asynchronously.
  virtual std::string take_error() { return ""; }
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
  // Throws t4t::Error when the pattern could not be played (the device gone): the feedback then
  // plays it as a tone and the pipeline reports the vibration_lost fault.
  virtual void vibrate(const VibrationPattern& pattern, const Message& message) = 0;
  virtual std::string describe() const = 0;
  virtual bool is_device() const { return true; }  // false: only a record (the log)
};

// Linux force feedback (FF_RUMBLE) of an input device, e.g. a gamepad: /dev/input/eventN.
// Throws t4t::Error when the device cannot be opened or has no rumble. Unplugged, vibrate() opens
// the path again (the same gamepad plugged back in) and throws while it cannot.
class EvdevRumbleSink : public HapticSink {
 public:
  explicit EvdevRumbleSink(const std::string& device_path);
  ~EvdevRumbleSink() override;
  void vibrate(const VibrationPattern& pattern, const Message& message) override;
  std::string describe() const override { return "evdev rumble " + path_; }

 private:
  bool play(const VibrationPattern& pattern, std::string& error);  // false with the error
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
  bool is_device() const override { return false; }
  const std::vector<VibrationPattern>& patterns() const { return patterns_; }

 private:
  std::vector<VibrationPattern> patterns_;
};

// "evdev:/dev/input/eventN" | "log" | "off" (nullptr) | "auto": the first input device with rumble
// (/dev/input/event*), or nullptr when there is none; the pipeline then plays the vibration
// patterns as tones (render_vibration_tone), so that no warning goes only to a log by default.
std::unique_ptr<HapticSink> make_haptic_sink(const std::string& spec);
// The first /dev/input/event* (under `dir`) with FF_RUMBLE, or "".
std::string find_rumble_device(const std::string& dir = "/dev/input");

// A vibration pattern as sound: each pulse a tone burst of the pulse's strength and length.
Pcm render_vibration_tone(const VibrationPattern& pattern, const AssistSettings& settings);

// Earcons: short sounds of their own that mark a fault's start (falling) and end (rising).
enum class Earcon { fault_start, fault_end, ack, refused };
Pcm render_earcon(Earcon e, int sample_rate, double volume);

// The words of a decision ("glass door", "chair, left, 1.5 metres", "forward", "2 chairs",
// "obstacle, 0.8 metres"); the settings' object.direction / object.distance choose what an object
// message says. Every word the walker hears is made in src/assist/feedback/wording.cpp.
std::string message_text(const Message& m, const AssistSettings& settings);
// "1.5 metres", "1 metre", "0.8 metres" (rounded to 0.1 m).
std::string format_distance(double metres);
// The words of a fault announcement ("camera lost", "camera back", ...): made here only.
std::string fault_text(FaultKind kind, FaultState state);
// The word that acknowledges an applied command ("unmuted", "glass warnings off", "searching chair");
// "" for mute (an earcon only).
std::string command_ack_text(const std::string& command);
// A short spoken answer for a command that cannot be applied ("not understood: search chiar").
std::string command_refusal_text(const std::string& command);
// "obstacle on, glass on, path on, objects on, not muted, search off, camera ok, depth ok".
struct StatusReport {
  bool obstacle = true, transparency = true, walkable = true, object = true, muted = false;
  std::string search;                 // "" = off
  std::vector<std::string> faults;    // active fault names
  bool has_depth = true;
  std::vector<std::string> input_faults;  // input_fault_name()s: what keeps an input from taking commands
};
std::string status_text(const StatusReport& s);
// An input's fault in words ("controller lost", "microphone silent", ...), by input_fault_name().
std::string input_fault_text(const std::string& name);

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

// What became of a message or fault announcement on its way to the walker (an event-log line each).
struct Delivery {
  double t = 0;             // when, on the pipeline's clock
  std::string what;         // started | interrupted | dropped | replaced | vibrated | failed
  std::string key;          // the function ("transparency") or "fault:KIND"
  std::string text;
  double decided_t = 0;     // when it was decided
  double latency_ms = -1;   // started, vibrated: from the frame's capture to the start of the feedback
  nlohmann::json output;    // the WAV written, "device", the vibration pattern, the error
};

// Routes each message to its channel. Vibration goes to the haptic device at once; speech, tones
// and earcons share one audio track (t4t/assist/scheduler.h): obstacle, glass and fault sounds
// interrupt a sentence in progress and go before queued object/search/count/walkable sentences; a
// sound that cannot start within its cycle is dropped, not said late. A null sink means that
// channel is off (the message still reaches the event log).
//
// Two ways to run: on the caller's thread at the clock times it passes in (a recording worked
// through faster than real time: everything happens in the recording's time, deterministically), or
// with start_worker(): synthesis and playing on a worker thread, on the clock given, so the frame
// loop never waits for espeak-ng or a device.
class Feedback {
 public:
  // haptic null and vibration_as_tone: vibration patterns are played as tones on the audio track.
  Feedback(const AssistSettings& settings, std::unique_ptr<AudioOut> speech, std::unique_ptr<AudioOut> tones,
           std::unique_ptr<HapticSink> haptic, bool vibration_as_tone = false);
  ~Feedback();
  void start_worker(std::function<double()> clock);
  // A decided message at clock time `now`, from a frame captured at `captured_t`.
  void submit(const Message& message, double now, double captured_t);
  // A fault's start, repeat or end: earcon and phrase, urgent (and a vibration on a rumble device).
  void announce(const FaultEvent& event, double now);
  // The answer to a live command, at once: its earcon (ack or refused) and `words` ("" = earcon only).
  void acknowledge(const std::string& words, bool refused, double now);
  // louder / quieter / faster / slower: speech gain (1 = as synthesised), rate, tone volume.
  void set_voice(double speech_gain, int rate_wpm, double tone_volume);
  void advance(double now);
  // The end of the run: lets what is queued play out (in recording time), or waits for the worker
  // to finish the sound in progress (at most `max_wait_s`), then stops it.
  void finish(double now, double max_wait_s = 3);
  std::vector<Delivery> take_deliveries();
  HapticSink* haptic() const { return haptic_.get(); }
  bool vibration_as_tone() const { return vibration_as_tone_; }
  bool has_audio() const { return speech_out_ || tone_out_; }
  // Whether a sound of ours is playing at clock time t (the voice input must not hear it).
  bool speaking_at(double t) const { return t < busy_until_.load(); }
  // Whether the wearer is giving a command at clock time t: holds the talk button (push-to-talk) or
  // has said the wake word (VoiceInput::addressed). While it says so, normal sentences wait and one
  // in progress stops (AudioTrack::hold); warnings still play. `by` names it in the deliveries
  // ("interrupted", by: "talk button" / "wake word"). Set before start_worker.
  void set_listening(std::function<bool(double)> listening, std::string by = "talk button") {
    listening_ = std::move(listening);
    listening_by_ = std::move(by);
  }

 private:
  struct Request {
    bool fault = false;
    bool ack = false, refused = false, voice = false;
    std::string words;
    double gain = 1, tone_volume = 0.8;
    int rate = 175;
    Message message;
    FaultEvent event;
    double now = 0, captured_t = 0;
  };
  struct Sound {
    Pcm pcm;
    AudioOut* out = nullptr;
    std::string name, key, text;
    double decided_t = 0, captured_t = 0, started_t = 0;
  };
  void enqueue(Request r);
  void run(const Request& r, double now);  // prepares the sound (synthesis) and hands it to the track
  void queue_sound(Sound sound, bool urgent, bool warning, double deadline_t, double now);
  void earcon_sound(Sound& s, Earcon earcon, const std::string& text);
  // false: the haptic device failed (recorded as such); the caller plays the pattern as a tone
  bool vibrate(const VibrationPattern& p, const Message& m, const std::string& key, double decided_t,
               double captured_t, double now);
  void handle(const std::vector<TrackEvent>& events);
  void follow_listening(double now);  // the track held while listening_ says so
  void hold_track(bool held, double now);  // the track held or let go, if it is not so already
  void record(Delivery d);
  void worker_loop();

  AssistSettings settings_;
  std::unique_ptr<AudioOut> speech_out_, tone_out_;
  std::unique_ptr<HapticSink> haptic_;
  bool vibration_as_tone_ = false;
  std::unique_ptr<SpeechSynth> synth_;
  double speech_gain_ = 1;
  std::atomic<double> busy_until_{-1};
  AudioTrack track_;
  std::map<int, Sound> sounds_;  // by track id: queued or playing
  int next_id_ = 0;
  int count_ = 0;

  std::mutex mu_;  // deliveries_, inbox_, stop_
  std::condition_variable cv_;
  std::vector<Delivery> deliveries_;
  std::deque<Request> inbox_;
  bool stop_ = false, draining_ = false;
  std::chrono::steady_clock::time_point drain_deadline_;
  std::function<double()> clock_;
  std::function<bool(double)> listening_;
  std::string listening_by_;
  std::thread worker_;
};

}  // namespace t4t
