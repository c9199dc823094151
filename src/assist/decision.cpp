#include "t4t/assist/decision.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "t4t/core/error.h"

namespace t4t {

namespace {
constexpr AssistFunction kPriorityOrder[kNumAssistFunctions] = {
    AssistFunction::obstacle, AssistFunction::transparency, AssistFunction::count,
    AssistFunction::search,   AssistFunction::walkable,     AssistFunction::object};
// Walkable ties: forward wins, then left, then right.
constexpr int kThirdTieOrder[kNumThirds] = {kForward, kLeft, kRight};
// Transparency ties: the more dangerous stuff first.
constexpr int kStuffTieOrder[3] = {kTransGlassDoor, kTransGlassWall, kTransWindow};

int median_count(std::vector<int> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];  // upper median: a flicker down in one frame does not lose an object
}
}  // namespace

double CycleAggregate::stuff_ratio(int trans_id) const {
  double r = 0;
  for (int i = 0; i < kNumThirds; ++i) r += area[trans_key(trans_id)][i];
  return r;
}

DecisionEngine::DecisionEngine(const AssistSettings& settings, bool has_depth)
    : settings_(settings), has_depth_(has_depth) {
  settings_.validate();
  if (!settings_.search_target.empty()) set_search(settings_.search_target);
}

void DecisionEngine::update_settings(const AssistSettings& settings) {
  settings.validate();
  const std::string search = settings.search_target;
  settings_ = settings;
  set_search(search);
}

void DecisionEngine::set_enabled(AssistFunction f, bool on) {
  switch (f) {
    case AssistFunction::obstacle: settings_.obstacle_on = on; break;
    case AssistFunction::transparency: settings_.transparency_on = on; break;
    case AssistFunction::walkable: settings_.walkable_on = on; break;
    case AssistFunction::object: settings_.object_on = on; break;
    case AssistFunction::search:
      if (!on) search_key_ = -1;
      break;
    case AssistFunction::count:
      if (!on) count_pending_ = false;
      break;
  }
}

void DecisionEngine::set_search(const std::string& class_name) {
  if (class_name.empty() || class_name == "off") {
    search_key_ = -1;
    settings_.search_target.clear();
    return;
  }
  const int key = find_object_key(class_name);
  if (key < 0) {
    std::string names;
    for (const auto& n : object_names()) names += (names.empty() ? "" : ", ") + n;
    throw Error("search: unknown object class '" + class_name + "'; expected one of: " + names);
  }
  search_key_ = key;
  settings_.search_target = class_name;
}

void DecisionEngine::request_count(const std::string& class_name) {
  count_request_keys_.clear();
  if (class_name.empty() || class_name == "objects" || class_name == "all") {
    for (int k = 0; k < kNumClassKeys; ++k)
      if (is_object_key(k)) count_request_keys_.push_back(k);
  } else {
    const int key = find_object_key(class_name);
    if (key < 0) {
      std::string names;
      for (const auto& n : object_names()) names += (names.empty() ? "" : ", ") + n;
      throw Error("count: unknown object class '" + class_name + "'; expected one of: " + names + " (or objects)");
    }
    count_request_keys_.push_back(key);
  }
  count_pending_ = true;
  // The answer counts the frames after the request: one object cycle from now.
  cycles_[static_cast<int>(AssistFunction::count)] = Cycle{};
}

std::vector<int> DecisionEngine::count_keys() const {
  return count_pending_ ? count_request_keys_ : std::vector<int>{};
}

bool DecisionEngine::active(AssistFunction f) const {
  switch (f) {
    case AssistFunction::obstacle: return settings_.obstacle_on && has_depth_;
    case AssistFunction::transparency: return settings_.transparency_on;
    case AssistFunction::count: return count_pending_;
    case AssistFunction::search: return search_key_ >= 0;
    case AssistFunction::walkable: return settings_.walkable_on;
    case AssistFunction::object: return settings_.object_on && search_key_ < 0;  // search: only the named class
  }
  return false;
}

