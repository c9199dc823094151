// PCM and WAV files, espeak-ng speech synthesis, and where the sound goes (device or WAV files).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <optional>
#include <cstring>
#include <deque>
#include <mutex>
#include <thread>

#include <signal.h>

#include <spdlog/spdlog.h>

#include "assist/feedback/process.h"
#include "t4t/assist/feedback.h"
#include "t4t/core/error.h"
#include "t4t/core/fs.h"

#ifdef T4T_HAVE_ESPEAK_NG
#include <espeak-ng/speak_lib.h>
#endif

namespace t4t {

double Pcm::duration_s() const {
  if (sample_rate <= 0 || channels <= 0) return 0;
  return static_cast<double>(samples.size()) / channels / sample_rate;
}

namespace {
void put_u32(std::string& s, uint32_t v) {
  for (int i = 0; i < 4; ++i) s += static_cast<char>((v >> (8 * i)) & 0xff);
}
void put_u16(std::string& s, uint16_t v) {
  s += static_cast<char>(v & 0xff);
  s += static_cast<char>(v >> 8);
}
uint32_t get_u32(const std::string& s, size_t at) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<uint8_t>(s[at + i]);
  return v;
}
uint16_t get_u16(const std::string& s, size_t at) {
  return static_cast<uint16_t>(static_cast<uint8_t>(s[at]) | (static_cast<uint8_t>(s[at + 1]) << 8));
}

std::string wav_bytes(const Pcm& pcm) {
  const uint32_t data_bytes = static_cast<uint32_t>(pcm.samples.size() * 2);
  std::string s;
  s.reserve(44 + data_bytes);
  s += "RIFF";
  put_u32(s, 36 + data_bytes);
  s += "WAVEfmt ";
  put_u32(s, 16);
  put_u16(s, 1);  // PCM
  put_u16(s, static_cast<uint16_t>(pcm.channels));
  put_u32(s, static_cast<uint32_t>(pcm.sample_rate));
  put_u32(s, static_cast<uint32_t>(pcm.sample_rate * pcm.channels * 2));
  put_u16(s, static_cast<uint16_t>(pcm.channels * 2));
  put_u16(s, 16);
  s += "data";
  put_u32(s, data_bytes);
  for (int16_t v : pcm.samples) put_u16(s, static_cast<uint16_t>(v));
  return s;
}

// One sample of the data chunk as 16 bits: PCM of 8 (unsigned), 24 or 32 bits, or IEEE float of 32
// or 64 bits (clamped to [-1, 1]; NaN is silence). (16-bit PCM is copied as it is.)
int16_t sample_to_16(const char* p, int bits, bool is_float) {
  auto clamp16 = [](double v) {
    return static_cast<int16_t>(std::lround(std::clamp(v, -32768.0, 32767.0)));
  };
  if (is_float) {
    double v = 0;
    if (bits == 32) {
      float f;
      std::memcpy(&f, p, 4);
      v = f;
    } else {
      std::memcpy(&v, p, 8);
    }
    if (!std::isfinite(v)) return std::isnan(v) ? 0 : (v > 0 ? 32767 : -32768);
    return clamp16(std::clamp(v, -1.0, 1.0) * 32767.0);
  }
  const auto* u = reinterpret_cast<const uint8_t*>(p);
  switch (bits) {
    case 8: return static_cast<int16_t>((static_cast<int>(u[0]) - 128) * 256);
    case 24: {
      const int32_t v = static_cast<int32_t>((static_cast<uint32_t>(u[0]) << 8) | (static_cast<uint32_t>(u[1]) << 16) |
                                             (static_cast<uint32_t>(u[2]) << 24)) >> 8;
      return clamp16(v / 256.0);
    }
    default: {
      int32_t v;
      std::memcpy(&v, p, 4);
      return clamp16(v / 65536.0);
    }
  }
}

// Lenient about the data size: espeak-ng --stdout streams with a placeholder size. PCM of 8, 16, 24
// or 32 bits and float of 32 or 64 (also as WAVE_FORMAT_EXTENSIBLE) are read as 16 bits.
Pcm parse_wav(const std::string& s, const std::string& origin) {
  if (s.size() < 12 || s.compare(0, 4, "RIFF") != 0 || s.compare(8, 4, "WAVE") != 0)
    throw Error(origin + ": not a WAV file");
  Pcm pcm;
  bool have_fmt = false, is_float = false;
  int bits = 16;
  size_t at = 12;
  while (at + 8 <= s.size()) {
    const std::string id = s.substr(at, 4);
    const uint32_t size = get_u32(s, at + 4);
    const size_t body = at + 8;
    if (id == "fmt ") {
      if (body + 16 > s.size()) break;
      uint16_t format = get_u16(s, body);
      bits = get_u16(s, body + 14);
      if (format == 0xFFFE) {  // WAVE_FORMAT_EXTENSIBLE: the format is the sub-format GUID's first two bytes
        if (size < 40 || body + 40 > s.size())
          throw Error(origin + ": an extensible 'fmt ' chunk of " + std::to_string(size) + " bytes; expected 40");
        format = get_u16(s, body + 24);
      }
      is_float = format == 3;
      const bool pcm_ok = format == 1 && (bits == 8 || bits == 16 || bits == 24 || bits == 32);
      const bool float_ok = is_float && (bits == 32 || bits == 64);
      if (!pcm_ok && !float_ok)
        throw Error(origin + ": WAV sample format " + std::to_string(format) + " with " + std::to_string(bits) +
                    " bits; expected PCM of 8, 16, 24 or 32 bits, or float of 32 or 64 bits");
      const uint16_t channels = get_u16(s, body + 2);
      const uint32_t rate = get_u32(s, body + 4);
      if (channels < 1 || channels > 32)
        throw Error(origin + ": " + std::to_string(channels) + " channels; expected 1 to 32");
      if (rate < 1 || rate > 768000)
        throw Error(origin + ": a sample rate of " + std::to_string(rate) + " Hz; expected 1 to 768000");
      pcm.channels = channels;
      pcm.sample_rate = static_cast<int>(rate);
      have_fmt = true;
    } else if (id == "data") {
      if (!have_fmt) break;
      const size_t width = static_cast<size_t>(bits / 8);
      const size_t frame = width * static_cast<size_t>(pcm.channels);  // a torn last frame is dropped
      const size_t n = std::min<size_t>(size, s.size() - body) / frame * pcm.channels;
      pcm.samples.resize(n);
      if (bits == 16 && !is_float) {
        std::memcpy(pcm.samples.data(), s.data() + body, n * 2);  // little-endian host (x86, arm)
      } else {
        for (size_t i = 0; i < n; ++i) pcm.samples[i] = sample_to_16(s.data() + body + i * width, bits, is_float);
      }
      return pcm;
    }
    at = body + size + (size & 1);
  }
  throw Error(origin + ": WAV file without a 'fmt ' and a 'data' chunk");
}

// ---------------------------------------------------------------------------------------------
#ifdef T4T_HAVE_ESPEAK_NG
// libespeak-ng is one global synthesiser: initialise once, synthesise under a lock.
std::mutex& espeak_mutex() {
  static std::mutex m;
  return m;
}
int espeak_callback(short* wav, int numsamples, espeak_EVENT* events) {
  auto* buffer = static_cast<std::vector<int16_t>*>(events ? events->user_data : nullptr);
  if (buffer && wav && numsamples > 0) buffer->insert(buffer->end(), wav, wav + numsamples);
  return 0;  // continue
}
int espeak_sample_rate() {
  static int rate = [] {
    const int r = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr, espeakINITIALIZE_DONT_EXIT);
    if (r > 0) espeak_SetSynthCallback(espeak_callback);
    return r;
  }();
  return rate;
}
#endif
}  // namespace

