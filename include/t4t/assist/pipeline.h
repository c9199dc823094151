#pragma once
// The assistance loop, top to bottom for every frame:
//   source -> (segmenter) -> per-frame measures -> cycle aggregation and decision -> feedback, view
// with the time of each stage (acquisition, segmentation, decision, feedback) measured per frame,
// written to the event log and summarised at the end beside the paper's numbers.
#include <atomic>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "t4t/core/stats.h"
#include "t4t/assist/control.h"
#include "t4t/assist/decision.h"
#include "t4t/assist/faults.h"
#include "t4t/assist/feedback.h"
#include "t4t/assist/segmenter.h"
#include "t4t/assist/settings.h"
#include "t4t/assist/source.h"
#include "t4t/assist/view.h"

namespace t4t {

// A user request at a source time: "mute", "unmute", "on FUNCTION", "off FUNCTION",
// "search CLASS", "search off", "count [CLASS]".
struct UserCommand {
  double t = 0;
  std::string command;
};
// Reads "SECONDS COMMAND" lines (# comments); throws t4t::Error naming the file and line.
std::vector<UserCommand> load_user_commands(const std::filesystem::path& path);
void apply_user_command(DecisionEngine& engine, const std::string& command);  // throws on a bad one

// Watches a running pipeline (the phone page of `t4t assist --serve`, an embedding program). Called
// on the pipeline's thread: it must return at once (copy what it needs, never block or wait on a
// client), so that the walker's feedback is never delayed by it.
class AssistObserver {
 public:
  virtual ~AssistObserver() = default;
  // After each frame worked on: the frame, its two masks, the measures, the last message said, and
  // live figures {"fps", "latency_median_ms", "latency_p95_ms", "frames_dropped", "frames"}.
  virtual void on_frame(const Frame& frame, const FrameSegmentation& masks, const FrameMeasures& measures,
                        const std::string& last_message, const nlohmann::json& stats) {}
  // Every event-log line as it is written (messages, commands, prompts, faults, deliveries, session,
  // summary), whether or not an event log file is kept.
  virtual void on_event(const nlohmann::ordered_json& line) {}
  // The settings in force, at the start and after each change (YAML in the layout of configs/assist.yaml).
  virtual void on_settings(const AssistSettings& settings) {}
};

struct AssistOptions {
  std::string source;            // camera:0 | tum:DIR | pairs:DIR | video:FILE | replay:DIR
  AssistSettings settings;
  std::string events_path;       // JSON-lines event log; "" = none
  std::string view = "off";      // window | DIR | FILE.mp4 | FILE.avi | off
  std::string speech = "off";    // audio | wav:DIR | off
  std::string tones = "auto";    // audio | wav:DIR | off | auto (= where speech goes)
  std::string haptic = "auto";   // auto | evdev:/dev/input/eventN | log | off (auto: a rumble
                                 // device, else the vibration patterns as tones on the audio)
  std::vector<UserCommand> commands;
  int max_frames = 0;            // 0 = the whole stream
  bool log_frames = true;        // one event-log line per frame (timing, measures, errors)
  std::string faults;            // fault injection plan (parse_fault_plan), "" = none
  // Play a recording in real time on a capture thread, newest frame winning (live sources always
  // run so). Off: a recording is worked through frame by frame, on its own timestamps.
  bool realtime = false;
  double heartbeat_s = 0.1;      // live: how long without a frame before a heartbeat
  const std::atomic<bool>* stop = nullptr;  // set (e.g. by SIGINT/SIGTERM) to finish cleanly
  std::string thermal_dir = "/sys/class/thermal";  // live only; "" = not watched
  // Live control inputs (make_control_input): "stdin", "evdev:/dev/input/eventN", "voice[:...]".
  std::vector<std::string> controls;
  // More commands from outside (an embedding program, the web page): drained like the inputs'.
  // A ControlCommand whose command is "settings" carries new settings as YAML in `say`: they are
  // validated like a settings file and, if valid, take effect at once (cycles, thresholds, switches).
  CommandQueue* extra_commands = nullptr;
  AssistObserver* observer = nullptr;
};

struct StageTiming {
  std::string stage;             // acquisition | segmentation | decision | feedback | view
  double mean_ms = 0, median_ms = 0, p95_ms = 0, max_ms = 0;
  double paper_ms = -1;          // the paper's laptop (-1: not reported)
};

struct AssistSummary {
  int frames = 0, frames_ok = 0, frames_failed = 0;
  std::optional<double> first_t;            // the stream's first time (frame or heartbeat)
  std::vector<std::string> errors;          // one per failed frame
  std::vector<Message> messages;            // every message given, in order
  std::map<std::string, int> messages_per_function;
  int muted = 0;
  int commands = 0, commands_refused = 0;   // live and file commands applied / answered as impossible
  std::vector<StageTiming> timing;
  double total_mean_ms = 0;
  // Safety: faults, what became of each message, and the end-to-end latency.
  int frames_dropped = 0;                   // replaced by a newer frame while the pipeline was busy
  int heartbeats = 0;                       // moments without any frame (a stalled or lost source)
  std::vector<FaultEvent> faults;           // every start, repeat and end
  std::vector<std::string> faults_at_end;   // still active when the run ended
  std::vector<Delivery> deliveries;
  int started = 0, vibrated = 0, interrupted = 0, dropped = 0, replaced = 0, failed = 0;
  int late = 0;                             // started later than its cycle after its decision (0 by design)
  int held_back = 0;                        // interrupted for the wearer's command (talk button held, wake word heard)
  double latency_median_ms = 0, latency_p95_ms = 0;  // capture to feedback start, per message
  int latency_n = 0;
  bool stopped = false;                     // ended by a stop request (signal)
  bool live = false;                        // ran on a capture thread in real time
  // The faults that make the run end on a fault (a colour-only source's no_depth is not one).
  bool ended_on_fault() const;
  nlohmann::json to_json() const;
  // A Markdown table of the stage timings beside the paper's 0.14 / 101.5 / 74.47 ms.
  std::string timing_table() const;
};

class AssistPipeline {
 public:
  // `segmenter` may be null only for a source that brings its own masks (replay). The pipeline
  // does not own it.
  AssistPipeline(const AssistOptions& options, FrameSegmenter* segmenter);
  ~AssistPipeline();  // stops the watchdog and the inputs, also when run() ended by an exception
  // For tests and embedding: replace a sink made from the options (null = that channel off).
  void set_haptic(std::unique_ptr<HapticSink> haptic);
  AssistSummary run();

