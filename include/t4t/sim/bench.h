#pragma once
// The closed-loop benchmark (t4t sim-bench): generated walks the model has never seen, the
// assistance system run over each walk's TUM RGB-D sequence, and its messages scored against the
// messages the same decision engine gives on the walk's ground truth (exact masks and depth).
//
// Ground truth of a walk: WALK/gt/messages.jsonl, one event-log message line per message
// ({"t", "function", "channel", "text", "detail"}), from the decision engine run over replay:WALK/gt.
//
// Scoring (all of it per walk, then summed over walks):
// - Cycles. Function f with cycle c (settings.cycle_s(f)) has cycles k = 0, 1, ... covering
//   [t0 + k c, t0 + (k+1) c), t0 = the first frame's time, up to the last frame. A message belongs to
//   the cycle that holds the middle of the frames it summarises (detail.cycle.start/end; an early
//   obstacle warning: its own frame). So the system and the ground truth, which share the source
//   timestamps, put the same decision into the same cycle.
// - Two messages agree when their decisions (t4t/assist/message.h) agree in what the walker hears:
//   function, channel, class, blocked_by, counts, and the direction and distance where the wording
//   says them (object.direction / object.distance for objects), a distance within
//   distance_tolerance_m. `exact`: the distance rounded to 0.1 m as spoken, the same. The words are
//   never compared: scoring does not depend on wording.
// - Agreement of a cycle: the system's messages of f in it agree with the ground truth's, one for
//   one in time order. The headline figure is the agreement over the cycles where at least one side
//   spoke ("spoken cycles"): a cycle where both stay silent says nothing about the system (random
//   weights already "agree" on most of them). The old figure over every cycle, silent ones included,
//   is kept beside it under that name.
// - Precision and recall per function: a system message is a hit when it agrees with a ground-truth
//   message of the same cycle (each ground-truth message matched at most once); precision = hits /
//   system messages, recall = hits / ground-truth messages.
//   Overall figures pool the cycles of every active function (obstacle, transparency, walkable,
//   object when switched on; count and search when either side gave one). `all_functions` is the
//   strict view of what the walker hears: per cycle of the longest cycle, every message of every
//   function in it must agree.
// - Every rate comes with its count n and the Wilson 95% interval (t4t/core/stats.h).
// - Glass obstacles: the transparent stuff (glass door, glass wall, window) that walk.json lists with
//   a first_frame_within_1m. A warning about obstacle O is an obstacle message (vibration) or a
//   message that names glass ("glass door" from transparency, "glass door, ahead" from the walkable
//   safety rule), given while O is the glass ahead within approach_m, i.e. from the first frame whose
//   glass_object is O at glass_distance <= approach_m. Recall: the share of obstacles warned at the
//   latest at the first frame within 1 m. A glass message of another glass class ("glass wall" at a
//   glass door) still warns: the walker is told of glass ahead, as a vibration without any name is
//   a warning too. "Named" is the stricter count: a message naming O's own class by the deadline.
//   Both are measured against that deadline, not against the ground truth, which may itself warn
//   late (the "GT recall" beside them).
// - Delay: per obstacle, (system's first warning - ground truth's first warning) in cycles of the
//   transparency function (seconds / cycle_transparency_s); positive = later than the ground truth.
// - False glass warnings: transparency-cycle bins where the system names glass (a transparency
//   message, or a walkable message blocked by glass), the ground truth names none, and no frame of
//   the bin has glass ahead within clear_m; per minute of walk (frames / fps).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "t4t/assist/decision.h"
#include "t4t/assist/pipeline.h"
#include "t4t/assist/segmenter.h"
#include "t4t/assist/settings.h"
#include "t4t/core/fs.h"
#include "t4t/core/stats.h"
#include "t4t/sim/camera.h"

