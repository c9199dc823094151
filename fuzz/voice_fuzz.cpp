// libFuzzer target: what the voice input reads. The first byte picks what the rest is:
//   even  a whole WAV file, through the reader and the recogniser (listen_wav: the same reading and
//         decoding as `--control voice:FILE.wav` and `t4t listen`)
//   odd   raw 16 kHz mono samples (after a second byte whose low bit holds push-to-talk down) fed to
//         the recogniser in 100 ms pieces, as the WAV and microphone inputs feed it
// Each ends in events or a t4t::Error; every command it gives is one the engine knows.
#include <cmath>
#include <algorithm>
#include <cstring>
#include <vector>

#include "fuzz_util.h"
#include "t4t/assist/control.h"
#include "t4t/assist/voice.h"
#include "t4t/core/error.h"

using namespace t4t;

namespace {
void check(const std::vector<VoiceEvent>& events) {
  for (const auto& e : events) {
    if (!std::isfinite(e.t) || e.t < 0) fuzz::bug("a voice event at time " + std::to_string(e.t));
    if (!e.command.empty()) (void)check_command(e.command);  // throws on a command the engine does not know
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2 || !voice_available()) return 0;
  try {
    if (data[0] % 2 == 0) {
      const auto path = fuzz::fresh_dir() / "heard.wav";
      fuzz::put(path, std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
      check(listen_wav(path.string(), VoiceSettings{}));
      return 0;
    }
    VoiceSettings settings;
    settings.push_to_talk = (data[1] & 1) != 0;
    VoiceRecognizer rec(settings);
    if (settings.push_to_talk) rec.set_push_to_talk(true);
    std::vector<int16_t> samples((size - 2) / 2);
    if (!samples.empty()) std::memcpy(samples.data(), data + 2, samples.size() * 2);
    const size_t chunk = VoiceRecognizer::kSampleRate / 10;
    for (size_t i = 0; i < samples.size(); i += chunk) {
      const size_t k = std::min(chunk, samples.size() - i);
      check(rec.feed(samples.data() + i, k, static_cast<double>(i) / VoiceRecognizer::kSampleRate));
    }
    check(rec.finish(static_cast<double>(samples.size()) / VoiceRecognizer::kSampleRate));
  } catch (const Error&) {
  }
  return 0;
}
