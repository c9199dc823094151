// The command queue, the command grammar check, Linux key names and press detection.
#include <algorithm>
#include <iterator>
#include <linux/input-event-codes.h>

#include "t4t/assist/control.h"
#include "t4t/assist/measures.h"
#include "t4t/core/error.h"

namespace t4t {

void CommandQueue::push(ControlCommand c) {
  std::lock_guard<std::mutex> lock(mu_);
  if (queue_.size() >= 256) queue_.pop_front();  // a stuck key must not grow it without bound
  queue_.push_back(std::move(c));
}

std::vector<ControlCommand> CommandQueue::drain() {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<ControlCommand> out(queue_.begin(), queue_.end());
  queue_.clear();
  return out;
}

size_t CommandQueue::size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return queue_.size();
}

void CommandQueue::set_talk(double t, bool held) {
  std::lock_guard<std::mutex> lock(mu_);
  // in time order (two devices' events may cross); the audio is at most seconds behind
  auto at = talk_.end();
  while (at != talk_.begin() && std::prev(at)->first > t) --at;
  talk_.insert(at, {t, held});
  if (talk_.size() > 64) talk_.pop_front();
}

bool CommandQueue::talk_held_at(double t) const { return talk_held_since(t).has_value(); }

std::optional<double> CommandQueue::talk_held_since(double t) const {
  std::lock_guard<std::mutex> lock(mu_);
  bool held = false;
  double since = 0;
  for (const auto& [when, h] : talk_) {  // two talk buttons: held from the first one's down
    if (when > t) break;
    if (h && !held) since = when;
    held = h;
  }
  if (!held) return std::nullopt;
  return since;
}

void CommandQueue::set_input_fault(const std::string& input, InputFault fault, bool active) {
  std::lock_guard<std::mutex> lock(mu_);
  if (active) input_faults_[input].insert(fault);
  else if (auto it = input_faults_.find(input); it != input_faults_.end()) it->second.erase(fault);
}

std::vector<InputFault> CommandQueue::input_faults() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::set<InputFault> all;
  for (const auto& [input, faults] : input_faults_) all.insert(faults.begin(), faults.end());
  return {all.begin(), all.end()};
}

std::string input_fault_name(InputFault f) {
  switch (f) {
    case InputFault::controller_lost: return "controller_lost";
    case InputFault::voice_lost: return "voice_lost";
    case InputFault::microphone_silent: return "microphone_silent";
    case InputFault::talk_button_stuck: return "talk_button_stuck";
  }
  return "unknown";
}

namespace {
std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r\n") - a + 1);
}
bool known_function(const std::string& f) {
  for (const char* n : {"obstacle", "transparency", "walkable", "object"})
    if (f == n) return true;
  return false;
}
std::string class_list() {
  std::string names;
  for (const auto& n : object_names()) names += (names.empty() ? "" : ", ") + n;
  return names;
}
}  // namespace

std::string check_command(const std::string& command) {
  const std::string c = trim(command);
  const auto sp = c.find(' ');
  const std::string verb = c.substr(0, sp), arg = sp == std::string::npos ? "" : trim(c.substr(sp + 1));
  if (c.empty()) return "empty command";
  for (const char* plain : {"mute", "unmute", "repeat", "status", "louder", "quieter", "faster", "slower"})
    if (verb == plain) return arg.empty() ? "" : "'" + verb + "' takes nothing after it";
  if (verb == "on" || verb == "off" || verb == "toggle") {
    if (verb == "toggle" && arg == "mute") return "";
    if (known_function(arg)) return "";
    return "unknown function '" + arg + "'; expected obstacle, transparency, walkable or object" +
           std::string(verb == "toggle" ? " (or mute)" : "");
  }
  if (verb == "search") {
    if (arg == "off" || arg == "next" || find_object_key(arg) >= 0) return "";
    return arg.empty() ? "search needs a class, 'next' or 'off'"
                       : "unknown class '" + arg + "'; expected one of: " + class_list();
  }
  if (verb == "count") {
    if (arg.empty() || arg == "objects" || arg == "all" || find_object_key(arg) >= 0) return "";
    return "unknown class '" + arg + "'; expected one of: " + class_list() + " (or nothing: every object)";
  }
  return "unknown command '" + c +
         "'; expected mute, unmute, on/off/toggle FUNCTION, toggle mute, search CLASS|next|off, count [CLASS], "
         "repeat, status, louder, quieter, faster, slower";
}

