// The live inputs: the terminal (lines, or single keys on a TTY) and Linux input devices (EV_KEY,
// with short/long/double presses; a recorded file of input_event records replays through the same
// reading code). Each runs on its own thread and pushes into the pipeline's command queue.
#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fcntl.h>
#include <linux/input.h>
#include <optional>
#include <poll.h>
#include <set>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <termios.h>
#include <thread>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include "t4t/assist/control.h"
#include "t4t/core/error.h"

#if __has_include("t4t/assist/voice.h")
#include "t4t/assist/voice.h"
#define T4T_HAVE_VOICE_INPUT 1
#endif

namespace t4t {

namespace {

using Steady = std::chrono::steady_clock;
double seconds_since(Steady::time_point t0) { return std::chrono::duration<double>(Steady::now() - t0).count(); }

// ---------------------------------------------------------------------------------------------
// The terminal: a line per command; on a TTY, single keys (settings.control_keys), and ':' starts a
// typed command that Enter ends. Works under tmux and ssh (a helper beside the walker).
class TerminalInput : public ControlInput {
 public:
  TerminalInput(int fd, std::map<std::string, std::string> keys) : fd_(fd), keys_(std::move(keys)) {}
  ~TerminalInput() override { stop(); }

  void start(CommandQueue& queue, ControlClock clock) override {
    queue_ = &queue;
    clock_ = std::move(clock);
    tty_ = ::isatty(fd_) == 1;
    if (tty_ && ::tcgetattr(fd_, &saved_) == 0) {
      termios raw = saved_;
      raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
      raw.c_cc[VMIN] = 1;
      raw.c_cc[VTIME] = 0;
      restore_ = ::tcsetattr(fd_, TCSANOW, &raw) == 0;
    }
    thread_ = std::thread([this] { loop(); });
  }
  void stop() override {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (restore_) {
      ::tcsetattr(fd_, TCSANOW, &saved_);
      restore_ = false;
    }
  }
  std::string describe() const override { return tty_ ? "terminal keys" : "standard input lines"; }

 private:
  void push(const std::string& command, const std::string& source) {
    queue_->push({clock_(), command, source, ""});
  }
  void line(std::string text, const std::string& source) {
    while (!text.empty() && (text.back() == '\r' || text.back() == ' ')) text.pop_back();
    const auto a = text.find_first_not_of(" \t");
    if (a == std::string::npos || text[a] == '#') return;
    push(text.substr(a), source);
  }
  void loop() {
    std::string pending;
    bool typing = false;  // TTY: after ':' until Enter
    while (!stop_) {
      pollfd p{fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, 100);
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) continue;
      char buf[256];
      const ssize_t n = ::read(fd_, buf, sizeof buf);
      if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
      if (n <= 0) {  // closed
        if (!tty_ && !pending.empty()) line(pending, "stdin");
        return;
      }
      for (ssize_t i = 0; i < n; ++i) {
        const char c = buf[i];
        if (!tty_ || typing) {
          if (c == '\n' || c == '\r') {
            if (typing) echo("\r\n");
            line(pending, tty_ ? "tty" : "stdin");
            pending.clear();
            typing = false;
          } else if (tty_ && (c == 127 || c == 8)) {
            if (!pending.empty()) pending.pop_back(), echo("\b \b");
          } else if (pending.size() < 512) {
            pending += c;
            if (tty_) echo(std::string(1, c));
          }
          continue;
        }
        if (c == ':') {
          typing = true;
          echo(":");
          continue;
        }
        if (static_cast<unsigned char>(c) < 32 || c == 127) continue;  // control keys: nothing
        const auto it = keys_.find(std::string(1, c));
        if (it != keys_.end()) push(it->second, "tty");
        else queue_->push({clock_(), "", "tty", std::string("key ") + c + " has no command"});
      }
    }
  }
  void echo(const std::string& s) {
    if (::write(STDERR_FILENO, s.data(), s.size()) < 0) {
    }
  }

  int fd_;
  std::map<std::string, std::string> keys_;
  CommandQueue* queue_ = nullptr;
  ControlClock clock_;
  bool tty_ = false, restore_ = false;
  termios saved_{};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// ---------------------------------------------------------------------------------------------
// A Linux input device (gamepad, clicker, media remote, keyboard): EV_KEY events, mapped by key name
// and press kind. A regular file of struct input_event records stands for a device in tests: it is
// replayed at its records' own times through the same code. Unplugged (ENODEV, or the file gone):
// "controller lost" is said once, and the device is reopened when it comes back ("controller back").
class EvdevInput : public ControlInput {
 public:
  EvdevInput(std::string path, const AssistSettings& s)
      : path_(std::move(path)), long_s_(s.control_long_press_s), double_s_(s.control_double_press_s) {
    for (const auto& [key, command] : s.control_buttons) {
      const auto slash = key.find('/');
      const int code = evdev_key_code(key.substr(0, slash));
      if (code < 0) continue;
      if (command == kTalkButton) talk_codes_.insert(code);  // held, not pressed: push-to-talk
      else map_[code][key.substr(slash + 1)] = command;
    }
  }
  ~EvdevInput() override { stop(); }