void DecisionEngine::accumulate(Cycle& c, double t, const FrameMeasures& m) const {
  if (!c.open) {
    c = Cycle{};
    c.open = true;
    c.start_t = t;
  }
  CycleAggregate& s = c.sum;
  ++s.frames;
  for (int i = 0; i < kNumThirds; ++i) {
    s.walkable[i] += m.walkable[i];
    s.stuff_third[i] += m.stuff_in_third(i);
  }
  for (int k = 0; k < kNumClassKeys; ++k)
    for (int i = 0; i < kNumThirds; ++i) {
      const auto& cell = m.cells[k][i];
      s.area[k][i] += cell.area;
      if (cell.valid_pixels > 0) {
        s.depth_m[k][i] += cell.depth_m;
        ++s.frames_with_depth[k][i];
      }
    }
  if (m.obstacle_depth_m) {
    s.obstacle_depth_m = s.obstacle_depth_m.value_or(0.0) + *m.obstacle_depth_m;
    ++s.obstacle_frames;
  }
  for (const auto& [key, n] : m.instance_counts) s.instance_counts[key].push_back(n);
}

CycleAggregate DecisionEngine::average(const Cycle& c, double end_t) const {
  CycleAggregate a = c.sum;
  a.start_t = c.start_t;
  a.end_t = end_t;
  const double n = std::max(1, a.frames);
  for (int i = 0; i < kNumThirds; ++i) a.walkable[i] /= n, a.stuff_third[i] /= n;
  for (int k = 0; k < kNumClassKeys; ++k)
    for (int i = 0; i < kNumThirds; ++i) {
      a.area[k][i] /= n;
      if (a.frames_with_depth[k][i] > 0) a.depth_m[k][i] /= a.frames_with_depth[k][i];
    }
  if (a.obstacle_frames > 0) *a.obstacle_depth_m /= a.obstacle_frames;
  return a;
}

std::optional<Message> DecisionEngine::object_message(AssistFunction f, const CycleAggregate& a, int only_key) const {
  int best_key = -1, best_third = -1;
  double best_depth = 0, best_area = 0;
  bool best_has_depth = false;
  for (int k = 0; k < kNumClassKeys; ++k) {
    if (only_key >= 0 ? k != only_key : !is_object_key(k)) continue;
    if (only_key < 0 && std::find(settings_.object_ignore.begin(), settings_.object_ignore.end(), class_key_name(k)) !=
                            settings_.object_ignore.end())
      continue;
    for (int third : kThirdTieOrder) {
      const double area = a.area[k][third];
      if (area <= 0 || area < settings_.object_min_area) continue;
      const bool has_depth = a.frames_with_depth[k][third] > 0;
      const double depth = a.depth_m[k][third];
      bool better = false;
      if (best_key < 0) better = true;
      else if (has_depth != best_has_depth) better = has_depth;  // a known distance beats an unknown one
      else if (has_depth && depth != best_depth) better = depth < best_depth;
      else better = area > best_area;  // ties (and no depth): the larger; then the tie order above
      if (better) best_key = k, best_third = third, best_depth = depth, best_area = area, best_has_depth = has_depth;
    }
  }
  if (best_key < 0) return std::nullopt;
  Message m;
  m.function = f;
  m.class_name = class_key_name(best_key);
  m.third = best_third;
  if (best_has_depth) m.distance_m = best_depth;
  m.detail = {{"area", best_area}};
  return m;
}