// ---------------------------------------------------------------------------------------------
namespace {
struct KeyName {
  const char* name;
  int code;
};
// The keys and buttons of gamepads, presenter clickers, media remotes and keyboards.
constexpr KeyName kKeys[] = {
    {"BTN_SOUTH", BTN_SOUTH}, {"BTN_A", BTN_A},           {"BTN_EAST", BTN_EAST},       {"BTN_B", BTN_B},
    {"BTN_NORTH", BTN_NORTH}, {"BTN_X", BTN_X},           {"BTN_WEST", BTN_WEST},       {"BTN_Y", BTN_Y},
    {"BTN_C", BTN_C},         {"BTN_Z", BTN_Z},           {"BTN_TL", BTN_TL},           {"BTN_TR", BTN_TR},
    {"BTN_TL2", BTN_TL2},     {"BTN_TR2", BTN_TR2},       {"BTN_SELECT", BTN_SELECT},   {"BTN_START", BTN_START},
    {"BTN_MODE", BTN_MODE},   {"BTN_THUMBL", BTN_THUMBL}, {"BTN_THUMBR", BTN_THUMBR},   {"BTN_DPAD_UP", BTN_DPAD_UP},
    {"BTN_DPAD_DOWN", BTN_DPAD_DOWN}, {"BTN_DPAD_LEFT", BTN_DPAD_LEFT}, {"BTN_DPAD_RIGHT", BTN_DPAD_RIGHT},
    {"BTN_LEFT", BTN_LEFT},   {"BTN_RIGHT", BTN_RIGHT},   {"BTN_MIDDLE", BTN_MIDDLE},   {"BTN_0", BTN_0},
    {"BTN_1", BTN_1},         {"BTN_2", BTN_2},           {"BTN_3", BTN_3},             {"BTN_TRIGGER", BTN_TRIGGER},
    {"BTN_THUMB", BTN_THUMB}, {"BTN_THUMB2", BTN_THUMB2}, {"BTN_TOP", BTN_TOP},         {"BTN_TOP2", BTN_TOP2},
    {"KEY_PAGEUP", KEY_PAGEUP}, {"KEY_PAGEDOWN", KEY_PAGEDOWN}, {"KEY_UP", KEY_UP},     {"KEY_DOWN", KEY_DOWN},
    {"KEY_LEFT", KEY_LEFT},   {"KEY_RIGHT", KEY_RIGHT},   {"KEY_ENTER", KEY_ENTER},     {"KEY_SPACE", KEY_SPACE},
    {"KEY_ESC", KEY_ESC},     {"KEY_TAB", KEY_TAB},       {"KEY_BACKSPACE", KEY_BACKSPACE}, {"KEY_DOT", KEY_DOT},
    {"KEY_F5", KEY_F5},       {"KEY_VOLUMEUP", KEY_VOLUMEUP}, {"KEY_VOLUMEDOWN", KEY_VOLUMEDOWN},
    {"KEY_MUTE", KEY_MUTE},   {"KEY_PLAYPAUSE", KEY_PLAYPAUSE}, {"KEY_PLAY", KEY_PLAY}, {"KEY_PAUSE", KEY_PAUSE},
    {"KEY_NEXTSONG", KEY_NEXTSONG}, {"KEY_PREVIOUSSONG", KEY_PREVIOUSSONG}, {"KEY_STOPCD", KEY_STOPCD},
    {"KEY_SELECT", KEY_SELECT}, {"KEY_MENU", KEY_MENU},   {"KEY_BACK", KEY_BACK},       {"KEY_HOME", KEY_HOME},
    {"KEY_A", KEY_A}, {"KEY_B", KEY_B}, {"KEY_C", KEY_C}, {"KEY_D", KEY_D}, {"KEY_E", KEY_E}, {"KEY_F", KEY_F},
    {"KEY_G", KEY_G}, {"KEY_H", KEY_H}, {"KEY_I", KEY_I}, {"KEY_J", KEY_J}, {"KEY_K", KEY_K}, {"KEY_L", KEY_L},
    {"KEY_M", KEY_M}, {"KEY_N", KEY_N}, {"KEY_O", KEY_O}, {"KEY_P", KEY_P}, {"KEY_Q", KEY_Q}, {"KEY_R", KEY_R},
    {"KEY_S", KEY_S}, {"KEY_T", KEY_T}, {"KEY_U", KEY_U}, {"KEY_V", KEY_V}, {"KEY_W", KEY_W}, {"KEY_X", KEY_X},
    {"KEY_Y", KEY_Y}, {"KEY_Z", KEY_Z}, {"KEY_1", KEY_1}, {"KEY_2", KEY_2}, {"KEY_3", KEY_3}, {"KEY_4", KEY_4},
    {"KEY_5", KEY_5}, {"KEY_6", KEY_6}, {"KEY_7", KEY_7}, {"KEY_8", KEY_8}, {"KEY_9", KEY_9}, {"KEY_0", KEY_0}};
}  // namespace

