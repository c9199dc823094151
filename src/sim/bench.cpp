// sim-bench: the assistance system on generated walks, scored against the ground-truth messages.
// The definitions of cycles, agreement, recall, delay and false warnings are in t4t/sim/bench.h.
#include "t4t/sim/bench.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <random>
#include <unistd.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "t4t/assist/measures.h"
#include "t4t/assist/pipeline.h"
#include "t4t/core/error.h"
#include "t4t/core/image_io.h"
#include "t4t/core/progress.h"
#include "t4t/sim/dataset.h"
#include "t4t/sim/seeds.h"
#include "t4t/sim/walk.h"

namespace t4t::sim {
// the walk views of generated datasets (t4t/sim/dataset.h) are never one of sim-bench's walks
static_assert(kDatasetWalkFirst >= kSimBenchFirstWalk + kSimBenchMaxWalks, "dataset walk views overlap sim-bench's walks");

namespace {

constexpr double kEps = 1e-6;
constexpr AssistFunction kPriorityOrder[kNumAssistFunctions] = {
    AssistFunction::obstacle, AssistFunction::transparency, AssistFunction::count,
    AssistFunction::search,   AssistFunction::walkable,     AssistFunction::object};

int priority_of(AssistFunction f) {
  for (int i = 0; i < kNumAssistFunctions; ++i)
    if (kPriorityOrder[i] == f) return i;
  return kNumAssistFunctions;
}

// One frame of walk.json's frame_list, as the scoring needs it.
struct FrameTruth {
  double t = 0;
  double glass_distance = -1;  // -1 = no glass ahead within 10 m
  int glass_object = -1;
};

std::vector<FrameTruth> frame_truth(const nlohmann::json& walk_json, const std::string& walk) {
  check(walk_json.contains("frame_list") && walk_json["frame_list"].is_array() && !walk_json["frame_list"].empty(),
        "walk.json of '" + walk + "': no frame_list (expected one entry per frame)");
  std::vector<FrameTruth> out;
  for (const auto& f : walk_json["frame_list"]) {
    FrameTruth ft;
    ft.t = f.at("seconds").get<double>();
    if (f.contains("glass_distance") && f["glass_distance"].is_number()) ft.glass_distance = f["glass_distance"].get<double>();
    ft.glass_object = f.value("glass_object", -1);
    out.push_back(ft);
  }
  return out;
}

// The time a message speaks about: the middle of the cycle it summarises, or its own frame.
double reference_time(const Message& m) {
  if (m.cycle.frames > 0) return 0.5 * (m.cycle.start + m.cycle.end);
  return m.t;
}

struct Bins {
  double t0 = 0, cycle = 1;
  int count = 0;
  int of(double t) const {
    const int k = static_cast<int>(std::floor((t - t0) / cycle + kEps));
    return std::clamp(k, 0, count - 1);
  }
};

Bins make_bins(double t0, double t_last, double cycle) {
  Bins b;
  b.t0 = t0;
  b.cycle = cycle;
  b.count = static_cast<int>(std::floor((t_last - t0) / cycle + kEps)) + 1;
  return b;
}

// Messages per bin, each bin in (priority, time) order.
std::vector<std::vector<const Message*>> bin_messages(const std::vector<const Message*>& messages, const Bins& bins) {
  std::vector<std::vector<const Message*>> out(bins.count);
  for (const Message* m : messages) out[bins.of(reference_time(*m))].push_back(m);
  for (auto& bin : out)
    std::stable_sort(bin.begin(), bin.end(), [](const Message* a, const Message* b) {
      if (a->function != b->function) return priority_of(a->function) < priority_of(b->function);
      return a->t < b->t;
    });
  return out;
}

bool bins_agree(const std::vector<const Message*>& a, const std::vector<const Message*>& b, double tol, bool exact,
                const AssistSettings& heard) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (!messages_agree(*a[i], *b[i], tol, exact, heard)) return false;
  return true;
}

// System messages of a bin matched one-to-one with agreeing ground-truth messages of the same bin.
int bin_hits(const std::vector<const Message*>& sys, const std::vector<const Message*>& gt, double tol,
             const AssistSettings& heard) {
  std::vector<bool> used(gt.size(), false);
  int hits = 0;
  for (const Message* m : sys)
    for (size_t j = 0; j < gt.size(); ++j)
      if (!used[j] && messages_agree(*m, *gt[j], tol, false, heard)) {
        used[j] = true;
        ++hits;
        break;
      }
  return hits;
}

std::vector<const Message*> of_function(const std::vector<Message>& messages, AssistFunction f) {
  std::vector<const Message*> out;
  for (const Message& m : messages)
    if (m.function == f) out.push_back(&m);
  return out;
}

bool names_glass(const Message& m) {
  if (m.function == AssistFunction::transparency) return true;
  // the walkable safety rule: "glass door, ahead" instead of a direction
  return m.function == AssistFunction::walkable && !m.blocked_by.empty();
}

bool is_obstacle_warning(const Message& m) {
  return m.function == AssistFunction::obstacle && m.distance_m.has_value();
}

// The glass class a glass message names.
const std::string& glass_named(const Message& m) {
  return m.function == AssistFunction::walkable ? m.blocked_by : m.class_name;
}

bool names_class(const Message& m, const std::string& name) { return names_glass(m) && glass_named(m) == name; }

// Any glass message warns of the glass ahead, whichever glass class it names (see bench.h).
bool warns_of_glass(const Message& m) { return is_obstacle_warning(m) || names_glass(m); }

template <class Predicate>
const Message* first_message(const std::vector<Message>& messages, double from_t, Predicate&& is_wanted) {
  for (const Message& m : messages)
    if (m.t + kEps >= from_t && is_wanted(m)) return &m;
  return nullptr;
}

nlohmann::json opt(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

std::string percent(double v) { return fmt::format("{:.1f}%", 100.0 * v); }

void add_into(std::vector<FunctionScore>& sums, const FunctionScore& s) {
  for (auto& t : sums)
    if (t.function == s.function) {
      t.add(s);
      return;
    }
  sums.push_back(s);
}

nlohmann::json rate_json(const Proportion& p) {
  return {{"k", p.k},
          {"n", p.n},
          {"rate", p.n > 0 ? nlohmann::json(p.rate()) : nlohmann::json(nullptr)},
          {"ci95", {p.lower(), p.upper()}}};
}

nlohmann::json function_json(const FunctionScore& f) {
  return {{"function", f.function},
          {"cycles", f.cycles},
          {"spoken_cycles", f.spoken},
          {"agreement_spoken", rate_json(f.spoken_agreement())},
          {"precision", rate_json(f.precision())},
          {"recall", rate_json(f.recall())},
          {"agreement_with_silence", rate_json(f.agreement_with_silence())},
          {"agree", f.agree},
          {"agreement", f.agreement()},
          {"exact", f.exact},
          {"exact_agreement", f.exact_agreement()},
          {"gt_messages", f.gt_messages},
          {"system_messages", f.system_messages},
          {"hits", f.hits}};
}

// The exact masks of a walk, frame after frame, as a segmenter: the pipeline segments the frames of
// a TUM sequence in order, and says which frame it is (seek) when some are skipped (injected faults).
class GroundTruthMasks : public FrameSegmenter {
 public:
  explicit GroundTruthMasks(fs::path gt_dir) : dir_(std::move(gt_dir)) {}
  FrameSegmentation segment(const cv::Mat& bgr) override {
    const std::string name = fmt::format("{:06d}.png", next_++);
    FrameSegmentation s;
    s.transparency = read_label_png(dir_ / "t" / name);
    s.general = read_label_png(dir_ / "g" / name);
    check(s.transparency.size() == bgr.size(), "oracle masks: '" + (dir_ / "t" / name).string() +
                                                   "' is not the size of the colour frame");
    return s;
  }
  void seek(int frame_index) override {
    if (frame_index >= 0) next_ = frame_index;
  }

 private:
  fs::path dir_;
  int next_ = 0;
};

}  // namespace

void FunctionScore::add(const FunctionScore& o) {
  cycles += o.cycles, agree += o.agree, exact += o.exact, spoken += o.spoken, spoken_agree += o.spoken_agree;
  gt_messages += o.gt_messages, system_messages += o.system_messages, hits += o.hits;
}

bool messages_agree(const Message& a, const Message& b, double distance_tolerance_m, bool exact,
                    const AssistSettings& heard) {
  if (a.function != b.function || a.channel != b.channel) return false;
  if (a.class_name != b.class_name || a.blocked_by != b.blocked_by) return false;
  if (a.function == AssistFunction::count) {
    auto ca = a.counts, cb = b.counts;  // (the order of the classes is not what is compared)
    std::sort(ca.begin(), ca.end());
    std::sort(cb.begin(), cb.end());
    return ca == cb;
  }
  const bool object_like = a.function == AssistFunction::object || a.function == AssistFunction::search;
  const bool says_third = !object_like || heard.object_direction;
  const bool says_distance = !object_like || heard.object_distance;
  if (says_third && a.third != b.third) return false;
  if (!says_distance) return true;
  if (a.distance_m.has_value() != b.distance_m.has_value()) return false;
  if (!a.distance_m) return true;
  // as spoken: rounded to 0.1 m
  const double da = std::round(*a.distance_m * 10.0) / 10.0, db = std::round(*b.distance_m * 10.0) / 10.0;
  if (exact) return std::fabs(da - db) < kEps;
  return std::fabs(da - db) <= distance_tolerance_m + kEps;
}

// ---------------------------------------------------------------------------------------------
nlohmann::json WalkScore::to_json() const {
  nlohmann::json fj = nlohmann::json::array();
  for (const auto& f : functions) fj.push_back(function_json(f));
  nlohmann::json gj = nlohmann::json::array();
  for (const auto& g : glass)
    gj.push_back({{"object", g.object},
                  {"name", g.name},
                  {"frame_within_1m", g.frame_within_1m},
                  {"t_approach", g.t_approach},
                  {"t_within_1m", g.t_within_1m},
                  {"system_warned", g.system_warned},
                  {"system_named", g.system_named},
                  {"gt_warned", g.gt_warned},
                  {"system_first_t", opt(g.system_first_t)},
                  {"system_first_text", g.system_first_text},
                  {"gt_first_t", opt(g.gt_first_t)},
                  {"gt_first_text", g.gt_first_text},
                  {"delay_cycles", opt(g.delay_cycles)}});
  return {{"walk", walk},
          {"frames", frames},
          {"frames_failed", frames_failed},
          {"minutes", minutes},
          {"functions", fj},
          {"all_functions", {{"cycles", all_cycles}, {"agree", all_agree}}},
          {"glass_obstacles", gj},
          {"false_glass_warnings", false_glass_warnings}};
}

double SimBenchResult::mean_delay_cycles() const {
  if (delays_cycles.empty()) return 0;
  double s = 0;
  for (double d : delays_cycles) s += d;
  return s / delays_cycles.size();
}

void FaultScore::add(const FaultScore& o) {
  injected += o.injected, said_within_1s += o.said_within_1s, ends_said += o.ends_said;
  max_delay_s = std::max(max_delay_s, o.max_delay_s);
  started += o.started, late += o.late, dropped += o.dropped, interrupted += o.interrupted;
}

nlohmann::json FaultScore::to_json() const {
  return {{"injected", injected},       {"said_within_1s", said_within_1s}, {"ends_said", ends_said},
          {"max_delay_s", max_delay_s}, {"sounds_started", started},       {"said_late", late},
          {"dropped_too_old", dropped}, {"interrupted", interrupted}};
}

void SimBenchResult::summarize() {
  faults = FaultScore{};
  for (const WalkScore& w : walks) faults.add(w.faults);
  functions.clear();
  overall = FunctionScore{};
  overall.function = "overall";
  cycles = agree = exact = all_cycles = all_agree = 0;
  glass_obstacles = glass_warned = glass_named = gt_glass_warned = false_glass_warnings = 0;
  minutes = 0;
  delays_cycles.clear();
  for (const WalkScore& w : walks) {
    for (const auto& f : w.functions) {
      add_into(functions, f);
      overall.add(f);
      cycles += f.cycles, agree += f.agree, exact += f.exact;
    }
    all_cycles += w.all_cycles, all_agree += w.all_agree;
    for (const auto& g : w.glass) {
      ++glass_obstacles;
      glass_warned += g.system_warned;
      glass_named += g.system_named;
      gt_glass_warned += g.gt_warned;
      if (g.delay_cycles) delays_cycles.push_back(*g.delay_cycles);
    }
    false_glass_warnings += w.false_glass_warnings;
    minutes += w.minutes;
  }
  std::stable_sort(functions.begin(), functions.end(), [](const FunctionScore& a, const FunctionScore& b) {
    return priority_of(parse_function(a.function)) < priority_of(parse_function(b.function));
  });
}

nlohmann::json SimBenchResult::to_json() const {
  nlohmann::json fj = nlohmann::json::array();
  for (const auto& f : functions) fj.push_back(function_json(f));
  nlohmann::json wj = nlohmann::json::array();
  for (const auto& w : walks) wj.push_back(w.to_json());
  const double max_delay = delays_cycles.empty() ? 0 : *std::max_element(delays_cycles.begin(), delays_cycles.end());
  return {{"mode", mode},
          {"walks", walks.size()},
          {"functions", fj},
          {"seed", seed},
          {"seed_note", seed_note},
          {"overall", [&] {
             nlohmann::json j = function_json(overall);
             j["agreement"] = overall_agreement();
             j["exact_agreement"] = exact_agreement();
             return j;
           }()},
          {"all_functions", {{"cycles", all_cycles}, {"agree", all_agree}, {"agreement", all_functions_agreement()}}},
          {"glass",
           {{"obstacles", glass_obstacles},
            {"warned_before_1m", glass_warned},
            {"recall", glass_obstacles ? nlohmann::json(glass_recall()) : nlohmann::json(nullptr)},
            {"recall_rate", rate_json(glass_recall_rate())},
            {"named_rate", rate_json(glass_named_rate())},
            {"named_before_1m", glass_named},
            {"named_recall", glass_obstacles ? nlohmann::json(glass_named_recall()) : nlohmann::json(nullptr)},
            {"gt_warned_before_1m", gt_glass_warned},
            {"false_warnings", false_glass_warnings},
            {"minutes", minutes},
            {"false_warnings_per_minute", false_warnings_per_minute()},
            {"delays_cycles", delays_cycles},
            {"mean_delay_cycles", delays_cycles.empty() ? nlohmann::json(nullptr) : nlohmann::json(mean_delay_cycles())},
            {"max_delay_cycles", delays_cycles.empty() ? nlohmann::json(nullptr) : nlohmann::json(max_delay)}}},
          {"faults", fault_plan.empty() ? nlohmann::json(nullptr) : faults.to_json()},
          {"fault_plan", fault_plan},
          {"per_walk", wj}};
}

std::string SimBenchResult::table() const {
  std::string s = fmt::format("sim-bench ({}, {} walks, {:.2f} minutes{})\n\n", mode, walks.size(), minutes,
                              seed_note.empty() ? "" : "; " + seed_note);
  s += "Rates: value [Wilson 95% interval] (n). Spoken cycles: the system or the ground truth spoke.\n\n";
  s += "| function | cycles | spoken cycles | agreement over spoken cycles | precision | recall | "
       "agreement incl. silent cycles |\n";
  s += "|---|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& f : functions)
    s += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", f.function, f.cycles, f.spoken,
                     f.spoken_agreement().text(), f.precision().text(), f.recall().text(), percent(f.agreement()));
  s += fmt::format("| **overall** | {} | {} | **{}** | {} | {} | {} |\n", overall.cycles, overall.spoken,
                   overall.spoken_agreement().text(), overall.precision().text(), overall.recall().text(),
                   percent(overall.agreement()));
  s += fmt::format("| every function at once (what the walker hears per cycle, silent cycles included) | {} | | | | | {} |\n\n",
                   all_cycles, percent(all_functions_agreement()));
  const double max_delay = delays_cycles.empty() ? 0 : *std::max_element(delays_cycles.begin(), delays_cycles.end());
  s += "| glass obstacles | glass recall (warned before 1 m) | named its class | GT recall | false glass warnings | "
       "per minute | mean delay (cycles) | max delay (cycles) |\n";
  s += "|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  s += fmt::format("| {} | **{}** | {} | {} | {} | {:.2f} | {} | {} |\n", glass_obstacles, glass_recall_rate().text(),
                   glass_named_rate().text(), Proportion{gt_glass_warned, glass_obstacles}.text(),
                   false_glass_warnings, false_warnings_per_minute(),
                   delays_cycles.empty() ? "-" : fmt::format("{:.2f}", mean_delay_cycles()),
                   delays_cycles.empty() ? "-" : fmt::format("{:.2f}", max_delay));
  if (!fault_plan.empty()) {
    s += fmt::format("\ninjected faults ({}):\n\n", fault_plan);
    s += "| faults injected | said within 1 s | ends said | max delay (s) | sounds | said late | dropped (too old) | "
         "interrupted by a warning |\n|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    s += fmt::format("| {} | **{}** | {} | {:.2f} | {} | **{}** | {} | {} |\n", faults.injected,
                     fmt::format("{} = {}", faults.said_within_1s,
                                 percent(faults.injected ? double(faults.said_within_1s) / faults.injected : 1.0)),
                     faults.ends_said, faults.max_delay_s, faults.started, faults.late, faults.dropped,
                     faults.interrupted);
  }
  if (walks.size() > 1 && walks.size() <= 30) {  // (more: per walk in the JSON only)
    s += "\n| walk | frames | agreement over spoken cycles | all functions | glass warned | false glass warnings |\n";
    s += "|---|---:|---:|---:|---:|---:|\n";
    for (const auto& w : walks) {
      int c = 0, a = 0, warned = 0;
      for (const auto& f : w.functions) c += f.spoken, a += f.spoken_agree;
      for (const auto& g : w.glass) warned += g.system_warned;
      s += fmt::format("| {} | {} | {} | {} | {}/{} | {} |\n", w.walk, w.frames, percent(c ? double(a) / c : 1.0),
                       percent(w.all_cycles ? double(w.all_agree) / w.all_cycles : 1.0), warned, w.glass.size(),
                       w.false_glass_warnings);
    }
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
SimBenchResult score_walk(const fs::path& walk_dir, const std::vector<Message>& system_messages,
                          const std::vector<Message>& gt_messages, const nlohmann::json& walk_json,
                          const ScoreOptions& options) {
  const AssistSettings& s = options.settings;
  WalkScore w;
  w.walk = walk_dir.filename().string();
  if (w.walk.empty()) w.walk = walk_dir.parent_path().filename().string();  // "DIR/"
  const std::vector<FrameTruth> frames = frame_truth(walk_json, w.walk);
  const double fps = walk_json.value("fps", 10.0);
  check(fps > 0, "walk.json of '" + w.walk + "': fps must be > 0");
  w.frames = static_cast<int>(frames.size());
  w.minutes = w.frames / fps / 60.0;
  const double t0 = frames.front().t, t_last = frames.back().t;

  // The functions that take part: the switched-on ones, and requests that were answered.
  std::vector<AssistFunction> active;
  for (AssistFunction f : kPriorityOrder) {
    bool on = false;
    switch (f) {
      case AssistFunction::obstacle: on = s.obstacle_on; break;
      case AssistFunction::transparency: on = s.transparency_on; break;
      case AssistFunction::walkable: on = s.walkable_on; break;
      case AssistFunction::object: on = s.object_on && s.search_target.empty(); break;
      case AssistFunction::search: on = !s.search_target.empty(); break;
      case AssistFunction::count: break;
    }
    on = on || !of_function(system_messages, f).empty() || !of_function(gt_messages, f).empty();
    if (on) active.push_back(f);
  }

  double longest = 0;
  for (AssistFunction f : active) {
    const Bins bins = make_bins(t0, t_last, s.cycle_s(f));
    longest = std::max(longest, s.cycle_s(f));
    const auto sys = bin_messages(of_function(system_messages, f), bins);
    const auto gt = bin_messages(of_function(gt_messages, f), bins);
    FunctionScore fs_;
    fs_.function = function_name(f);
    fs_.cycles = bins.count;
    fs_.system_messages = static_cast<int>(of_function(system_messages, f).size());
    fs_.gt_messages = static_cast<int>(of_function(gt_messages, f).size());
    for (int k = 0; k < bins.count; ++k) {
      const bool agree = bins_agree(sys[k], gt[k], options.distance_tolerance_m, false, s);
      fs_.agree += agree;
      fs_.exact += bins_agree(sys[k], gt[k], options.distance_tolerance_m, true, s);
      if (!sys[k].empty() || !gt[k].empty()) fs_.spoken += 1, fs_.spoken_agree += agree;
      fs_.hits += bin_hits(sys[k], gt[k], options.distance_tolerance_m, s);
    }
    w.functions.push_back(fs_);
  }
  if (!active.empty()) {
    std::vector<const Message*> sys_all, gt_all;
    for (AssistFunction f : active) {
      for (const Message* m : of_function(system_messages, f)) sys_all.push_back(m);
      for (const Message* m : of_function(gt_messages, f)) gt_all.push_back(m);
    }
    const Bins bins = make_bins(t0, t_last, longest);
    const auto sys = bin_messages(sys_all, bins), gt = bin_messages(gt_all, bins);
    w.all_cycles = bins.count;
    for (int k = 0; k < bins.count; ++k) w.all_agree += bins_agree(sys[k], gt[k], options.distance_tolerance_m, false, s);
  }

  // Glass obstacles the walker comes within 1 m of.
  if (walk_json.contains("glass_obstacles"))
    for (const auto& g : walk_json["glass_obstacles"]) {
      const int cls = g.value("class", 0);
      if (!is_transparent_stuff(cls)) continue;  // cups and bottles stand on tables; the table is the obstacle
      if (!g.contains("first_frame_within_1m") || !g["first_frame_within_1m"].is_number_integer()) continue;
      GlassObstacleScore o;
      o.object = g.value("object", -1);
      o.name = class_key_name(trans_key(cls));
      o.frame_within_1m = g["first_frame_within_1m"].get<int>();
      check(o.frame_within_1m >= 0 && o.frame_within_1m < w.frames,
            "walk.json of '" + w.walk + "': first_frame_within_1m " + std::to_string(o.frame_within_1m) +
                " is outside the frame list");
      int approach = o.frame_within_1m;
      for (int i = 0; i < o.frame_within_1m; ++i)
        if (frames[i].glass_object == o.object && frames[i].glass_distance >= 0 &&
            frames[i].glass_distance <= options.approach_m) {
          approach = i;
          break;
        }
      o.t_approach = frames[approach].t;
      o.t_within_1m = frames[o.frame_within_1m].t;
      if (const Message* m = first_message(system_messages, o.t_approach, warns_of_glass)) {
        o.system_first_t = m->t;
        o.system_first_text = m->text;
        o.system_warned = m->t <= o.t_within_1m + kEps;
      }
      if (const Message* m = first_message(system_messages, o.t_approach,
                                           [&](const Message& x) { return names_class(x, o.name); }))
        o.system_named = m->t <= o.t_within_1m + kEps;
      if (const Message* m = first_message(gt_messages, o.t_approach, warns_of_glass)) {
        o.gt_first_t = m->t;
        o.gt_first_text = m->text;
        o.gt_warned = m->t <= o.t_within_1m + kEps;
      }
      if (o.system_first_t && o.gt_first_t)
        o.delay_cycles = (*o.system_first_t - *o.gt_first_t) / s.cycle_transparency_s;
      w.glass.push_back(o);
    }

  // False glass warnings, per transparency cycle.
  {
    const Bins bins = make_bins(t0, t_last, s.cycle_transparency_s);
    std::vector<int> sys_glass(bins.count, 0), gt_glass(bins.count, 0);
    for (const Message& m : system_messages)
      if (names_glass(m)) ++sys_glass[bins.of(reference_time(m))];
    for (const Message& m : gt_messages)
      if (names_glass(m)) ++gt_glass[bins.of(reference_time(m))];
    std::vector<bool> glass_near(bins.count, false);
    for (const FrameTruth& f : frames)
      if (f.glass_distance >= 0 && f.glass_distance <= options.clear_m) glass_near[bins.of(f.t)] = true;
    for (int k = 0; k < bins.count; ++k) w.false_glass_warnings += sys_glass[k] > 0 && gt_glass[k] == 0 && !glass_near[k];
  }

  SimBenchResult r;
  r.walks.push_back(std::move(w));
  r.summarize();
  return r;
}

SimBenchResult merge_results(const std::vector<SimBenchResult>& results) {
  SimBenchResult r;
  for (const auto& x : results) {
    if (r.mode.empty()) r.mode = x.mode, r.seed = x.seed, r.seed_note = x.seed_note;
    r.walks.insert(r.walks.end(), x.walks.begin(), x.walks.end());
  }
  r.summarize();
  return r;
}

// ---------------------------------------------------------------------------------------------
namespace {
// The fault the pipeline must say for an injected one.
FaultKind expected_fault(const std::string& injected) {
  if (injected == "black") return FaultKind::camera_blocked;
  if (injected == "nodepth") return FaultKind::depth_lost;
  if (injected == "slow") return FaultKind::system_slow;
  if (injected == "drop") return FaultKind::frames_dropped;
  if (injected == "nohaptic") return FaultKind::vibration_lost;
  return FaultKind::camera_lost;  // stall, gone
}
}  // namespace

FaultScore score_faults(const AssistSummary& s, const std::vector<InjectedFault>& plan, double walk_s) {
  FaultScore f;
  const double t0 = s.first_t.value_or(0);
  for (const InjectedFault& p : plan) {
    if (p.from_s + 1.0 > walk_s) continue;  // starts too close to the walk's end to be judged
    const FaultKind k = expected_fault(p.kind);
    double from = t0 + p.from_s;
    const double to = t0 + p.to_s;
    if (p.kind == "nohaptic") {
      // A rumble device's failure shows when a pattern is to be played: judged from the first
      // vibration it failed in the interval; none (no warning then): nothing to say.
      std::optional<double> first;
      for (const Delivery& d : s.deliveries)
        if (d.what == "failed" && d.output.contains("haptic") && d.t >= from - 1e-6 && d.t < to && (!first || d.t < *first))
          first = d.t;
      if (!first) continue;
      from = *first;
    }
    ++f.injected;
    std::optional<double> said, ended;
    for (const FaultEvent& e : s.faults) {
      if (e.kind != k) continue;
      // said: started by then, or already active since before (a fault injected into a lasting one)
      if (!said && (e.state == FaultState::start || e.state == FaultState::repeat) && e.t >= from - 1e-6 &&
          e.t <= to + 1.0)
        said = e.t;
      if (said && !ended && e.state == FaultState::end && e.t >= *said) ended = e.t;
    }
    if (said) {
      const double delay = *said - from;
      f.max_delay_s = std::max(f.max_delay_s, delay);
      if (delay <= 1.0 + 1e-6) ++f.said_within_1s;
    } else {
      f.max_delay_s = std::max(f.max_delay_s, std::min(walk_s, p.to_s + 1.0) - p.from_s);
    }
    f.ends_said += ended.has_value();
  }
  f.started = s.started;
  f.late = s.late;
  f.dropped = s.dropped;
  f.interrupted = s.interrupted;
  return f;
}

namespace {
// Whether DIR holds the complete walk `index` of these options (walk.json is written last).
bool walk_on_disk(const fs::path& dir, const SimBenchOptions& o, uint64_t index) {
  std::error_code ec;
  if (!fs::is_regular_file(dir / "walk.json", ec)) return false;
  try {
    const auto j = nlohmann::json::parse(read_file(dir / "walk.json"));
    return j.at("seed").get<uint64_t>() == o.seed && j.at("walk").get<uint64_t>() == index &&
           j.at("frames").get<int>() == o.frames && std::fabs(j.at("fps").get<double>() - o.fps) < 1e-9 &&
           j.at("size").at(0).get<int>() == o.height && j.at("size").at(1).get<int>() == o.width &&
           j.contains("camera") == o.camera.enabled;
  } catch (const std::exception&) {
    return false;  // unreadable: rendered again
  }
}
}  // namespace

SimBenchResult run_sim_bench(const SimBenchOptions& o, FrameSegmenter* segmenter) {
  check(o.walks >= 1 && o.walks <= kSimBenchMaxWalks,
        "--walks must be in 1.." + std::to_string(kSimBenchMaxWalks) + ", got " + std::to_string(o.walks));
  check(o.frames >= 2 && o.frames <= 100000, "--frames must be in 2..100000, got " + std::to_string(o.frames));
  check(o.height >= 8 && o.width >= 8 && o.height <= 4096 && o.width <= 4096,
        "--size: " + std::to_string(o.height) + "x" + std::to_string(o.width) + " is outside 8..4096");
  o.score.settings.validate();

  // The walks go to --out, or to a temporary folder that is removed at the end.
  fs::path root = o.out;
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      if (!dir.empty()) fs::remove_all(dir, ec);
    }
  } cleanup;
  if (root.empty()) {
    std::random_device rd;
    root = fs::temp_directory_path() / fmt::format("t4t_sim_bench_{}_{}", ::getpid(), rd());
    cleanup.dir = root;
  }
  ensure_directory(root);

  const AssistSettings settings = walk_assist_settings(o.score.settings);
  std::vector<SimBenchResult> per_walk;
  std::optional<ProgressBar> bar;
  if (o.progress) bar.emplace("sim-bench", o.walks, "walk");
  for (int i = 0; i < o.walks; ++i) {
    const uint64_t index = kSimBenchFirstWalk + static_cast<uint64_t>(i);
    const fs::path dir = root / fmt::format("walk_{:06d}", index);
    if (!(o.reuse_walks && walk_on_disk(dir, o, index))) {
      Walk walk = generate_walk(o.seed, index, o.frames, o.fps, o.height, o.width);
      walk.camera = o.camera;
      write_walk(walk, dir, o.threads);
    }
    const std::vector<Message> gt = ground_truth_messages(dir, settings);

    std::vector<Message> system;
    int failed = 0;
    FaultScore fault_score;
    std::unique_ptr<FrameSegmenter> oracle;
    if (!segmenter && (o.oracle_masks || !o.faults.empty())) oracle = std::make_unique<GroundTruthMasks>(dir / "gt");
    FrameSegmenter* seg = segmenter ? segmenter : oracle.get();
    if (seg) {
      AssistOptions ao;
      ao.source = "tum:" + dir.string();
      ao.settings = settings;
      ao.speech = ao.tones = ao.haptic = ao.view = "off";
      ao.log_frames = false;
      if (!o.faults.empty()) {
        ao.faults = o.faults;
        ao.speech = "wav:" + (dir / "speech").string();  // the audio track runs, so its order is measured
        ao.haptic = "log";
      }
      const auto level = spdlog::get_level();
      if (level < spdlog::level::warn) spdlog::set_level(spdlog::level::warn);
      AssistSummary summary;
      try {
        summary = run_assist(ao, seg);
      } catch (...) {
        spdlog::set_level(level);
        throw;
      }
      spdlog::set_level(level);
      if (!o.faults.empty()) fault_score = score_faults(summary, parse_fault_plan(o.faults), o.frames / o.fps);
      system = std::move(summary.messages);
      failed = summary.frames_failed;
      for (Message& m : system)
        if (m.detail.is_object()) m.detail.erase("output");
    } else {
      system = ground_truth_messages(dir, settings);  // sanity: the same engine on the same truth
    }
    write_messages_jsonl(dir / "system_messages.jsonl", system);

    const auto walk_json = nlohmann::json::parse(read_file(dir / "walk.json"));
    SimBenchResult r = score_walk(dir, system, gt, walk_json, o.score);
    r.walks.front().frames_failed = failed;
    r.walks.front().faults = fault_score;
    per_walk.push_back(std::move(r));
    if (o.progress) {
      const SimBenchResult so_far = merge_results(per_walk);
      bar->advance(1, fmt::format("agreement {} recall {}", percent(so_far.overall_agreement()),
                                 so_far.glass_obstacles ? percent(so_far.glass_recall()) : "-"));
    }
  }
  if (bar) bar->finish();

  SimBenchResult result = merge_results(per_walk);
  result.mode = segmenter ? "model" : (o.oracle_masks || !o.faults.empty()) ? "oracle-masks" : "ground-truth";
  result.fault_plan = o.faults;
  result.seed = o.seed;
  result.seed_note = walk_seed_note(o.seed);
  if (!o.out.empty()) {
    write_file_atomically(root / "sim_bench.json", result.to_json().dump(1) + "\n");
    write_file_atomically(root / "sim_bench.md", result.table());
  }
  return result;
}

std::string walk_seed_note(uint64_t seed) {
  if (seed == kTuningWalkSeed) return "seed 0: the decision rules were tuned on these walks (not held out)";
  if (seed == kCheckWalkSeed) return "seed 1: the rules were checked on these walks (not held out)";
  if (seed == kReportWalkSeed) return "seed 7001: held out (the published figures)";
  return fmt::format("seed {}: no choice was made on it", seed);
}

}  // namespace t4t::sim
