#pragma once
// The decision engine: the paper's Algorithm 1 with separate cycles per function.
//
// Every function (obstacle, transparency, count, search, walkable, object) has its own cycle of
// cycle_s seconds. A cycle starts at the first frame after the previous one ended; the first frame
// with t >= start + cycle_s closes it (that frame belongs to the next cycle) and the frames of the
// cycle are averaged. At the close, the function speaks only when
//   (a) its own condition holds on the cycle's average, and
//   (b) no higher-priority function holds on that same average or already spoke at this frame.
// With equal cycles this is exactly Algorithm 1: one message per cycle, by priority
//   1 obstacle:     mean depth < theta_obstacle            -> vibration
//   2 transparency: largest stuff ratio > theta_trans       -> "glass door" | "glass window" | "glass wall"
//   (count: a pending count request                         -> "2 chairs")
//   (search: the searched class is seen                     -> "chair, left, 1.5 metres")
//   3 walkable:     max(R_l, R_f, R_r) > theta_walkable     -> "left" | "forward" | "right"
//   4 object:       otherwise, the nearest object           -> "chair, left, 1.5 metres"
// Edges and ties (all explicit):
//   - comparisons are strict: depth exactly theta_obstacle, a ratio exactly theta_trans or
//     theta_walkable does not fire;
//   - depth 0 is no measurement: a cycle without any valid depth gives no obstacle warning (the
//     decision falls through to transparency; glass often gives no depth);
//   - walkable ties: forward wins, then left, then right;
//   - safety: "forward" (or any direction) is never said while transparent stuff covers more than
//     walkable_block_transparent of that third; the next best open direction is said instead, and
//     when none is open, the glass itself ("glass door, ahead");
//   - nearest object: the smallest mean depth; ties and objects without depth: the larger area;
//   - transparency ties: glass door, then glass wall, then window (the more dangerous first).
// Early warning: obstacle_early_frames consecutive frames each below theta_obstacle warn at once;
// transparency_early_frames consecutive frames each with more than transparency_early_ratio of the view
// glass (all glass classes together) name the glass at once (unless
// another function spoke at that frame: then at the next one). Either waits for its cycle to end without a warning before
// warning early again.
// Mute drops every message (cycles keep running); a function switched off never speaks and never
// suppresses another.
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "t4t/assist/measures.h"
#include "t4t/assist/message.h"
#include "t4t/assist/settings.h"

namespace t4t {

// The average of the frames of one cycle.
struct CycleAggregate {
  int frames = 0;
  double start_t = 0, end_t = 0;
  std::array<double, kNumThirds> walkable{};     // mean R_i
  std::array<double, kNumThirds> stuff_third{};  // mean share of each third that is transparent stuff
  std::array<std::array<double, kNumThirds>, kNumClassKeys> area{};  // mean area fraction of the image
  // Mean over the frames where the cell had valid depth; frames_with_depth == 0: unknown.
  std::array<std::array<double, kNumThirds>, kNumClassKeys> depth_m{};
  std::array<std::array<int, kNumThirds>, kNumClassKeys> frames_with_depth{};
  std::optional<double> obstacle_depth_m;  // mean of the frames with valid depth
  int obstacle_frames = 0;
  std::map<int, std::vector<int>> instance_counts;  // per class key, one count per frame

  double stuff_ratio(int trans_id) const;  // mean share of the image
};

class DecisionEngine {
 public:
  // has_depth false (a colour-only source): the obstacle function is off and says so once.
  explicit DecisionEngine(const AssistSettings& settings, bool has_depth = true);

  // One frame that was measured successfully, at source time t (t never goes backwards here: the
  // pipeline drops such frames). Returns the messages due now (usually none, at most a few), as
  // decisions: their words (Message::text) are left to message_text (t4t/assist/feedback.h).
  std::vector<Message> add_frame(double t, const FrameMeasures& measures);
  // End of the stream: closes the open cycles at time t (the last frame's time).
  std::vector<Message> flush(double t);

  // User requests.
  void set_mute(bool mute) { settings_.mute = mute; }
  void set_enabled(AssistFunction f, bool on);
  void set_search(const std::string& class_name);  // "" = off; throws t4t::Error on an unknown name
  void request_count(const std::string& class_name);  // "" or "objects" = every object class
  // Class keys the pipeline must count instances of in the coming frames (empty: none pending).
  std::vector<int> count_keys() const;

  const AssistSettings& settings() const { return settings_; }
  // New settings for the rest of the run (cycles, thresholds, switches, search target); the open
  // cycles go on with the new lengths. Throws t4t::Error on an invalid one.
  void update_settings(const AssistSettings& settings);
  int muted_messages() const { return muted_; }

 private:
  struct Cycle {
    bool open = false;
    double start_t = 0;
    CycleAggregate sum;  // running sums until closed
  };
  void accumulate(Cycle& c, double t, const FrameMeasures& m) const;
  CycleAggregate average(const Cycle& c, double end_t) const;
  // Whether function f's condition holds on an aggregate (its message if so).
  std::optional<Message> evaluate(AssistFunction f, const CycleAggregate& a) const;
  void close_due(double t, bool force, std::vector<Message>& out, std::array<bool, kNumAssistFunctions>& fired);
  std::optional<Message> object_message(AssistFunction f, const CycleAggregate& a, int only_key) const;
  bool active(AssistFunction f) const;
  void emit(Message m, std::vector<Message>& out);

  AssistSettings settings_;
  bool has_depth_;
  bool said_obstacle_off_ = false;
  // Early warning state: consecutive frames below theta_obstacle (and their depth sum), and whether
  // the last obstacle decision warned (then the next warning waits for the cycle's end).
  int obstacle_streak_ = 0;
  double obstacle_streak_sum_ = 0;
  bool obstacle_warned_ = false;
  // The same for glass: consecutive frames above theta_trans, their ratio sums per stuff class.
  int transparency_streak_ = 0;
  std::array<double, 3> transparency_streak_sum_{};
  bool transparency_warned_ = false;
  void early_transparency(double t, const FrameMeasures& m, std::vector<Message>& out,
                          std::array<bool, kNumAssistFunctions>& fired);
  std::array<Cycle, kNumAssistFunctions> cycles_;
  int search_key_ = -1;
  bool count_pending_ = false;
  std::vector<int> count_request_keys_;
  int muted_ = 0;
};

}  // namespace t4t
