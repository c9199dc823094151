// Haptic sinks: Linux force-feedback rumble (evdev) and a log.
#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <cstring>
#include <fcntl.h>
#include <linux/input.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include "t4t/assist/feedback.h"
#include "t4t/core/error.h"

namespace t4t {

namespace {
constexpr size_t kBitsPerLong = sizeof(unsigned long) * 8;
bool test_bit(const unsigned long* bits, int bit) { return (bits[bit / kBitsPerLong] >> (bit % kBitsPerLong)) & 1UL; }

std::string pattern_text(const VibrationPattern& p) {
  std::string s;
  for (const auto& pulse : p)
    s += (s.empty() ? "" : " ") + std::to_string(static_cast<int>(pulse.strength * 100)) + "%x" +
         std::to_string(pulse.on_ms) + "ms/" + std::to_string(pulse.off_ms) + "ms";
  return s;
}
}  // namespace

EvdevRumbleSink::EvdevRumbleSink(const std::string& device_path) : path_(device_path) {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CLOEXEC);
  if (fd_ < 0) {
    const int e = errno;
    throw Error("haptic device '" + path_ + "' does not open: " + std::strerror(e) +
                (e == EACCES ? " (add the user to the 'input' group)" : ""));
  }
  unsigned long ff_bits[FF_MAX / kBitsPerLong + 1] = {};
  if (::ioctl(fd_, EVIOCGBIT(EV_FF, sizeof(ff_bits)), ff_bits) < 0) {
    ::close(fd_);
    fd_ = -1;
    throw Error("haptic device '" + path_ + "' is not an input event device (/dev/input/eventN)");
  }
  if (!test_bit(ff_bits, FF_RUMBLE)) {
    ::close(fd_);
    fd_ = -1;
    throw Error("haptic device '" + path_ + "' has no rumble force feedback (FF_RUMBLE)");
  }
  int n = 1;
  if (::ioctl(fd_, EVIOCGEFFECTS, &n) == 0 && n > 0) max_effects_ = n;
}

EvdevRumbleSink::~EvdevRumbleSink() {
  if (fd_ < 0) return;
  for (int id : effect_ids_) ::ioctl(fd_, EVIOCRMFF, id);
  ::close(fd_);
}

bool EvdevRumbleSink::play(const VibrationPattern& pattern, std::string& error) {
  // The previous pattern's effects are removed; each pulse is one effect whose start delay places it
  // in the rhythm (the kernel plays them; we never sleep here).
  for (int id : effect_ids_) ::ioctl(fd_, EVIOCRMFF, id);
  effect_ids_.clear();
  int delay = 0;
  for (size_t i = 0; i < pattern.size() && static_cast<int>(i) < max_effects_; ++i) {
    const VibrationPulse& p = pattern[i];
    ff_effect e;
    std::memset(&e, 0, sizeof e);
    e.type = FF_RUMBLE;
    e.id = -1;
    const double s = std::min(1.0, std::max(0.0, p.strength));
    e.u.rumble.strong_magnitude = static_cast<uint16_t>(s * 0xFFFF);
    e.u.rumble.weak_magnitude = static_cast<uint16_t>(s * 0x7FFF);
    e.replay.length = static_cast<uint16_t>(std::max(0, p.on_ms));
    e.replay.delay = static_cast<uint16_t>(std::max(0, delay));
    if (::ioctl(fd_, EVIOCSFF, &e) < 0) {
      error = std::string("refused a rumble effect: ") + std::strerror(errno);
      return false;
    }
    effect_ids_.push_back(e.id);
    input_event start;
    std::memset(&start, 0, sizeof start);
    start.type = EV_FF;
    start.code = static_cast<uint16_t>(e.id);
    start.value = 1;
    if (::write(fd_, &start, sizeof start) != static_cast<ssize_t>(sizeof start)) {
      error = std::string("cannot start a rumble: ") + std::strerror(errno);
      return false;
    }
    delay += p.on_ms + p.off_ms;
  }
  return true;
}

void EvdevRumbleSink::vibrate(const VibrationPattern& pattern, const Message&) {
  std::string error = "not open";
  if (fd_ >= 0 && play(pattern, error)) return;
  // Unplugged (ENODEV), or never reopened: the device again under its path, once per pattern.
  if (fd_ >= 0) ::close(fd_);
  fd_ = ::open(path_.c_str(), O_RDWR | O_CLOEXEC);
  effect_ids_.clear();  // the old descriptor's effects went with it
  if (fd_ < 0) throw Error("haptic device '" + path_ + "': " + error + "; it does not open again: " + std::strerror(errno));
  if (!play(pattern, error)) throw Error("haptic device '" + path_ + "': " + error);
  spdlog::info("haptic: '{}' opened again", path_);
}

void LogHapticSink::vibrate(const VibrationPattern& pattern, const Message& message) {
  patterns_.push_back(pattern);
  spdlog::info("vibration at t={:.3f}: {} ({})", message.t, pattern_text(pattern), message.text);
}

std::string find_rumble_device(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return "";
  std::vector<std::string> paths;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().filename().string().rfind("event", 0) == 0) paths.push_back(e.path().string());
  std::sort(paths.begin(), paths.end());
  for (const auto& p : paths) {
    try {
      EvdevRumbleSink probe(p);
      return p;
    } catch (const Error&) {
    }
  }
  return "";
}

std::unique_ptr<HapticSink> make_haptic_sink(const std::string& spec) {
  if (spec.empty() || spec == "off") return nullptr;
  if (spec == "log") return std::make_unique<LogHapticSink>();
  if (spec == "auto") {
    const std::string dev = find_rumble_device();
    if (dev.empty()) return nullptr;
    spdlog::info("haptic: rumble device {}", dev);
    return std::make_unique<EvdevRumbleSink>(dev);
  }
  if (spec.rfind("evdev:", 0) == 0 && spec.size() > 6) return std::make_unique<EvdevRumbleSink>(spec.substr(6));
  throw Error("haptic output '" + spec + "' is not one of: auto, evdev:/dev/input/eventN, log, off");
}

}  // namespace t4t