  void start(CommandQueue& queue, ControlClock clock) override {
    queue_ = &queue;
    clock_ = std::move(clock);
    thread_ = std::thread([this] { loop(); });
  }
  void stop() override {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  std::string describe() const override { return "input device '" + path_ + "'"; }

  // A recording read by read_events on its own clock: no waiting, the commands' times are the
  // recording's (replay_input_events).
  void replay(CommandQueue& queue) {
    queue_ = &queue;
    virtual_clock_ = true;
    clock_ = [this] { return virtual_now_; };
    const int fd = ::open(path_.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) throw Error("input recording '" + path_ + "' does not open: " + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd);
      throw Error("input recording '" + path_ + "': expected a regular file of input_event records");
    }
    read_events(fd, true, st);
    ::close(fd);
    if (talking_) talk(false, virtual_now_);
  }

 private:
  void say(const std::string& text) { queue_->push({clock_(), "", "evdev", text}); }
  // the input fault `status` says while the device is away
  void controller_lost(bool lost) { queue_->set_input_fault("evdev:" + path_, InputFault::controller_lost, lost); }
  void pressed(const PressDetector::Press& p) {
    if (virtual_clock_) virtual_now_ = std::max(virtual_now_, p.t);  // a replay: the press's own time
    const auto it = map_.find(p.code);
    if (it == map_.end()) return;  // a key without a command: nothing
    const auto c = it->second.find(p.kind);
    if (c == it->second.end()) {
      // e.g. a long press of a key that has only a short command: take it as its short one
      const auto s = it->second.find("short");
      if (p.kind == "double" || s == it->second.end()) return;
      queue_->push({clock_(), s->second, "evdev", ""});
      return;
    }
    queue_->push({clock_(), c->second, "evdev", ""});
  }
  // The talk button down or up (event time t: a replay's own time; live, the pipeline's clock now).
  void talk(bool held, double t) {
    if (virtual_clock_) virtual_now_ = std::max(virtual_now_, t);
    talking_ = held;
    queue_->set_talk(clock_(), held);
  }
  static bool same_file(const struct stat& a, const struct stat& b) { return a.st_dev == b.st_dev && a.st_ino == b.st_ino; }