int evdev_key_code(const std::string& name) {
  for (const auto& k : kKeys)
    if (name == k.name) return k.code;
  if (name.rfind("CODE_", 0) == 0 && name.size() > 5 && name.size() <= 8 &&
      std::all_of(name.begin() + 5, name.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    const int code = std::stoi(name.substr(5));
    if (code > 0 && code < KEY_CNT) return code;
  }
  return -1;
}

std::string evdev_key_name(int code) {
  for (const auto& k : kKeys)
    if (k.code == code) return k.name;
  return "CODE_" + std::to_string(code);
}

// ---------------------------------------------------------------------------------------------
PressDetector::PressDetector(double long_s, double double_s, std::function<bool(int)> has_double)
    : long_s_(long_s), double_s_(double_s), has_double_(std::move(has_double)) {}

std::vector<PressDetector::Press> PressDetector::key(double t, int code, int value) {
  std::vector<Press> out = poll(t);
  Key& k = keys_[code];
  if (value == 1 && !k.down) {
    k.second = k.pending_short && t - k.released_t <= double_s_;
    k.pending_short = false;
    k.down = true;
    k.down_t = t;
    k.long_given = false;
  } else if (value == 0 && k.down) {
    k.down = false;
    if (k.ignored) {
      k.ignored = false;
      return out;
    }
    if (k.long_given) return out;
    if (k.second) {
      out.push_back({t, code, "double"});
      k.second = false;
    } else if (has_double_ && has_double_(code)) {
      k.pending_short = true;  // wait: a second press may follow
      k.released_t = t;
    } else {
      out.push_back({t, code, "short"});
    }
  }
  return out;
}

void PressDetector::lost(const std::optional<std::set<int>>& down_now) {
  if (down_now)
    for (int code : *down_now) keys_[code];  // keys held that were never seen: up until now
  for (auto& [code, k] : keys_) {
    const bool held = down_now && down_now->count(code) > 0;
    if (held && k.down) continue;  // the same press, still held
    k = Key{};
    k.ignored = k.down = held;  // held now, its press unknown
  }
}

std::vector<PressDetector::Press> PressDetector::poll(double t) {
  std::vector<Press> out;
  for (auto& [code, k] : keys_) {
    if (k.down && !k.ignored && !k.long_given && t - k.down_t >= long_s_) {
      k.long_given = true;
      k.second = false;
      out.push_back({k.down_t + long_s_, code, "long"});
    }
    if (k.pending_short && !k.down && t - k.released_t > double_s_) {
      k.pending_short = false;
      out.push_back({k.released_t + double_s_, code, "short"});
    }
  }
  return out;
}

}  // namespace t4t
