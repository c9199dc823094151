// Every word the walker hears is made here: the messages (from the decision engine's typed
// decisions), the fault announcements, the answers to commands and the status report.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "t4t/assist/feedback.h"

namespace t4t {

namespace {
std::string plural(const std::string& name, int n) {
  if (n == 1) return name;
  if (name == "jar or tank") return "jars or tanks";
  if (name == "shelf") return "shelves";
  if (name == "clutter") return name;
  const char last = name.empty() ? ' ' : name.back();
  if (last == 's' || last == 'x') return name + "es";
  return name + "s";
}
}  // namespace

std::string format_distance(double metres) {
  const double r = std::round(metres * 10.0) / 10.0;
  char buf[48];
  if (!std::isfinite(r)) return "unknown distance";
  if (std::fabs(r - std::round(r)) < 1e-9) {
    const long v = std::lround(r);
    std::snprintf(buf, sizeof buf, "%ld %s", v, v == 1 ? "metre" : "metres");
  } else {
    std::snprintf(buf, sizeof buf, "%.1f metres", r);
  }
  return buf;
}

std::string message_text(const Message& m, const AssistSettings& s) {
  switch (m.function) {
    case AssistFunction::obstacle:
      return m.distance_m ? "obstacle, " + format_distance(*m.distance_m) : "obstacle";
    case AssistFunction::transparency:
      return m.class_name;
    case AssistFunction::count: {
      std::string text;
      for (const auto& [name, n] : m.counts) {
        if (!text.empty()) text += ", ";
        text += (n == 0 ? std::string("no") : std::to_string(n)) + " " + plural(name, n == 0 ? 2 : n);
      }
      return text.empty() ? "no objects" : text;
    }
    case AssistFunction::walkable:
      if (!m.blocked_by.empty()) return m.blocked_by + ", " + position_name(m.third);
      return m.third >= 0 && m.third < kNumThirds ? third_name(m.third) : "forward";
    case AssistFunction::search:
    case AssistFunction::object: {
      std::string text = m.class_name;
      if (s.object_direction && m.third >= 0) text += std::string(", ") + position_name(m.third);
      if (s.object_distance && m.distance_m) text += ", " + format_distance(*m.distance_m);
      return text;
    }
  }
  return m.class_name;
}

std::string fault_text(FaultKind kind, FaultState state) {
  const bool end = state == FaultState::end;
  switch (kind) {
    case FaultKind::camera_lost: return end ? "camera back" : "camera lost";
    case FaultKind::camera_blocked: return end ? "camera clear" : "camera blocked";
    case FaultKind::depth_lost: return end ? "depth back" : "depth lost, no obstacle warnings";
    case FaultKind::no_depth: return end ? "depth available" : "no depth, no obstacle warnings";
    case FaultKind::system_slow: return end ? "system normal" : "system slow";
    case FaultKind::frames_dropped: return end ? "frames normal" : "frames dropped";
    case FaultKind::output_lost: return end ? "sound back" : "sound output lost";
    case FaultKind::overheating: return end ? "temperature normal" : "overheating";
    case FaultKind::vibration_lost: return end ? "vibration back" : "vibration lost, warnings as tones";
  }
  return "system fault";
}

namespace {
std::string function_words(const std::string& f) {
  if (f == "obstacle") return "obstacle warnings";
  if (f == "transparency") return "glass warnings";
  if (f == "walkable") return "path";
  if (f == "object") return "objects";
  return f;
}
}  // namespace

std::string command_ack_text(const std::string& command) {
  const auto sp = command.find(' ');
  const std::string verb = command.substr(0, sp), arg = sp == std::string::npos ? "" : command.substr(sp + 1);
  if (verb == "mute") return "";
  if (verb == "unmute") return "unmuted";
  if (verb == "on" || verb == "off") return function_words(arg) + " " + verb;
  if (verb == "search") return arg == "off" ? "search off" : "searching " + arg;
  if (verb == "count") return arg.empty() || arg == "objects" || arg == "all" ? "counting" : "counting " + arg;
  return verb;  // louder, quieter, faster, slower
}

std::string command_refusal_text(const std::string& command) { return "not understood: " + command; }

std::string status_text(const StatusReport& s) {
  auto onoff = [](bool b) { return b ? std::string(" on") : std::string(" off"); };
  std::string t = "obstacle" + onoff(s.obstacle && s.has_depth) + ", glass" + onoff(s.transparency) + ", path" +
                  onoff(s.walkable) + ", objects" + onoff(s.object) + (s.muted ? ", muted" : ", not muted") +
                  (s.search.empty() ? ", search off" : ", searching " + s.search);
  bool camera_ok = true, depth_ok = s.has_depth;
  for (const auto& f : s.faults) {
    if (f == "camera_lost" || f == "camera_blocked" || f == "frames_dropped") camera_ok = false;
    if (f == "depth_lost" || f == "no_depth") depth_ok = false;
  }
  t += camera_ok ? ", camera ok" : ", camera fault";
  t += depth_ok ? ", depth ok" : ", no depth";
  for (const FaultKind k : {FaultKind::system_slow, FaultKind::output_lost, FaultKind::overheating,
                           FaultKind::vibration_lost})
    if (std::find(s.faults.begin(), s.faults.end(), fault_name(k)) != s.faults.end())
      t += ", " + fault_text(k, FaultState::start);
  for (const auto& f : s.input_faults) t += ", " + input_fault_text(f);
  return t;
}

std::string input_fault_text(const std::string& name) {
  if (name == "controller_lost") return "controller lost";
  if (name == "voice_lost") return "voice control lost";
  if (name == "microphone_silent") return "microphone silent";
  if (name == "talk_button_stuck") return "talk button held too long";
  return name;
}

}  // namespace t4t