namespace t4t::sim {

// Walk indices of sim-bench runs start here (scene index kWalkIndexBase + kSimBenchFirstWalk + i): far
// from the dataset splits (never seen in training) and from the walks `t4t sim walk` writes by
// default (0, 1, ...; the shipped demo walk among them).
constexpr uint64_t kSimBenchFirstWalk = 100000;
constexpr int kSimBenchMaxWalks = 10000;  // walks per run (--walks)

// The settings the ground truth of a walk uses: `settings` with the walk's depth scale (1000).
AssistSettings walk_assist_settings(AssistSettings settings);

// The messages the decision engine gives on the walk's ground truth (replay:WALK/gt, exact depth).
std::vector<Message> ground_truth_messages(const fs::path& walk_dir, const AssistSettings& settings);
// Writes WALK/gt/messages.jsonl (default settings, configs/assist.yaml) and returns its messages.
std::vector<Message> write_ground_truth_messages(const fs::path& walk_dir, const AssistSettings& settings = {});

// Event-log message lines, one JSON object per line; reading throws t4t::Error naming file and line.
void write_messages_jsonl(const fs::path& path, const std::vector<Message>& messages);
std::vector<Message> read_messages_jsonl(const fs::path& path);

struct ScoreOptions {
  AssistSettings settings;          // its cycles and switches define the cycles scored
  double distance_tolerance_m = 0.5;  // a spoken distance may differ this much and still agree
  double approach_m = 5.0;            // warnings about a glass obstacle count from this distance on
  double clear_m = 3.0;               // no glass ahead within this: a glass message is a false warning
};

struct FunctionScore {
  std::string function;
  int cycles = 0, agree = 0, exact = 0;  // every cycle, silent ones included
  int spoken = 0, spoken_agree = 0;      // the cycles where the system or the ground truth spoke
  int gt_messages = 0, system_messages = 0;
  int hits = 0;                          // system messages matched with an agreeing ground-truth one
  Proportion spoken_agreement() const { return {spoken_agree, spoken}; }
  Proportion precision() const { return {hits, system_messages}; }
  Proportion recall() const { return {hits, gt_messages}; }
  Proportion agreement_with_silence() const { return {agree, cycles}; }
  // (the old figures, silent cycles included; 1 without cycles)
  double agreement() const { return cycles > 0 ? static_cast<double>(agree) / cycles : 1.0; }
  double exact_agreement() const { return cycles > 0 ? static_cast<double>(exact) / cycles : 1.0; }
  void add(const FunctionScore& o);
};

struct GlassObstacleScore {
  int object = -1;
  std::string name;                 // spoken class name ("glass door")
  int frame_within_1m = -1;
  double t_approach = 0, t_within_1m = 0;
  bool system_warned = false, gt_warned = false;  // at the latest at t_within_1m
  bool system_named = false;                        // ... by a message naming O's own class
  std::optional<double> system_first_t, gt_first_t;
  std::string system_first_text, gt_first_text;
  std::optional<double> delay_cycles;  // both first warnings known
};

// Injected faults (sim-bench --faults): whether each was said within 1 s of its start, and what
// became of the messages on the audio track.
struct FaultScore {
  int injected = 0, said_within_1s = 0, ends_said = 0;
  double max_delay_s = 0;         // from an injected fault's start to its announcement
  int started = 0, late = 0, dropped = 0, interrupted = 0;  // sounds; late: after its cycle (must be 0)
  void add(const FaultScore& o);
  nlohmann::json to_json() const;
};

struct WalkScore {
  std::string walk;
  FaultScore faults;
  int frames = 0, frames_failed = 0;  // frames the system could not use
  double minutes = 0;
  std::vector<FunctionScore> functions;  // active functions, priority order
  int all_cycles = 0, all_agree = 0;     // the strict every-function view
  std::vector<GlassObstacleScore> glass;
  int false_glass_warnings = 0;
  nlohmann::json to_json() const;
};

struct SimBenchResult {
  std::string mode;  // "model" | "ground-truth" | "oracle-masks"
  uint64_t seed = 0;
  std::string seed_note;  // whether the walks' seed was used for choices (t4t/sim/seeds.h)
  std::vector<WalkScore> walks;
  std::string fault_plan;  // sim-bench --faults; "" = none
  FaultScore faults;
  // Summed over walks (summarize()).
  std::vector<FunctionScore> functions;
  FunctionScore overall;  // every function's cycles pooled
  int cycles = 0, agree = 0, exact = 0, all_cycles = 0, all_agree = 0;
  int glass_obstacles = 0, glass_warned = 0, glass_named = 0, gt_glass_warned = 0;
  int false_glass_warnings = 0;
  double minutes = 0;
  std::vector<double> delays_cycles;
  double overall_agreement() const { return cycles > 0 ? static_cast<double>(agree) / cycles : 1.0; }
  double exact_agreement() const { return cycles > 0 ? static_cast<double>(exact) / cycles : 1.0; }
  double all_functions_agreement() const { return all_cycles > 0 ? static_cast<double>(all_agree) / all_cycles : 1.0; }
  double glass_recall() const { return glass_obstacles > 0 ? static_cast<double>(glass_warned) / glass_obstacles : 1.0; }
  Proportion glass_recall_rate() const { return {glass_warned, glass_obstacles}; }
  Proportion glass_named_rate() const { return {glass_named, glass_obstacles}; }
  double glass_named_recall() const {
    return glass_obstacles > 0 ? static_cast<double>(glass_named) / glass_obstacles : 1.0;
  }
  double false_warnings_per_minute() const { return minutes > 0 ? false_glass_warnings / minutes : 0.0; }
  double mean_delay_cycles() const;  // 0 when none