std::optional<Message> DecisionEngine::evaluate(AssistFunction f, const CycleAggregate& a) const {
  Message m;
  m.function = f;
  switch (f) {
    case AssistFunction::obstacle: {
      // No valid depth in the whole cycle: nothing is known, so no warning (never "close").
      if (!a.obstacle_depth_m || !(*a.obstacle_depth_m < settings_.obstacle_m)) return std::nullopt;
      m.distance_m = *a.obstacle_depth_m;
      m.detail = {{"threshold_m", settings_.obstacle_m}, {"frames_with_depth", a.obstacle_frames}};
      return m;
    }
    case AssistFunction::transparency: {
      int best = -1;
      double best_ratio = 0;
      nlohmann::json ratios;
      for (int id : kStuffTieOrder) {
        const double r = a.stuff_ratio(id);
        ratios[class_key_name(trans_key(id))] = r;
        if (best < 0 || r > best_ratio) best = id, best_ratio = r;
      }
      if (!(best_ratio > settings_.transparency)) return std::nullopt;
      m.class_name = class_key_name(trans_key(best));
      m.detail = {{"ratio", best_ratio}, {"threshold", settings_.transparency}, {"ratios", ratios}};
      return m;
    }
    case AssistFunction::count: {
      if (!count_pending_) return std::nullopt;
      // one request for a class: its count, even 0; for every object: the classes seen (none: empty)
      for (int key : count_request_keys_) {
        auto it = a.instance_counts.find(key);
        const int n = it == a.instance_counts.end() ? 0 : median_count(it->second);
        if (count_request_keys_.size() > 1 && n == 0) continue;
        m.counts.emplace_back(class_key_name(key), n);
      }
      m.detail = nlohmann::json::object();
      return m;
    }
    case AssistFunction::search:
      return object_message(f, a, search_key_);
    case AssistFunction::walkable: {
      const double best_r = *std::max_element(a.walkable.begin(), a.walkable.end());
      if (!(best_r > settings_.walkable)) return std::nullopt;
      nlohmann::json ratios = {{"left", a.walkable[kLeft]}, {"forward", a.walkable[kForward]}, {"right", a.walkable[kRight]}};
      nlohmann::json blocked = nlohmann::json::array();
      int open = -1, closed = -1;
      for (int third : kThirdTieOrder) {
        if (!(a.walkable[third] > settings_.walkable)) continue;
        if (a.stuff_third[third] > settings_.walkable_block_transparent) {
          blocked.push_back(third_name(third));
          if (closed < 0 || a.walkable[third] > a.walkable[closed]) closed = third;
        } else if (open < 0 || a.walkable[third] > a.walkable[open]) {
          open = third;
        }
      }
      m.detail = {{"ratios", ratios}, {"threshold", settings_.walkable}, {"blocked", blocked}};
      if (open >= 0) {
        m.third = open;
        return m;
      }
      // Every walkable third is behind glass: say the glass, never the direction.
      int stuff = kStuffTieOrder[0];
      for (int id : kStuffTieOrder)
        if (a.area[trans_key(id)][closed] > a.area[trans_key(stuff)][closed]) stuff = id;
      m.third = closed;
      m.blocked_by = class_key_name(trans_key(stuff));
      return m;
    }
    case AssistFunction::object:
      return object_message(f, a, -1);
  }
  return std::nullopt;
}

void DecisionEngine::emit(Message m, std::vector<Message>& out) {
  if (settings_.mute) {
    ++muted_;
    return;
  }
  out.push_back(std::move(m));
}

void DecisionEngine::close_due(double t, bool force, std::vector<Message>& out,
                               std::array<bool, kNumAssistFunctions>& fired) {
  for (int p = 0; p < kNumAssistFunctions; ++p) {
    const AssistFunction f = kPriorityOrder[p];
    Cycle& c = cycles_[static_cast<int>(f)];
    if (!c.open || c.sum.frames == 0) continue;
    // 1 us of slack: timestamps come from text files, and 0.7 + 1.0 must close at a frame stamped 1.7
    if (!force && t + 1e-6 < c.start_t + settings_.cycle_s(f)) continue;
    const CycleAggregate a = average(c, t);
    c.open = false;
    const bool pending_count_muted = f == AssistFunction::count && settings_.mute;
    if (!active(f) || pending_count_muted) continue;  // a muted count request waits for unmute
    auto msg = evaluate(f, a);
    if (f == AssistFunction::obstacle) obstacle_warned_ = msg.has_value();
    if (f == AssistFunction::transparency) transparency_warned_ = msg.has_value();
    if (!msg) continue;
    // Priority: a higher function that spoke at this frame, or whose condition holds on this same
    // cycle's average, owns this cycle.
    bool suppressed = false;
    for (int q = 0; q < p && !suppressed; ++q) {
      const AssistFunction g = kPriorityOrder[q];
      if (fired[static_cast<int>(g)]) suppressed = true;  // (a count answer is no longer active once given)
      else if (active(g) && g != AssistFunction::count && evaluate(g, a)) suppressed = true;
    }
    if (suppressed) continue;  // (a suppressed count request stays pending)
    if (f == AssistFunction::count) count_pending_ = false;
    fired[static_cast<int>(f)] = true;
    msg->t = t;
    msg->channel = settings_.channel(f);
    msg->cycle = {a.start_t, a.end_t, a.frames};
    emit(std::move(*msg), out);
  }
}