void write_wav(const std::filesystem::path& path, const Pcm& pcm) { write_file_atomically(path, wav_bytes(pcm)); }

Pcm read_wav(const std::filesystem::path& path) { return parse_wav(read_file(path), "'" + path.string() + "'"); }

SpeechSynth::SpeechSynth(std::string voice, int rate_wpm) : voice_(std::move(voice)), rate_wpm_(rate_wpm) {
#ifdef T4T_HAVE_ESPEAK_NG
  std::lock_guard<std::mutex> lock(espeak_mutex());
  if (espeak_sample_rate() > 0) {
    if (espeak_SetVoiceByName(voice_.c_str()) != EE_OK)
      throw Error("espeak-ng has no voice '" + voice_ + "' (see `espeak-ng --voices`)");
    return;
  }
#endif
  if (!detail::program_on_path("espeak-ng"))
    throw Error("speech needs espeak-ng: neither its library nor the espeak-ng program works here "
                "(install espeak-ng, or use --speech off)");
}

std::string SpeechSynth::backend() {
#ifdef T4T_HAVE_ESPEAK_NG
  std::lock_guard<std::mutex> lock(espeak_mutex());
  if (espeak_sample_rate() > 0) return "libespeak-ng";
#endif
  return "espeak-ng program";
}

Pcm SpeechSynth::synthesize(const std::string& text) {
#ifdef T4T_HAVE_ESPEAK_NG
  {
    std::lock_guard<std::mutex> lock(espeak_mutex());
    const int rate = espeak_sample_rate();
    if (rate > 0) {
      Pcm pcm;
      pcm.sample_rate = rate;
      pcm.channels = 1;
      espeak_SetVoiceByName(voice_.c_str());
      espeak_SetParameter(espeakRATE, rate_wpm_, 0);
      const espeak_ERROR err = espeak_Synth(text.c_str(), text.size() + 1, 0, POS_CHARACTER, 0, espeakCHARS_UTF8,
                                            nullptr, &pcm.samples);
      espeak_Synchronize();
      if (err != EE_OK) throw Error("espeak-ng could not speak '" + text + "' (error " + std::to_string(err) + ")");
      return pcm;
    }
  }
#endif
  const std::string wav = detail::run_capture_stdout(
      {"espeak-ng", "-v", voice_, "-s", std::to_string(rate_wpm_), "--stdout", "--", text});
  return parse_wav(wav, "espeak-ng output");
}