  void summarize();  // recomputes the sums from `walks`
  nlohmann::json to_json() const;
  std::string table() const;  // Markdown: per function, then the glass numbers, then per walk
};

// Whether two messages agree (see above); `heard` gives the wording switches (object.direction,
// object.distance): what the walker is not told is not compared.
bool messages_agree(const Message& a, const Message& b, double distance_tolerance_m, bool exact = false,
                    const AssistSettings& heard = AssistSettings{});

// Scores one walk; `walk_json` is WALK/walk.json parsed.
SimBenchResult score_walk(const fs::path& walk_dir, const std::vector<Message>& system_messages,
                          const std::vector<Message>& gt_messages, const nlohmann::json& walk_json,
                          const ScoreOptions& options = {});
// All walks of several results in one, summed.
SimBenchResult merge_results(const std::vector<SimBenchResult>& results);

struct SimBenchOptions {
  int walks = 20;
  uint64_t seed = 0;
  int frames = 150;
  double fps = 10;
  int height = 240, width = 320;
  int threads = 0;        // rendering threads
  fs::path out;           // where the walks go; empty = a temporary folder, removed afterwards
  // With `out`: a walk already complete there (walk.json of the same seed, index, frames, fps and
  // size) is used as it is, not rendered again: several modes or models scored on the same walks.
  bool reuse_walks = false;
  CameraSensorOptions camera;  // --camera: a small-sensor webcam's degradation of the frames (t4t/sim/camera.h)
  ScoreOptions score;
  // With a null segmenter: run the system over the TUM sequence (sensor depth) with the exact masks
  // as its "segmentation" instead of over the ground-truth replay. This isolates what the depth
  // sensor alone changes (glass gives no depth), with perfect segmentation.
  bool oracle_masks = false;
  bool progress = true;   // a ProgressBar over walks on stderr
  // Fault injection over every walk (parse_fault_plan, seconds from the walk's first frame): the
  // system then runs with the exact masks (oracle) unless a segmenter is given, and speaks to WAV
  // files, so that the announcements and the audio track's order are measured.
  std::string faults;
};

// Generates the walks (seed `seed`, walk indices kSimBenchFirstWalk + 0..walks-1), runs the assistance
// system over each walk's TUM sequence with `segmenter` (null: over the ground-truth replay, a sanity
// mode that must agree everywhere; or see oracle_masks), scores and sums. result.mode is "model",
// "ground-truth" or "oracle-masks". With `out` set, also writes OUT/sim_bench.json,
// OUT/sim_bench.md and per walk WALK/system_messages.jsonl.
SimBenchResult run_sim_bench(const SimBenchOptions& options, FrameSegmenter* segmenter);

// How one run met an injected fault plan (walk_s: the walk's length in seconds).
FaultScore score_faults(const AssistSummary& summary, const std::vector<InjectedFault>& plan, double walk_s);

}  // namespace t4t::sim