  void loop() {
    bool ever_open = false, lost_said = false;
    while (!stop_) {
      const int fd = ::open(path_.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
      if (fd < 0) {
        if (!ever_open) spdlog::warn("control: input device '{}' does not open: {}", path_, std::strerror(errno));
        if (ever_open && !lost_said) say("controller lost"), lost_said = true;
        if (!ever_open && !lost_said) say("controller not found"), lost_said = true;
        controller_lost(true);
        sleep_for(0.5);
        continue;
      }
      if (lost_said) say(ever_open ? "controller back" : "controller found");
      controller_lost(false);
      lost_said = false;
      ever_open = true;
      struct stat st {};
      ::fstat(fd, &st);
      const bool recorded = S_ISREG(st.st_mode);
      if (!recorded) {
        int clk = CLOCK_MONOTONIC;
        ::ioctl(fd, EVIOCSCLOCKID, &clk);  // event times on the monotonic clock
      }
      read_events(fd, recorded, st);
      ::close(fd);
      if (talking_) talk(false, 0);  // unplugged with the talk button held: not listening on and on
      if (!stop_ && !lost_said) say("controller lost"), lost_said = true;
      if (!stop_) controller_lost(true);
    }
  }

  // Reads until the device goes away (or stop); returns then.
  void read_events(int fd, bool recorded, const struct stat& opened) {
    PressDetector detector(long_s_, double_s_, [this](int code) {
      const auto it = map_.find(code);
      return it != map_.end() && it->second.count("double") > 0;
    });
    const Steady::time_point opened_at = Steady::now();
    std::optional<double> first_t;
    auto now = [&]() -> double {
      if (virtual_clock_) return virtual_now_;
      if (recorded) return seconds_since(opened_at);
      timespec ts{};
      clock_gettime(CLOCK_MONOTONIC, &ts);
      return ts.tv_sec + ts.tv_nsec * 1e-9;
    };
    bool dropping = false;  // after SYN_DROPPED, until its SYN_REPORT
    while (!stop_) {
      for (const auto& p : detector.poll(now())) pressed(p);
      input_event ev{};
      const ssize_t n = ::read(fd, &ev, sizeof ev);
      if (n == static_cast<ssize_t>(sizeof ev)) {
        double t = ev.input_event_sec + ev.input_event_usec * 1e-6;
        if (recorded) {
          if (!first_t) first_t = t;
          t -= *first_t;
          if (virtual_clock_ && t > virtual_now_) {  // the recording's clock moves on to t
            for (const auto& p : detector.poll(t)) pressed(p);
            virtual_now_ = t;
          }
          while (!stop_ && now() < t) {  // a recording: released at its own time
            for (const auto& p : detector.poll(now())) pressed(p);
            sleep_for(std::min(0.01, t - now()));
          }
        }
        if (ev.type == EV_SYN && ev.code == SYN_DROPPED) {  // the kernel's queue overflowed: events lost
          dropping = true;
          continue;
        }
        if (dropping) {  // up to and including the next SYN_REPORT, then the device's state as it is now
          if (ev.type == EV_SYN && ev.code == SYN_REPORT) dropping = false, resync(fd, recorded, t, detector);
          continue;
        }
        if (ev.type == EV_KEY && talk_codes_.count(ev.code) > 0) {
          if (ev.value != 2) talk(ev.value == 1, t);  // 2: autorepeat while held
        } else if (ev.type == EV_KEY) {
          for (const auto& p : detector.key(t, ev.code, ev.value)) pressed(p);
        }
        continue;
      }
      if (n < 0 && errno != EAGAIN && errno != EINTR) return;  // ENODEV: unplugged
      if (n > 0) return;                                         // a torn record: not an event device
      if (virtual_clock_) {  // the end of the recording: what is still due, then done
        for (const auto& p : detector.poll(virtual_now_ + long_s_ + double_s_ + 1)) pressed(p);
        return;
      }
      if (recorded) {
        // the end of a recording: it is "plugged in" while its file is there
        struct stat now_st {};
        if (::stat(path_.c_str(), &now_st) != 0 || !same_file(now_st, opened)) return;
        sleep_for(0.05);
        continue;
      }
      pollfd p{fd, POLLIN, 0};
      ::poll(&p, 1, 50);
      if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) return;
    }
  }
  // After lost events: the keys held now (EVIOCGKEY; a recording has no state: none), so that a
  // press whose release was lost is not taken for a long one, nor the talk button held on and on.
  void resync(int fd, bool recorded, double t, PressDetector& detector) {
    std::optional<std::set<int>> down;
    std::array<unsigned char, KEY_MAX / 8 + 1> bits{};
    if (!recorded && ::ioctl(fd, EVIOCGKEY(bits.size()), bits.data()) >= 0) {
      down.emplace();
      for (int c = 0; c <= KEY_MAX; ++c)
        if (bits[static_cast<size_t>(c / 8)] & (1u << (c % 8))) down->insert(c);
    }
    spdlog::warn("control: '{}' lost input events (its queue overflowed); presses in progress give nothing", path_);
    detector.lost(down);
    bool talk_down = false;
    if (down)
      for (int c : talk_codes_) talk_down = talk_down || down->count(c) > 0;
    if (talking_ != talk_down) talk(talk_down, t);
  }
  static void sleep_for(double s) {
    if (s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(s));
  }

  std::string path_;
  double long_s_, double_s_;
  std::map<int, std::map<std::string, std::string>> map_;  // code -> press kind -> command
  std::set<int> talk_codes_;                                 // buttons mapped to "talk"
  bool talking_ = false;                                     // a talk button is held
  CommandQueue* queue_ = nullptr;
  ControlClock clock_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  bool virtual_clock_ = false;  // replay(): the recording's time, not the wall clock
  double virtual_now_ = 0;
};

}  // namespace

void replay_input_events(const std::string& path, const AssistSettings& settings, CommandQueue& queue) {
  EvdevInput(path, settings).replay(queue);
}

std::unique_ptr<ControlInput> make_control_input(const std::string& spec, const AssistSettings& settings) {
  if (spec == "stdin") return std::make_unique<TerminalInput>(STDIN_FILENO, settings.control_keys);
  if (spec.rfind("evdev:", 0) == 0 && spec.size() > 6) return std::make_unique<EvdevInput>(spec.substr(6), settings);
  if (spec == "voice" || spec.rfind("voice:", 0) == 0) {
#ifdef T4T_HAVE_VOICE_INPUT
    return make_voice_input(spec == "voice" ? "alsa" : spec.substr(6), settings.voice);
#else
    throw Error("--control " + spec + ": this build has no voice input");
#endif
  }
  throw Error("--control: '" + spec + "' is not an input; expected stdin, evdev:/dev/input/eventN or voice[:FILE.wav|alsa[:DEVICE]]");
}

}  // namespace t4t