// ---------------------------------------------------------------------------------------------
namespace {

class WavDirOut : public AudioOut {
 public:
  explicit WavDirOut(fs::path dir) : dir_(std::move(dir)) { ensure_directory(dir_); }
  std::string play(const Pcm& pcm, const std::string& name) override {
    const fs::path p = dir_ / (name + ".wav");
    write_wav(p, pcm);
    last_path_ = p;
    last_ = pcm;
    return p.string();
  }
  // The file keeps what the walker heard: a sound cut short is rewritten to its played part.
  void stop(double played_s) override {
    if (last_path_.empty()) return;
    const size_t frames = static_cast<size_t>(std::max(0.0, played_s) * last_.sample_rate);
    const size_t keep = std::min(last_.samples.size(), frames * static_cast<size_t>(std::max(1, last_.channels)));
    if (keep < last_.samples.size()) {
      last_.samples.resize(keep);
      write_wav(last_path_, last_);
    }
    last_path_.clear();
  }
  std::string describe() const override { return "WAV files in '" + dir_.string() + "'"; }

 private:
  fs::path dir_, last_path_;
  Pcm last_;
};

bool audio_device_present() {
  std::error_code ec;
  if (std::getenv("PULSE_SERVER")) return true;
  if (const char* xdg = std::getenv("XDG_RUNTIME_DIR"))
    if (fs::exists(fs::path(xdg) / "pulse" / "native", ec) || fs::exists(fs::path(xdg) / "pipewire-0", ec)) return true;
  return fs::is_directory("/dev/snd", ec) && !fs::is_empty("/dev/snd", ec);
}

// Plays through a player program (PulseAudio/PipeWire paplay, ALSA aplay or sox's play) on a worker
// thread, so the assistance loop never waits for a sound to end. The audio track decides when a
// sound starts; a new sound or stop() cuts the one in progress (the player is killed).
class DeviceOut : public AudioOut {
 public:
  DeviceOut() {
    if (!audio_device_present())
      throw Error("no audio device found (no /dev/snd, no PulseAudio/PipeWire); use wav:DIR to write WAV files, or off");
    for (const char* p : {"paplay", "aplay", "play"})
      if (detail::program_on_path(p)) { player_ = p; break; }
    if (player_.empty())
      throw Error("no audio player program found (paplay, aplay or sox's play); use wav:DIR or off");
    worker_ = std::thread([this] { loop(); });
  }
  ~DeviceOut() override {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
      next_.reset();
    }
    kill_current();
    cv_.notify_all();
    worker_.join();
  }
  std::string play(const Pcm& pcm, const std::string&) override {
    kill_current();
    {
      std::lock_guard<std::mutex> lock(mu_);
      next_ = pcm;
    }
    cv_.notify_one();
    return "";
  }
  void stop(double) override {
    {
      std::lock_guard<std::mutex> lock(mu_);
      next_.reset();
    }
    kill_current();
  }
  std::string take_error() override {
    std::lock_guard<std::mutex> lock(mu_);
    std::string e;
    e.swap(error_);
    return e;
  }
  std::string describe() const override { return "audio device (" + player_ + ")"; }

