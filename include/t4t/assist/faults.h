#pragma once
// Faults of the assistance system. For a walker, silence means "nothing ahead", so every way the
// system can stop seeing is a fault: said (a distinct earcon and a short phrase) as soon as it has
// lasted `fault_after_s`, said again every `fault_repeat_s` while it lasts, and its end is said too.
//
//   camera_lost     no usable frame for fault_after_s (frames fail, stall, or the source is gone)
//   camera_blocked  every colour frame black (mean brightness < fault_dark_level) for fault_after_s
//   depth_lost      a depth source's frames come without depth for fault_after_s (the obstacle
//                   function waits; glass, path and objects go on from colour)
//   no_depth        the source never has depth (a colour camera): obstacle warnings are off
//   system_slow     p95 of the frame processing time over the last second > fault_slow_ms
//   frames_dropped  more than fault_dropped_ratio of the last second's frames unreadable (some good)
//   output_lost     a feedback device failed to play a message
//   overheating     a thermal zone above fault_thermal_c
//   vibration_lost  the rumble device failed to play a pattern (unplugged): the patterns are played
//                   as tones until it works again
//
// The monitor is plain logic over the pipeline's clock (the source's time), so tests drive it with
// any clock they like. It is not thread-safe: the pipeline calls it from its own thread.
#include <array>
#include <deque>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "t4t/assist/settings.h"

namespace t4t {

enum class FaultKind {
  camera_lost = 0,
  camera_blocked,
  depth_lost,
  no_depth,
  system_slow,
  frames_dropped,
  output_lost,
  overheating,
  vibration_lost
};
constexpr int kNumFaultKinds = 9;
const char* fault_name(FaultKind k);  // "camera_lost", ...

enum class FaultState { start, repeat, end };
const char* fault_state_name(FaultState s);  // "start" | "repeat" | "end"

struct FaultEvent {
  double t = 0;         // when it is said (the pipeline's clock)
  FaultKind kind = FaultKind::camera_lost;
  FaultState state = FaultState::start;
  double since = 0;     // when the condition began
  std::string reason;   // what was seen (for the log)
};

// What the pipeline saw at one moment.
struct FaultObservation {
  bool frame = false;             // a frame arrived (usable or not); false: a heartbeat without one
  bool usable = false;            // it could be used (read, and colour or masks present)
  bool dark = false;              // its colour image is black
  bool depth = false;             // it carried depth (only looked at when the source has depth)
  std::optional<double> processing_ms;  // the frame's processing time (segmentation and logic)
  std::string error;              // why it was not usable
};

class FaultMonitor {
 public:
  FaultMonitor(const AssistSettings& settings, bool source_has_depth);
  // The events due at time t (starts, repeats, ends), in a fixed order of kinds.
  std::vector<FaultEvent> observe(double t, const FaultObservation& o);
  // An output device failed (true) or worked (false) at time t.
  std::vector<FaultEvent> output(double t, bool failed, const std::string& reason = "");
  // The rumble device failed (true) or worked (false) at time t.
  std::vector<FaultEvent> vibration(double t, bool failed, const std::string& reason = "");
  // A temperature reading (degrees Celsius) at time t.
  std::vector<FaultEvent> temperature(double t, double celsius);
  // A fault already said by someone else (the pipeline's watchdog): active from now on, not said again.
  void mark_said(FaultKind k, double since, double t, const std::string& reason);
  bool active(FaultKind k) const { return faults_[static_cast<int>(k)].active; }
  std::vector<FaultKind> active_faults() const;
  // Faults started so far (each start counts once).
  int started() const { return started_; }

 private:
  struct State {
    bool active = false;
    std::optional<double> condition_since;  // the condition holds since then
    double last_said = 0;
    std::string reason;
  };
  // The condition of k holds (or not) at t, and has held since `since` when it starts now; adds
  // start and end events.
  void update(FaultKind k, double t, bool holds, const std::string& reason, double since,
              std::vector<FaultEvent>& out);

  AssistSettings settings_;
  bool has_depth_;
  std::array<State, kNumFaultKinds> faults_{};
  std::optional<double> last_usable_t_, start_t_, camera_back_t_;
  struct Seen {
    double t;
    bool usable;
    std::optional<double> ms;
  };
  std::deque<Seen> window_;  // the last second of frames
  int started_ = 0;
};

// The hottest thermal zone under `dir` (/sys/class/thermal: thermal_zone*/temp in millidegrees),
// or nullopt when there is none.
std::optional<double> read_max_temperature_c(const std::filesystem::path& dir = "/sys/class/thermal");

}  // namespace t4t
