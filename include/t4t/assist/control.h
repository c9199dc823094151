#pragma once
// Live control of a running `t4t assist`: the wearer's commands from the terminal (lines and single
// keys), the buttons of a Linux input device (gamepad, clicker, media remote) and the voice, all
// feeding one CommandQueue that the pipeline drains between frames (a command takes effect within
// one frame of its arrival). Every command is acknowledged at once (earcon + word, "muted" an earcon
// only) and logged {"t", "command", "source"}; one that cannot be applied is answered, not ignored.
//
// Commands (the words of the --commands file, without the time):
//   mute | unmute | on FUNCTION | off FUNCTION | search CLASS | search off | count [CLASS]
//   repeat (the last message again) | status (what is on, muted, search target, camera and depth)
//   louder | quieter (speech and tone volume) | faster | slower (speech rate)
//   toggle mute | toggle FUNCTION | search next (cycle the search target through the object classes)
#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "t4t/assist/settings.h"

namespace t4t {

struct ControlCommand {
  double t = 0;             // arrival, on the pipeline's clock
  std::string command;      // e.g. "mute", "search chair", "off transparency"
  std::string source;       // stdin | tty | evdev | voice | file | web
  // A prompt instead of a command: text the system must say (a voice confirmation question,
  // "controller lost"). Empty for a command.
  std::string say;
};

// What keeps an input from taking commands now: said once by the input when it happens, and by
// `status` for as long as it lasts.
enum class InputFault {
  controller_lost,    // an input device unplugged, or not there at the start
  voice_lost,         // the microphone's stream ended or failed
  microphone_silent,  // the microphone gives digital silence (muted, dead)
  talk_button_stuck,  // the talk button held past control.voice.push_to_talk_max_s
};
std::string input_fault_name(InputFault f);  // "controller_lost", ...

// Thread-safe: inputs push from their own threads, the pipeline drains. It also carries the
// push-to-talk button between the inputs: a button mapped to "talk" (held while speaking) sets it,
// the voice input (control.voice.push_to_talk) listens while it is held.
class CommandQueue {
 public:
  void push(ControlCommand c);
  std::vector<ControlCommand> drain();
  size_t size() const;

  // The talk button went down (held) or up at time t, on the pipeline's clock.
  void set_talk(double t, bool held);
  // Whether the talk button was held at time t (false before its first press).
  bool talk_held_at(double t) const;
  // Since when the talk button held at time t has been held; none when it was up at t.
  std::optional<double> talk_held_since(double t) const;

  // An input's fault began (active) or ended; `input` names the input ("evdev:PATH", "voice").
  void set_input_fault(const std::string& input, InputFault fault, bool active);
  // The faults of every input now, each once, in the enum's order.
  std::vector<InputFault> input_faults() const;

 private:
  mutable std::mutex mu_;
  std::map<std::string, std::set<InputFault>> input_faults_;
  std::deque<ControlCommand> queue_;
  std::deque<std::pair<double, bool>> talk_;  // the button's last changes, in time order
};

// The pipeline's clock, for stamping arrivals.
using ControlClock = std::function<double()>;

// One live input. start() runs it on its own thread until stop() (or its end: a WAV file read to
// its end, stdin closed); it never throws from the thread (an error becomes a prompt and a log).
class ControlInput {
 public:
  virtual ~ControlInput() = default;
  virtual void start(CommandQueue& queue, ControlClock clock) = 0;
  virtual void stop() = 0;
  virtual std::string describe() const = 0;
};

// A button's command that is not an engine command: "talk", the push-to-talk button (held while
// speaking; control.voice.push_to_talk). Mapped alone (BTN_TR2: talk), never as a short, long or
// double press of a key that has other commands, and not a terminal key (a terminal cannot tell
// that a key is held).
inline constexpr const char* kTalkButton = "talk";

// Whether `command` is a command the engine knows (syntax and names): "" if so, else the answer to
// give ("unknown class 'chiar'; say a class like chair").
std::string check_command(const std::string& command);

// Linux input key names (linux/input-event-codes.h: BTN_SOUTH, KEY_PAGEDOWN, ..., or CODE_N) and back.
int evdev_key_code(const std::string& name);  // -1: unknown
std::string evdev_key_name(int code);         // "CODE_N" for one without a name here

// Short, long and double presses from key down/up events (pure logic over the events' own times).
// A long press is given as soon as the key has been held long_s; a short one at the release, or,
// when the key also has a double-press command, once double_s has passed without a second press.
class PressDetector {
 public:
  struct Press {
    double t = 0;
    int code = 0;
    std::string kind;  // short | long | double
  };
  PressDetector(double long_s, double double_s, std::function<bool(int code)> has_double);
  // value: 1 down, 0 up, 2 autorepeat (ignored).
  std::vector<Press> key(double t, int code, int value);
  std::vector<Press> poll(double t);  // presses that are due by time t (long holds, single presses)
  // Events were lost (the device's queue overflowed: SYN_DROPPED), so what happened meanwhile is
  // unknown, and a press is given only on what was seen. A key still held (in `down_now`, the
  // device's state read after the loss) goes on as it was; any other press in progress, or waiting
  // for a second one, gives nothing, since its release or second press may be among the lost; a key
  // found held that was not known to be down gives nothing until it is let go. `down_now` unknown (a
  // recording has no state to read): every key as if let go.
  void lost(const std::optional<std::set<int>>& down_now);

 private:
  struct Key {
    bool ignored = false;  // found held after a loss: its press is not known, so it gives nothing
    bool down = false;
    double down_t = 0;
    bool long_given = false;
    bool pending_short = false;  // released once, waiting for a second press
    double released_t = 0;
    bool second = false;  // this press is the second of a pair
  };
  double long_s_, double_s_;
  std::function<bool(int)> has_double_;
  std::map<int, Key> keys_;
};

// The live inputs:
//   "stdin"                 lines of commands; on a terminal, single keys (settings.control_keys;
//                           ':' then a command and Enter types a whole command)
//   "evdev:PATH"            EV_KEY events of an input device (settings.control_buttons); PATH may be a
//                           recorded file of struct input_event records, replayed at its own times.
//                           Unplugged: "controller lost" is said once, it is reopened when it returns.
//   "voice[:FILE.wav|alsa[:DEVICE]]"  offline speech recognition (t4t/assist/voice.h)
// Throws t4t::Error naming the spec on anything else.
std::unique_ptr<ControlInput> make_control_input(const std::string& spec, const AssistSettings& settings);

// A recorded file of struct input_event records read by the "evdev:" input's own code, on the
// recording's clock instead of the wall clock (no waiting; the commands carry the recording's times,
// from 0 at its first record): tests and fuzzing. Throws t4t::Error when PATH is not a regular file.
void replay_input_events(const std::string& path, const AssistSettings& settings, CommandQueue& queue);

}  // namespace t4t