 private:
  void kill_current() {
    const int pid = pid_.load();
    if (pid > 0) ::kill(pid, SIGTERM);
  }
  void loop() {
    for (;;) {
      Pcm pcm;
      {
        std::unique_lock<std::mutex> lock(mu_);
        cv_.wait(lock, [this] { return stop_ || next_.has_value(); });
        if (stop_) return;
        pcm = std::move(*next_);
        next_.reset();
      }
      const std::string rate = std::to_string(pcm.sample_rate), ch = std::to_string(pcm.channels);
      std::vector<std::string> argv;
      if (player_ == "paplay") argv = {"paplay", "--raw", "--format=s16le", "--rate=" + rate, "--channels=" + ch};
      else if (player_ == "aplay") argv = {"aplay", "-q", "-t", "raw", "-f", "S16_LE", "-r", rate, "-c", ch};
      else argv = {"play", "-q", "-t", "raw", "-r", rate, "-e", "signed", "-b", "16", "-c", ch, "-"};
      const std::string bytes(reinterpret_cast<const char*>(pcm.samples.data()), pcm.samples.size() * 2);
      const int rc = detail::run_with_stdin(argv, bytes, &pid_);
      if (rc != 0 && rc != 128 + SIGTERM && rc != -SIGTERM) {
        spdlog::warn("audio: '{}' could not play a sound (status {})", player_, rc);
        std::lock_guard<std::mutex> lock(mu_);
        error_ = "the audio player '" + player_ + "' failed (status " + std::to_string(rc) + ")";
      }
    }
  }
  std::string player_;
  std::thread worker_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::optional<Pcm> next_;
  std::atomic<int> pid_{0};
  std::string error_;
  bool stop_ = false;
};

}  // namespace

bool audio_output_available() {
  if (!audio_device_present()) return false;
  for (const char* p : {"paplay", "aplay", "play"})
    if (detail::program_on_path(p)) return true;
  return false;
}

std::unique_ptr<AudioOut> make_audio_out(const std::string& spec) {
  if (spec.empty() || spec == "off") return nullptr;
  if (spec == "audio") return std::make_unique<DeviceOut>();
  if (spec.rfind("wav:", 0) == 0 && spec.size() > 4) return std::make_unique<WavDirOut>(spec.substr(4));
  throw Error("audio output '" + spec + "' is not one of: audio, wav:DIR, off");
}

}  // namespace t4t