 private:
  void process(Frame& frame, AssistSummary& summary);
  double now(const Frame* frame);
  void faults(const std::vector<FaultEvent>& events, AssistSummary& summary);
  void record_fault(const FaultEvent& e, AssistSummary& summary);
  void deliveries(AssistSummary& summary);
  // Live commands: the inputs' queue, the due --commands lines; each applied and answered at once.
  void apply_commands(double t, AssistSummary& summary);
  void apply_control(const ControlCommand& c, double t, AssistSummary& summary);
  void emit(const nlohmann::ordered_json& line);  // the event log and the observer

  AssistOptions options_;
  FrameSegmenter* segmenter_;
  std::unique_ptr<FrameSource> source_;
  std::vector<InjectedFault> fault_plan_;  // --faults, parsed
  std::unique_ptr<DecisionEngine> engine_;
  std::unique_ptr<Feedback> feedback_;
  std::unique_ptr<EventLog> log_;
  std::unique_ptr<ViewSink> view_;
  std::unique_ptr<HapticSink> haptic_override_;
  bool haptic_overridden_ = false;
  // per stage, per good frame (and decision + feedback + view per frame): bounded, for all-day runs
  std::vector<BoundedSample> stage_ms_;
  BoundedSample logic_ms_;
  double last_t_ = 0;
  bool have_last_t_ = false;
  size_t next_command_ = 0;
  std::string last_text_;
  std::unique_ptr<FaultMonitor> monitor_;
  bool live_ = false;
  std::atomic<double> virtual_now_{0};
  std::atomic<double> first_frame_t_{0};  // the run's first frame (fault injection's time base)
  CommandQueue queue_;
  std::vector<std::unique_ptr<ControlInput>> inputs_;
  double speech_gain_ = 1;
  int speech_rate_wpm_ = 175;
  double tone_volume_ = 0.8;
  double last_thermal_t_ = -1e9;
  BoundedSample latencies_ms_;
  std::deque<double> recent_latencies_ms_;  // the last 200, for the live figures
  std::deque<double> recent_t_;
  // Live: a watchdog thread says "system slow" while one frame takes too long (the frame loop is
  // stuck in the model then, and cannot say it itself).
  void watchdog_loop();
  std::atomic<double> busy_since_{-1};
  std::atomic<bool> done_{false}, slow_active_{false};
  std::atomic<bool> applying_commands_{false};  // apply_commands at work (the feedback's worker asks)
  std::mutex watchdog_mu_;
  std::vector<FaultEvent> watchdog_said_;
  std::thread watchdog_;
};

// Opens the source and sinks, runs the whole stream, returns counts and the timing summary.
AssistSummary run_assist(const AssistOptions& options, FrameSegmenter* segmenter);

}  // namespace t4t
