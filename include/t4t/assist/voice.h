#pragma once
// Voice commands (issue 35, "the wearer in control"): offline recognition of the fixed command
// grammar of control.h with pocketsphinx, from a WAV file or a microphone (ALSA).
//
// What is heard counts only when addressed to the system: "NAVIGATOR COMMAND" (the wake word, then
// one command in the same breath) or, in push-to-talk mode, what is said while the button is held.
// Each utterance is decoded three times: against the grammar, against the grammar without the heard
// command (the margin: how far the heard command beats every other one), and against a free phone
// loop (the grammar path's acoustic score per frame, relative to the best free phone sequence, is
// the confidence of the wake word and of the command). Noisy utterances (a low SNR over the noise
// floor) are held to stricter thresholds (VoiceSettings, control.voice in configs/assist.yaml). A
// confident wake word with a doubtful command is answered "say again" (a wrong command executed is
// worse than none); speech without a confident wake word is ignored silently. Switching obstacle or
// glass warnings off, and mute, are asked back ("glass warnings off? say yes") and run only after
// "yes" within the confirmation timeout; "no" or the timeout says "cancelled". Audio while the
// system itself speaks (set_system_speaking) is never taken as speech. With the wake word, an
// utterance is searched for it while it goes on (addressed(): the system's sentences wait for the
// command); one the system's speech cuts short is asked again ("say again") when it began with
// the wake word, and never taken as a command.
//
// Commands emitted are the engine's words: "mute", "on obstacle", "off transparency",
// "search chair", "search off", "count", "count water bottle", "repeat", "status", "louder", ...
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "t4t/assist/control.h"

namespace t4t {

// VoiceSettings (the wake word, thresholds, ...) is in t4t/assist/settings.h: configs/assist.yaml
// sets it under control.voice.

// One word of the grammar's best path: its time in the utterance and its acoustic log-likelihood
// per frame against the free phone loop over the same frames (as wake / command confidence).
struct VoiceWord {
  std::string word;  // "navigator", "search", "<sil>", "[NOISE]"
  double start = 0, end = 0;  // seconds from the utterance's start
  double confidence = 0;
};

// One decision of the recogniser, with what it heard (for logs, `t4t listen` and measurements).
struct VoiceEvent {
  double t = 0;           // end of the utterance (audio time + start)
  double start = 0;       // its start (0 for a timeout)
  std::string heard;      // the grammar's best path ("navigator search chair"), "" for a timeout
  double wake_confidence = 0, command_confidence = 0;
  // How far the heard command beats the best other command of the grammar: the difference of their
  // paths' log-likelihoods over the utterance (natural log; a second decode without the heard one),
  // per 10 ms frame of the command's words; 1000: no other command stayed within the beam.
  double margin = 0;
  // Seconds of the utterance its path takes as silence or noise though free phones fit them far
  // better (per frame under control.voice.stray_confidence): speech around the command, i.e. talk.
  double stray_speech_s = 0;
  double snr_db = 0;      // the utterance's loud frames over its quiet ones (dB)
  std::string command;    // the command emitted, or ""
  std::string say;        // the prompt emitted ("say again", "glass warnings off? say yes", ...), or ""
  std::string asked;      // with a confirmation question: the command that waits for "yes"
  std::string decision;   // command | confirm | cancelled | say_again | ignored | interrupted (spoken over: "say
                          // again") | too_long, no_sound (push-to-talk) | addressed (the wake word heard in an
                          // utterance under way; nothing said) | microphone_silent (10 s of digital silence),
                          // microphone_back
  std::vector<VoiceWord> words;  // the best path, word by word (fillers and silence too)
  // A noisy utterance decoded twice after noise suppression: the second decode's words (a command
  // counts only when both give it); "" for a quiet one.
  std::string second_heard;
  bool enrolled = false;  // decoded with the wearer's enrolled model (control.voice.enrolled_model_dir)
};

// The recogniser itself, on 16 kHz mono samples stamped by the caller (no thread, no clock):
// the WAV and microphone inputs and `t4t listen` feed it. Throws t4t::Error when pocketsphinx is
// not built in or its model is missing.
class VoiceRecognizer {
 public:
  explicit VoiceRecognizer(const VoiceSettings& settings);
  ~VoiceRecognizer();
  VoiceRecognizer(const VoiceRecognizer&) = delete;
  VoiceRecognizer& operator=(const VoiceRecognizer&) = delete;

  // Samples from time `t0` (the first sample's time, seconds). `ignore(t)`: true while the system
  // speaks (those 10 ms frames are no speech; an utterance they cut is asked again when it began
  // with the wake word, and dropped otherwise).
  std::vector<VoiceEvent> feed(const int16_t* samples, size_t n, double t0,
                               const std::function<bool(double)>& ignore = nullptr);
  // The end of the audio at time t: the utterance in progress is decoded, a pending confirmation
  // times out.
  std::vector<VoiceEvent> finish(double t);
  void set_push_to_talk(bool pressed);
  // Push-to-talk from a button's recorded state: held(t) at each 10 ms frame's time t (the times
  // given to feed); the audio counts while it or set_push_to_talk(true) says the button is held.
  void set_talk_source(std::function<bool(double t)> held);
  // Wake-word mode: whether the utterance under way began with a confident wake word, until it is
  // decoded (or cut). Any thread may ask: the feedback holds its sentences meanwhile.
  bool addressed() const;

  // The JSGF grammar and the dictionary lines the recogniser uses (for docs and tests).
  std::string grammar() const;
  std::string dictionary() const;
  static constexpr int kSampleRate = 16000;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A voice ControlInput: the recogniser's commands and prompts go to the queue, source "voice".
class VoiceInput : public ControlInput {
 public:
  virtual void set_push_to_talk(bool pressed) = 0;
  // The system's own speech: audio at times t (the pipeline's clock) where this returns true is ignored.
  virtual void set_system_speaking(std::function<bool(double t)> speaking) = 0;
  // Called with each recogniser decision, on the input's thread (logs).
  virtual void set_event_callback(std::function<void(const VoiceEvent&)> callback) = 0;
  // VoiceRecognizer::addressed: the wearer is giving a command (wake word heard, not yet decoded).
  virtual bool addressed() const = 0;
};

// spec: "FILE.wav" (16 kHz mono 16-bit PCM) | "alsa" | "alsa:DEVICE" (`arecord`, e.g. "alsa:hw:1,0").
// Throws t4t::Error when pocketsphinx is not built in (saying what to install), the WAV is not
// 16 kHz mono, or arecord is missing.
std::unique_ptr<VoiceInput> make_voice_input(const std::string& spec, const VoiceSettings& settings);

// Whether this build has pocketsphinx.
bool voice_available();

// Runs the recogniser over a whole WAV as fast as it decodes (times from 0). Push-to-talk
// (settings.push_to_talk): the talk button is held over each [down, up) of `presses` (seconds), or
// over the whole recording when there are none.
std::vector<VoiceEvent> listen_wav(const std::string& path, const VoiceSettings& settings,
                                   const std::vector<std::pair<double, double>>& presses = {});

}  // namespace t4t