std::vector<Message> DecisionEngine::add_frame(double t, const FrameMeasures& measures) {
  std::vector<Message> out;
  std::array<bool, kNumAssistFunctions> fired{};
  // A source without depth: the obstacle function is off, and the pipeline says so as a standing
  // fault (no_depth, t4t/assist/faults.h), repeated like every fault.

  // Early warning: consecutive close frames warn now, not at the end of the cycle.
  Cycle& oc = cycles_[static_cast<int>(AssistFunction::obstacle)];
  if (measures.obstacle_depth_m && *measures.obstacle_depth_m < settings_.obstacle_m) {
    ++obstacle_streak_;
    obstacle_streak_sum_ += *measures.obstacle_depth_m;
  } else {
    obstacle_streak_ = 0;
    obstacle_streak_sum_ = 0;
  }
  const int k = settings_.obstacle_early_frames;
  if (k > 0 && obstacle_streak_ >= k && !obstacle_warned_ && active(AssistFunction::obstacle)) {
    Message m;
    m.t = t;
    m.function = AssistFunction::obstacle;
    m.channel = settings_.channel(AssistFunction::obstacle);
    const double d = obstacle_streak_sum_ / obstacle_streak_;
    m.distance_m = d;
    m.early = true;
    m.detail = {{"threshold_m", settings_.obstacle_m}, {"frames", obstacle_streak_}};
    obstacle_warned_ = true;
    fired[static_cast<int>(AssistFunction::obstacle)] = true;
    oc.open = false;  // the obstacle cycle restarts with this frame
    emit(std::move(m), out);
  }

  close_due(t, false, out, fired);
  early_transparency(t, measures, out, fired);
  for (auto& c : cycles_) accumulate(c, t, measures);
  return out;
}

void DecisionEngine::early_transparency(double t, const FrameMeasures& m, std::vector<Message>& out,
                                        std::array<bool, kNumAssistFunctions>& fired) {
  // The streak counts all transparent stuff together: close to a glass door the model often splits it
  // between door, wall and window, and what the walker must hear in time is that glass is ahead. The
  // name is the class with the largest share over the streak.
  std::array<double, 3> ratio{};
  double total = 0;
  for (int j = 0; j < 3; ++j) {
    const int key = trans_key(kStuffTieOrder[j]);
    for (int i = 0; i < kNumThirds; ++i) ratio[j] += m.cells[key][i].area;
    total += ratio[j];
  }
  if (total > settings_.transparency_early_ratio) {
    ++transparency_streak_;
    for (int j = 0; j < 3; ++j) transparency_streak_sum_[j] += ratio[j];
  } else {
    transparency_streak_ = 0;
    transparency_streak_sum_ = {};
  }
  const int k = settings_.transparency_early_frames;
  if (k <= 0 || transparency_streak_ < k || transparency_warned_ || !active(AssistFunction::transparency)) return;
  // one message per frame: whatever spoke at this frame (the obstacle first of all) owns it, and the
  // streak warns at the next frame instead
  if (std::any_of(fired.begin(), fired.end(), [](bool b) { return b; })) return;
  int j_best = 0;
  for (int j = 1; j < 3; ++j)
    if (transparency_streak_sum_[j] > transparency_streak_sum_[j_best]) j_best = j;  // ties: the tie order
  Message msg;
  msg.t = t;
  msg.function = AssistFunction::transparency;
  msg.channel = settings_.channel(AssistFunction::transparency);
  msg.class_name = class_key_name(trans_key(kStuffTieOrder[j_best]));
  msg.early = true;
  nlohmann::json ratios;
  double total_sum = 0;
  for (int j = 0; j < 3; ++j) {
    ratios[class_key_name(trans_key(kStuffTieOrder[j]))] = transparency_streak_sum_[j] / transparency_streak_;
    total_sum += transparency_streak_sum_[j];
  }
  msg.detail = {{"ratio", total_sum / transparency_streak_},  // all transparent stuff, as the streak counts
                {"threshold", settings_.transparency_early_ratio},
                {"ratios", ratios},
                {"frames", transparency_streak_}};
  transparency_warned_ = true;
  fired[static_cast<int>(AssistFunction::transparency)] = true;
  cycles_[static_cast<int>(AssistFunction::transparency)].open = false;  // its cycle restarts with this frame
  emit(std::move(msg), out);
}

std::vector<Message> DecisionEngine::flush(double t) {
  std::vector<Message> out;
  std::array<bool, kNumAssistFunctions> fired{};
  close_due(t, true, out, fired);
  return out;
}

}  // namespace t4t
