// libFuzzer target: what the voice input reads. The first byte picks what the rest is:
//   even  a WAV file through the WAV reader (read_wav, which `voice:FILE.wav` and `t4t listen` read
//         with), its audio then heard when it is 16 kHz mono
//   odd   raw 16 kHz mono samples (after a second byte whose low bit holds push-to-talk down, and
//         whose next bit has the system speak for 1 s from (byte >> 2) / 10 s: frames not listened to)
// The audio goes to a recogniser that lives for the whole run, in 100 ms pieces on its own clock,
// as a microphone feeds it (one recogniser for the wake word, one for push-to-talk), each input
// followed by 1.5 s of silence (the utterance ends) and 10 s of nothing (past any confirmation's
// timeout). Each input ends in events or a t4t::Error; every command heard is one the engine knows;
// every event's time is finite and within the audio heard so far; and after the silence no
// utterance is still addressed to the system (that would hold its sentences back for good).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "fuzz_util.h"
#include "t4t/assist/control.h"
#include "t4t/assist/feedback.h"
#include "t4t/assist/voice.h"
#include "t4t/core/error.h"

using namespace t4t;

namespace {
void check(const std::vector<VoiceEvent>& events, double from, double to) {
  for (const auto& e : events) {
    if (!std::isfinite(e.t) || e.t < from - 1e-6 || e.t > to + 1e-6)
      fuzz::bug("a voice event at " + std::to_string(e.t) + " s, outside its input's " + std::to_string(from) +
                ".." + std::to_string(to) + " s");
    if (!e.command.empty()) (void)check_command(e.command);  // throws on a command the engine does not know
  }
}

struct Listener {
  std::unique_ptr<VoiceRecognizer> rec;
  double clock_s = 0;  // the audio time heard so far
};

Listener& listener(bool push_to_talk) {
  static Listener l[2];
  Listener& x = l[push_to_talk ? 1 : 0];
  if (!x.rec) {
    VoiceSettings s;
    s.push_to_talk = push_to_talk;
    x.rec = std::make_unique<VoiceRecognizer>(s);
    if (push_to_talk) x.rec->set_push_to_talk(true);
  }
  return x;
}

// `speak_from`: seconds into the input where the system speaks for 1 s (< 0: it does not).
void hear(std::vector<int16_t> samples, bool push_to_talk, double speak_from = -1) {
  Listener& l = listener(push_to_talk);
  const double start = l.clock_s;
  auto speaking = [&](double t) { return speak_from >= 0 && t >= start + speak_from && t < start + speak_from + 1; };
  samples.resize(samples.size() + VoiceRecognizer::kSampleRate * 3 / 2, 0);  // then silence
  const size_t chunk = VoiceRecognizer::kSampleRate / 10;
  for (size_t i = 0; i < samples.size(); i += chunk) {
    const size_t k = std::min(chunk, samples.size() - i);
    const double t = l.clock_s;
    l.clock_s += static_cast<double>(k) / VoiceRecognizer::kSampleRate;
    check(l.rec->feed(samples.data() + i, k, t, speaking), 0, l.clock_s);
  }
  if (l.rec->addressed()) fuzz::bug("an utterance still addressed to the system after 1.5 s of silence");
  l.clock_s += 10;  // nothing heard for a while: a waiting confirmation times out on the next piece
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  try {
    if (data[0] % 2 == 0) {
      const auto path = fuzz::fresh_dir() / "heard.wav";
      fuzz::put(path, std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
      const Pcm pcm = read_wav(path);
      if (pcm.channels < 1 || pcm.samples.size() % static_cast<size_t>(pcm.channels) != 0)
        fuzz::bug("read_wav gave " + std::to_string(pcm.samples.size()) + " samples of " +
                  std::to_string(pcm.channels) + " channels");
      if (voice_available() && pcm.sample_rate == VoiceRecognizer::kSampleRate && pcm.channels == 1)
        hear(pcm.samples, false);
      return 0;
    }
    if (!voice_available()) return 0;
    std::vector<int16_t> samples((size - 2) / 2);
    if (!samples.empty()) std::memcpy(samples.data(), data + 2, samples.size() * 2);
    hear(samples, (data[1] & 1) != 0, (data[1] & 2) != 0 ? (data[1] >> 2) / 10.0 : -1);
  } catch (const Error&) {
  }
  return 0;
}
