// The fault monitor: conditions over the pipeline's clock, turned into start / repeat / end events.
#include "t4t/assist/faults.h"

#include <algorithm>
#include <fstream>

#include "t4t/core/error.h"

namespace t4t {

namespace {
constexpr const char* kFaultNames[kNumFaultKinds] = {"camera_lost",   "camera_blocked", "depth_lost",
                                                     "no_depth",      "system_slow",    "frames_dropped",
                                                     "output_lost",   "overheating",    "vibration_lost"};
constexpr double kWindowS = 1.0;  // "over the last second"
}  // namespace

const char* fault_name(FaultKind k) { return kFaultNames[static_cast<int>(k)]; }

const char* fault_state_name(FaultState s) {
  switch (s) {
    case FaultState::start: return "start";
    case FaultState::repeat: return "repeat";
    case FaultState::end: return "end";
  }
  return "start";
}

FaultMonitor::FaultMonitor(const AssistSettings& settings, bool source_has_depth)
    : settings_(settings), has_depth_(source_has_depth) {
  settings_.validate();
}

std::vector<FaultKind> FaultMonitor::active_faults() const {
  std::vector<FaultKind> out;
  for (int k = 0; k < kNumFaultKinds; ++k)
    if (faults_[k].active) out.push_back(static_cast<FaultKind>(k));
  return out;
}

void FaultMonitor::update(FaultKind k, double t, bool holds, const std::string& reason, double since,
                          std::vector<FaultEvent>& out) {
  State& s = faults_[static_cast<int>(k)];
  if (!holds) {
    if (s.active) out.push_back({t, k, FaultState::end, *s.condition_since, s.reason});
    s.active = false;
    s.condition_since.reset();
    return;
  }
  if (!s.condition_since) s.condition_since = since;
  if (!reason.empty()) s.reason = reason;
  // 1 us of slack, as for the cycles: timestamps come from text files.
  const double hold = k == FaultKind::no_depth || k == FaultKind::output_lost || k == FaultKind::system_slow ||
                              k == FaultKind::frames_dropped || k == FaultKind::overheating ||
                              k == FaultKind::vibration_lost
                          ? 0.0
                          : settings_.fault_after_s;
  if (!s.active && t + 1e-6 >= *s.condition_since + hold) {
    s.active = true;
    s.last_said = t;
    ++started_;
    out.push_back({t, k, FaultState::start, *s.condition_since, s.reason});
  }
}

std::vector<FaultEvent> FaultMonitor::observe(double t, const FaultObservation& o) {
  std::vector<FaultEvent> out;
  if (!start_t_) start_t_ = t;
  if (o.frame) window_.push_back({t, o.usable, o.processing_ms});
  while (!window_.empty() && window_.front().t <= t - kWindowS) window_.pop_front();

  // camera lost: no usable frame since the last one (or since the start)
  if (o.usable) last_usable_t_ = t;
  const bool was_lost = faults_[static_cast<int>(FaultKind::camera_lost)].active;
  update(FaultKind::camera_lost, t, !o.usable, o.error.empty() ? "no frame from the source" : o.error,
         last_usable_t_ ? *last_usable_t_ : *start_t_, out);
  if (was_lost && !active(FaultKind::camera_lost)) camera_back_t_ = t;
  if (o.frame && o.usable) {
    update(FaultKind::camera_blocked, t, o.dark, "black frames", t, out);
    if (has_depth_) update(FaultKind::depth_lost, t, !o.depth, "frames without depth", t, out);
  }
  if (!has_depth_) update(FaultKind::no_depth, t, true, "the source has no depth", t, out);
  if (o.processing_ms) {
    std::vector<double> ms;
    for (const auto& s : window_)
      if (s.ms) ms.push_back(*s.ms);
    std::sort(ms.begin(), ms.end());
    const double p95 = ms.empty() ? 0 : ms[std::min(ms.size() - 1, static_cast<size_t>(0.95 * (ms.size() - 1) + 0.5))];
    update(FaultKind::system_slow, t, p95 > settings_.fault_slow_ms,
           "p95 " + std::to_string(static_cast<int>(p95)) + " ms over the last second", t, out);
  }
  if (o.frame) {
    int bad = 0, good = 0;
    for (const auto& s : window_) (s.usable ? good : bad) += 1;
    // (not while the camera is lost, nor in the second after it came back: that is one fault, said once)
    const bool holds = good >= 2 && bad >= 3 && bad > settings_.fault_dropped_ratio * (good + bad) &&
                       !active(FaultKind::camera_lost) && !(camera_back_t_ && t - *camera_back_t_ < kWindowS);
    update(FaultKind::frames_dropped, t, holds,
           std::to_string(bad) + " of " + std::to_string(good + bad) + " frames unreadable", t, out);
  }
  // repeats, for every fault that lasts (whether or not this observation could see it)
  for (int k = 0; k < kNumFaultKinds; ++k) {
    State& s = faults_[k];
    if (!s.active || settings_.fault_repeat_s <= 0) continue;
    bool just_started = false;
    for (const auto& e : out) just_started |= e.kind == static_cast<FaultKind>(k);
    if (!just_started && t + 1e-6 >= s.last_said + settings_.fault_repeat_s) {
      s.last_said = t;
      out.push_back({t, static_cast<FaultKind>(k), FaultState::repeat, *s.condition_since, s.reason});
    }
  }
  return out;
}

void FaultMonitor::mark_said(FaultKind k, double since, double t, const std::string& reason) {
  State& s = faults_[static_cast<int>(k)];
  if (s.active) return;
  s.active = true;
  s.condition_since = since;
  s.last_said = t;
  s.reason = reason;
  ++started_;
}

std::vector<FaultEvent> FaultMonitor::output(double t, bool failed, const std::string& reason) {
  std::vector<FaultEvent> out;
  update(FaultKind::output_lost, t, failed, reason, t, out);
  return out;
}

std::vector<FaultEvent> FaultMonitor::vibration(double t, bool failed, const std::string& reason) {
  std::vector<FaultEvent> out;
  update(FaultKind::vibration_lost, t, failed, reason, t, out);
  return out;
}

std::vector<FaultEvent> FaultMonitor::temperature(double t, double celsius) {
  std::vector<FaultEvent> out;
  update(FaultKind::overheating, t, settings_.fault_thermal_c > 0 && celsius > settings_.fault_thermal_c,
         std::to_string(static_cast<int>(celsius)) + " degrees Celsius", t, out);
  return out;
}

std::optional<double> read_max_temperature_c(const std::filesystem::path& dir) {
  std::error_code ec;
  std::optional<double> best;
  if (!std::filesystem::is_directory(dir, ec)) return best;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (e.path().filename().string().rfind("thermal_zone", 0) != 0) continue;
    std::ifstream in(e.path() / "temp");
    long milli = 0;
    if (in >> milli && milli > -100000 && milli < 300000) {
      const double c = milli / 1000.0;
      if (!best || c > *best) best = c;
    }
  }
  return best;
}

}  // namespace t4t
