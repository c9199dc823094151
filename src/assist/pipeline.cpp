#include "t4t/assist/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sstream>
#include <thread>

#include <opencv2/core.hpp>

#include <spdlog/spdlog.h>

#include "t4t/assist/measures.h"
#include "t4t/assist/voice.h"
#include "t4t/core/error.h"
#include "t4t/core/fs.h"

namespace t4t {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

enum Stage { kAcquisition, kSegmentation, kDecision, kFeedback, kView, kNumStages };
constexpr const char* kStageNames[kNumStages] = {"acquisition", "segmentation", "decision", "feedback", "view"};
// The paper's laptop: acquisition 0.14 ms, segmentation 101.5 ms, assistance logic 74.47 ms: everything
// after the segmentation, which here is decision + feedback + view (the "assistance logic" row).
constexpr double kPaperMs[kNumStages] = {0.14, 101.5, -1, -1, -1};
constexpr double kPaperAssistanceLogicMs = 74.47;

// --faults nohaptic:FROM-TO: the rumble device fails over those seconds of the run (from its first
// frame), as an unplugged gamepad does.
class FailingHapticSink : public HapticSink {
 public:
  FailingHapticSink(std::unique_ptr<HapticSink> inner, std::vector<InjectedFault> windows,
                    const std::atomic<double>* first_t)
      : inner_(std::move(inner)), windows_(std::move(windows)), first_t_(first_t) {}
  void vibrate(const VibrationPattern& pattern, const Message& message) override {
    const double rel = message.t - first_t_->load();
    for (const auto& w : windows_)
      if (rel + 1e-9 >= w.from_s && rel < w.to_s) throw Error(describe() + ": no device (injected nohaptic)");
    inner_->vibrate(pattern, message);
  }
  std::string describe() const override { return inner_->describe(); }
  bool is_device() const override { return inner_->is_device(); }

 private:
  std::unique_ptr<HapticSink> inner_;
  std::vector<InjectedFault> windows_;
  const std::atomic<double>* first_t_;
};

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

StageTiming stats(const std::string& stage, const BoundedSample& v, double paper) {
  StageTiming t;
  t.stage = stage;
  t.paper_ms = paper;
  if (v.count() == 0) return t;
  t.mean_ms = v.mean();
  t.median_ms = v.quantile(0.5);
  t.p95_ms = v.quantile(0.95);
  t.max_ms = v.max();
  return t;
}

bool uses_channel(const AssistSettings& s, FeedbackChannel c) {
  for (auto ch : s.channels)
    if (ch == c) return true;
  return false;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
std::vector<UserCommand> load_user_commands(const std::filesystem::path& path) {
  std::istringstream in(read_file(path));
  std::vector<UserCommand> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    const auto sp = line.find_first_of(" \t");
    UserCommand c;
    bool ok = sp != std::string::npos;
    if (ok) {
      try {
        size_t used = 0;
        c.t = std::stod(line.substr(0, sp), &used);
        ok = used == sp;
      } catch (const std::exception&) {
        ok = false;
      }
    }
    if (!ok)
      throw Error(path.string() + ":" + std::to_string(n) + ": expected 'SECONDS COMMAND' (e.g. '4.0 count chair'), got '" +
                  line + "'");
    c.command = trim(line.substr(sp));
    out.push_back(c);
  }
  return out;
}

void apply_user_command(DecisionEngine& engine, const std::string& command) {
  const std::string c = trim(command);
  const auto sp = c.find(' ');
  const std::string verb = c.substr(0, sp), arg = sp == std::string::npos ? "" : trim(c.substr(sp + 1));
  if (verb == "mute" && arg.empty()) return engine.set_mute(true);
  if (verb == "unmute" && arg.empty()) return engine.set_mute(false);
  if ((verb == "on" || verb == "off") && !arg.empty()) return engine.set_enabled(parse_function(arg), verb == "on");
  if (verb == "search") return engine.set_search(arg);
  if (verb == "count") return engine.request_count(arg);
  throw Error("unknown user command '" + command +
              "'; expected mute, unmute, on FUNCTION, off FUNCTION, search CLASS, search off, count [CLASS]");
}

// ---------------------------------------------------------------------------------------------
nlohmann::json AssistSummary::to_json() const {
  nlohmann::json timing_json = nlohmann::json::object();
  for (const auto& t : timing)
    timing_json[t.stage] = {{"mean_ms", t.mean_ms}, {"median_ms", t.median_ms}, {"p95_ms", t.p95_ms},
                            {"max_ms", t.max_ms}, {"paper_ms", t.paper_ms < 0 ? nlohmann::json(nullptr) : nlohmann::json(t.paper_ms)}};
  return {{"frames", frames},
          {"frames_ok", frames_ok},
          {"frames_failed", frames_failed},
          {"messages", messages.size()},
          {"messages_per_function", messages_per_function},
          {"muted", muted},
          {"timing_ms", timing_json},
          {"total_mean_ms", total_mean_ms},
          {"paper_total_ms", 176.11},
          {"live", live},
          {"frames_dropped", frames_dropped},
          {"heartbeats", heartbeats},
          {"faults_started", std::count_if(faults.begin(), faults.end(),
                                           [](const FaultEvent& e) { return e.state == FaultState::start; })},
          {"faults_at_end", faults_at_end},
          {"delivery",
           {{"started", started}, {"vibrated", vibrated}, {"interrupted", interrupted}, {"dropped", dropped},
            {"replaced", replaced}, {"failed", failed}, {"late", late},
            {"interrupted_by_talk", held_back}}},
          {"latency_ms", {{"median", latency_median_ms}, {"p95", latency_p95_ms}, {"n", latency_n}, {"paper", 176.11}}},
          {"stopped", stopped}};
}

bool AssistSummary::ended_on_fault() const {
  for (const auto& f : faults_at_end)
    if (f != fault_name(FaultKind::no_depth)) return true;
  return false;
}

std::string AssistSummary::timing_table() const {
  std::string s = "| stage | mean ms | median ms | p95 ms | max ms | paper ms |\n|---|---:|---:|---:|---:|---:|\n";
  char buf[256];
  auto row = [&](const StageTiming& t) {
    char paper[32] = "-";
    if (t.paper_ms >= 0) std::snprintf(paper, sizeof paper, "%.2f", t.paper_ms);
    std::snprintf(buf, sizeof buf, "| %s | %.3f | %.3f | %.3f | %.3f | %s |\n", t.stage.c_str(), t.mean_ms,
                  t.median_ms, t.p95_ms, t.max_ms, paper);
    s += buf;
  };
  for (const auto& t : timing)
    if (t.stage != "assistance logic") row(t);
  std::snprintf(buf, sizeof buf, "| total | %.3f | | | | 176.11 |\n", total_mean_ms);
  s += buf;
  for (const auto& t : timing)
    if (t.stage == "assistance logic") row(t);
  s += "(paper: acquisition 0.14, segmentation 101.5, assistance logic 74.47 ms on its laptop, its assistance "
       "logic being everything after the segmentation; here decision = measures + aggregation + Algorithm 1, "
       "feedback = speech/tone/vibration output, view = the overlay; the assistance logic row is their sum per frame)\n";
  std::snprintf(buf, sizeof buf,
                "\nlatency, capture to feedback start: median %.1f ms, p95 %.1f ms over %d messages (paper: 176 ms "
                "per frame); frames dropped while busy: %d\n",
                latency_median_ms, latency_p95_ms, latency_n, frames_dropped);
  s += buf;
  std::snprintf(buf, sizeof buf,
                "feedback: %d sounds started, %d vibrations, %d interrupted by a warning, %d by the talk button, "
                "%d dropped (too old), %d replaced by a newer one, %d failed, %d late\n",
                started, vibrated, interrupted, held_back, dropped, replaced, failed, late);
  s += buf;
  return s;
}

// ---------------------------------------------------------------------------------------------
AssistPipeline::AssistPipeline(const AssistOptions& options, FrameSegmenter* segmenter)
    : options_(options), segmenter_(segmenter) {
  options_.settings.validate();
  source_ = open_source(options_.source, options_.settings);
  if (!source_->has_masks() && !segmenter_)
    throw Error("source '" + options_.source +
                "' needs a segmentation model (--model/--checkpoint); only replay:DIR brings its own masks");
  if (!options_.faults.empty())
    fault_plan_ = parse_fault_plan(options_.faults);
  if (!fault_plan_.empty()) source_ = make_fault_injecting_source(std::move(source_), fault_plan_);
  // Live sources (and recordings played in real time) run on a capture thread, newest frame winning.
  live_ = options_.realtime || source_->clock().has_value();
  if (live_) source_ = make_latest_frame_source(std::move(source_), !source_->clock().has_value(), options_.heartbeat_s);
  engine_ = std::make_unique<DecisionEngine>(options_.settings, source_->has_depth());
  monitor_ = std::make_unique<FaultMonitor>(options_.settings, source_->has_depth());
  std::stable_sort(options_.commands.begin(), options_.commands.end(),
                   [](const UserCommand& a, const UserCommand& b) { return a.t < b.t; });
  stage_ms_.assign(kNumStages, BoundedSample());
}

AssistPipeline::~AssistPipeline() {
  done_ = true;
  if (watchdog_.joinable()) watchdog_.join();
  for (auto& in : inputs_) in->stop();
  // the feedback's worker asks queue_ (declared after it, so destroyed before it) whether the talk
  // button is held: joined here, while everything it reads is alive
  feedback_.reset();
}

void AssistPipeline::set_haptic(std::unique_ptr<HapticSink> haptic) {
  haptic_override_ = std::move(haptic);
  haptic_overridden_ = true;
}

// The pipeline's clock: a live source's own clock, else the time of the frames worked through.
double AssistPipeline::now(const Frame* frame) {
  if (live_) {
    if (auto c = source_->clock()) return *c;
  }
  if (frame && frame->t > virtual_now_) virtual_now_ = frame->t;
  return virtual_now_;
}

// A fault event on stderr, in the event log and in the summary (not yet said).
void AssistPipeline::record_fault(const FaultEvent& e, AssistSummary& summary) {
  const std::string text = fault_text(e.kind, e.state);
  if (e.state == FaultState::start) spdlog::warn("assist: fault {}: {} ({})", fault_name(e.kind), text, e.reason);
  else if (e.state == FaultState::end) spdlog::info("assist: fault {} ended: {}", fault_name(e.kind), text);
  emit({{"t", e.t},
        {"fault", fault_name(e.kind)},
        {"state", fault_state_name(e.state)},
        {"since", e.since},
        {"text", text},
        {"reason", e.reason}});
  summary.faults.push_back(e);
}

void AssistPipeline::faults(const std::vector<FaultEvent>& events, AssistSummary& summary) {
  for (const FaultEvent& e : events) {
    const bool muted = engine_->settings().mute;
    record_fault(e, summary);
    // Muted, a fault's start and end are still said (silence must not hide a broken system); its
    // repeats wait for unmute.
    if (!(muted && e.state == FaultState::repeat)) feedback_->announce(e, e.t);
  }
}

void AssistPipeline::deliveries(AssistSummary& summary) {
  for (Delivery& d : feedback_->take_deliveries()) {
    {
      nlohmann::ordered_json line = {{"t", d.t}, {"delivery", d.what}, {"key", d.key}, {"text", d.text},
                                     {"decided_t", d.decided_t}};
      if (d.latency_ms >= 0) line["latency_ms"] = d.latency_ms;
      if (!d.output.is_null()) line["output"] = nlohmann::ordered_json(d.output);
      emit(line);
    }
    if (d.what == "started" || d.what == "vibrated") {
      (d.what == "started" ? summary.started : summary.vibrated) += 1;
      const bool fault = d.key.rfind("fault:", 0) == 0;
      if (d.latency_ms >= 0 && !fault) {
        latencies_ms_.add(d.latency_ms);
        recent_latencies_ms_.push_back(d.latency_ms);
        if (recent_latencies_ms_.size() > 200) recent_latencies_ms_.pop_front();
      }
      // said later than its cycle after its decision: must never happen (such a sound is dropped)
      if (!fault) {
        AssistFunction f = AssistFunction::object;
        try {
          f = parse_function(d.key);
        } catch (const Error&) {
        }
        if (d.t - d.decided_t > options_.settings.cycle_s(f) + 1e-6) ++summary.late;
      }
    }
    if (d.what == "interrupted") ++(d.output.contains("by") ? summary.held_back : summary.interrupted);
    if (d.what == "dropped") ++summary.dropped;
    if (d.what == "replaced") ++summary.replaced;
    if (d.what == "failed") ++summary.failed;
    // An output that fails is a fault too; one that plays again ends it. The rumble device has its
    // own (its patterns are played as tones meanwhile): a sound that plays does not end it.
    if (d.what == "failed" || d.what == "started" || d.what == "vibrated") {
      std::string why;
      if (d.what == "failed" && d.output.contains("error") && d.output["error"].is_string()) why = d.output["error"];
      const double at = std::max(d.t, now(nullptr));
      const bool failed = d.what == "failed";
      faults(d.output.contains("haptic") ? monitor_->vibration(at, failed, why) : monitor_->output(at, failed, why), summary);
    }
    summary.deliveries.push_back(std::move(d));
  }
}

AssistSummary AssistPipeline::run() {
  const AssistSettings& s = options_.settings;
  std::string tones = options_.tones;
  if (tones == "auto") tones = options_.speech;
  const bool want_vibration = uses_channel(s, FeedbackChannel::vibration);
  auto haptic = haptic_overridden_ ? std::move(haptic_override_)
                                   : (want_vibration ? make_haptic_sink(options_.haptic) : nullptr);
  if (haptic) {
    std::vector<InjectedFault> windows;
    for (const auto& f : fault_plan_)
      if (f.kind == "nohaptic") windows.push_back(f);
    if (!windows.empty()) haptic = std::make_unique<FailingHapticSink>(std::move(haptic), std::move(windows), &first_frame_t_);
  }
  // auto without a rumble device: the vibration patterns become tones on the audio output.
  const bool as_tone = !haptic_overridden_ && want_vibration && options_.haptic == "auto" && !haptic;
  auto tone_out = uses_channel(s, FeedbackChannel::tone) || as_tone ? make_audio_out(tones) : nullptr;
  feedback_ = std::make_unique<Feedback>(s, make_audio_out(options_.speech), std::move(tone_out), std::move(haptic),
                                         as_tone);
  if (want_vibration && !feedback_->haptic() && options_.haptic != "off") {
    if (feedback_->vibration_as_tone() && feedback_->has_audio())
      spdlog::info("assist: no rumble device: obstacle warnings are played as tones");
    else
      spdlog::warn("assist: obstacle warnings reach no device (haptic '{}', no audio): only the event log has them",
                   options_.haptic);
  }
  bool voice = false, device = false;
  for (const auto& spec : options_.controls) {
    voice = voice || spec == "voice" || spec.rfind("voice:", 0) == 0;
    device = device || spec.rfind("evdev:", 0) == 0;
  }
  check(!voice || !s.voice.push_to_talk || device,
        "--control voice with control.voice.push_to_talk: true also needs the device of its talk button "
        "(--control evdev:/dev/input/eventN, a button mapped to 'talk' in control.buttons): the voice would never listen");
  for (const auto& spec : options_.controls) {
    inputs_.push_back(make_control_input(spec, s));
    spdlog::info("assist: control: {}", inputs_.back()->describe());
  }
  // While the wearer gives a command, sentences wait so that the words are heard; warnings still
  // play. Push-to-talk: the button held (not past push_to_talk_max_s: a stuck one). Wake word: an
  // utterance that began with it, until it is decoded (at most an utterance's 6 s).
  if (voice && s.voice.push_to_talk) {
    feedback_->set_listening([this, max_s = s.voice.push_to_talk_max_s](double t) {
      const std::optional<double> since = queue_.talk_held_since(t);
      return since && t - *since < max_s;
    });
  } else if (voice) {
    std::vector<const VoiceInput*> voices;
    for (const auto& in : inputs_)
      if (const auto* v = dynamic_cast<const VoiceInput*>(in.get())) voices.push_back(v);
    // ... and then until the pipeline has taken its command from the queue and acknowledged it
    // (the acknowledgement comes first, rather than cutting a sentence that had just begun)
    feedback_->set_listening([this, voices](double) {
      return std::any_of(voices.begin(), voices.end(), [](const VoiceInput* v) { return v->addressed(); }) ||
             queue_.size() > 0 || applying_commands_;
    }, "wake word");
  }
  if (live_) {
    feedback_->start_worker([this] { return now(nullptr); });
    watchdog_ = std::thread([this] { watchdog_loop(); });
  }
  if (!options_.events_path.empty()) log_ = std::make_unique<EventLog>(options_.events_path);
  view_ = make_view_sink(options_.view, s.source_fps);
  speech_rate_wpm_ = s.speech_rate_wpm;
  tone_volume_ = s.tone_volume;
  for (auto& in : inputs_) {
    // the voice must not take the system's own speech for a command
    if (auto* voice = dynamic_cast<VoiceInput*>(in.get()))
      voice->set_system_speaking([this](double t) { return feedback_->speaking_at(t); });
    in->start(queue_, [this] { return now(nullptr); });
  }
  if (options_.observer) options_.observer->on_settings(engine_->settings());
  spdlog::info("assist: {}", source_->describe());
  emit({{"session",
                  {{"source", options_.source},
                   {"describe", source_->describe()},
                   {"has_depth", source_->has_depth()},
                   {"depth_scale", source_->depth_scale()},
                   {"timestamps", source_->has_timestamps() ? "source" : "clock"},
                   {"live", live_},
                   {"faults_injected", options_.faults}}}});

  AssistSummary summary;
  summary.live = live_;
  for (;;) {
    if (options_.stop && options_.stop->load()) {
      summary.stopped = true;
      spdlog::info("assist: stop requested; finishing");
      break;
    }
    if (options_.max_frames > 0 && summary.frames >= options_.max_frames) break;
    const auto t0 = Clock::now();
    std::optional<Frame> frame = source_->next();
    const double acquisition_ms = ms_since(t0);
    if (!frame) break;
    if (!summary.first_t) summary.first_t = frame->t, first_frame_t_ = frame->t;
    if (frame->heartbeat) {
      // Nothing came: the silence itself is what the monitor must see.
      ++summary.heartbeats;
      FaultObservation o;
      o.error = frame->error;
      const double t = live_ ? now(nullptr) : now(&*frame);
      apply_commands(t, summary);
      faults(monitor_->observe(t, o), summary);
      feedback_->advance(t);
      deliveries(summary);
      continue;
    }
    ++summary.frames;
    summary.frames_dropped += frame->dropped_before;
    stage_ms_[kAcquisition].add(acquisition_ms);
    process(*frame, summary);
    if (live_ && !options_.thermal_dir.empty() && s.fault_thermal_c > 0) {
      const double t = now(nullptr);
      if (t - last_thermal_t_ >= 5.0) {
        last_thermal_t_ = t;
        if (auto c = read_max_temperature_c(options_.thermal_dir)) faults(monitor_->temperature(t, *c), summary);
      }
    }
  }

  // End of stream: the open cycles close at the last frame's time.
  if (have_last_t_) {
    for (Message& m : engine_->flush(last_t_)) {
      m.text = message_text(m, engine_->settings());
      emit(EventLog::message_line(m));
      ++summary.messages_per_function[function_name(m.function)];
      feedback_->submit(m, now(nullptr), m.t);
      summary.messages.push_back(std::move(m));
    }
  }
  done_ = true;
  if (watchdog_.joinable()) watchdog_.join();
  for (auto& in : inputs_) in->stop();
  feedback_->finish(now(nullptr));
  deliveries(summary);
  for (FaultKind k : monitor_->active_faults()) summary.faults_at_end.push_back(fault_name(k));
  summary.muted = engine_->muted_messages();
  const StageTiming latency = stats("latency", latencies_ms_, -1);
  summary.latency_n = static_cast<int>(latencies_ms_.count());
  summary.latency_median_ms = latency.median_ms;
  summary.latency_p95_ms = latency.p95_ms;
  // acquisition counts every frame; the later stages only the frames that got that far
  for (int i = 0; i < kNumStages; ++i) {
    summary.timing.push_back(stats(kStageNames[i], stage_ms_[i], kPaperMs[i]));
    summary.total_mean_ms += summary.timing.back().mean_ms;
  }
  // What the paper's 74.47 ms measured: everything after the segmentation, per frame.
  summary.timing.push_back(stats("assistance logic", logic_ms_, kPaperAssistanceLogicMs));
  emit({{"summary", nlohmann::ordered_json(summary.to_json())}});
  if (log_) log_->close();
  view_.reset();  // finishes a video file
  return summary;
}

void AssistPipeline::apply_commands(double t, AssistSummary& summary) {
  applying_commands_ = true;  // the wake word's hold lasts until the commands taken are acknowledged
  std::vector<ControlCommand> due = queue_.drain();
  if (options_.extra_commands)
    for (auto& c : options_.extra_commands->drain()) due.push_back(std::move(c));
  while (next_command_ < options_.commands.size() && options_.commands[next_command_].t <= t) {
    const UserCommand& c = options_.commands[next_command_++];
    due.push_back({c.t, c.command, "file", ""});
  }
  for (const ControlCommand& c : due) apply_control(c, t, summary);
  applying_commands_ = false;
}

void AssistPipeline::apply_control(const ControlCommand& c, double t, AssistSummary& summary) {
  if (trim(c.command) == "settings") {  // new settings for the session, as YAML (the phone page)
    try {
      AssistSettings next = parse_assist_settings(c.say, "settings from " + c.source);
      next.mute = engine_->settings().mute;  // mute and search stay as the commands set them
      next.search_target = engine_->settings().search_target;
      engine_->update_settings(next);
      options_.settings = next;
      // the camera front end follows too (a segmenter without one ignores it)
      if (segmenter_) segmenter_->set_condition(next.condition_front_end());
      ++summary.commands;
      emit({{"t", t}, {"command", "settings"}, {"source", c.source}});
      feedback_->acknowledge("settings changed", false, t);
      if (options_.observer) options_.observer->on_settings(engine_->settings());
    } catch (const Error& e) {
      ++summary.commands_refused;
      emit({{"t", t}, {"command", "settings"}, {"source", c.source}, {"refused", e.what()}});
      feedback_->acknowledge("settings not changed", true, t);
    }
    return;
  }
  if (!c.say.empty()) {  // a prompt of an input: "controller lost", "glass warnings off? say yes"
    emit({{"t", t}, {"prompt", c.say}, {"source", c.source}});
    spdlog::info("assist: {}: {}", c.source, c.say);
    feedback_->acknowledge(c.say, false, t);
    return;
  }
  const AssistSettings& st = engine_->settings();
  std::string cmd = trim(c.command);
  // toggles and cycling become plain commands
  if (cmd == "toggle mute") cmd = st.mute ? "unmute" : "mute";
  else if (cmd.rfind("toggle ", 0) == 0) {
    const std::string f = trim(cmd.substr(7));
    try {
      cmd = (st.enabled(parse_function(f)) ? "off " : "on ") + f;
    } catch (const Error&) {
    }
  } else if (cmd == "search next") {
    const auto names = object_names();
    auto it = std::find(names.begin(), names.end(), st.search_target);
    if (st.search_target.empty()) cmd = "search " + names.front();
    else if (it == names.end() || it + 1 == names.end()) cmd = "search off";
    else cmd = "search " + *(it + 1);
  }
  const std::string why = check_command(cmd);
  if (!why.empty()) {
    ++summary.commands_refused;
    spdlog::warn("assist: command '{}' from {}: {}", c.command, c.source, why);
    emit({{"t", t}, {"command", c.command}, {"source", c.source}, {"refused", why}});
    feedback_->acknowledge(command_refusal_text(c.command), true, t);
    return;
  }
  std::string words;
  const std::string verb = cmd.substr(0, cmd.find(' '));
  if (verb == "repeat") {
    words = last_text_.empty() ? "nothing said yet" : last_text_;
  } else if (verb == "status") {
    StatusReport r;
    r.obstacle = st.obstacle_on, r.transparency = st.transparency_on, r.walkable = st.walkable_on;
    r.object = st.object_on, r.muted = st.mute, r.search = st.search_target, r.has_depth = source_->has_depth();
    for (FaultKind k : monitor_->active_faults()) r.faults.push_back(fault_name(k));
    for (InputFault f : queue_.input_faults()) r.input_faults.push_back(input_fault_name(f));
    if (const auto since = queue_.talk_held_since(t); since && st.voice.push_to_talk && t - *since >= st.voice.push_to_talk_max_s)
      r.input_faults.push_back(input_fault_name(InputFault::talk_button_stuck));
    words = status_text(r);
  } else if (verb == "louder" || verb == "quieter" || verb == "faster" || verb == "slower") {
    if (verb == "louder") speech_gain_ = std::min(4.0, speech_gain_ * 1.25), tone_volume_ = std::min(1.0, tone_volume_ + 0.1);
    if (verb == "quieter") speech_gain_ = std::max(0.25, speech_gain_ * 0.8), tone_volume_ = std::max(0.1, tone_volume_ - 0.1);
    if (verb == "faster") speech_rate_wpm_ = std::min(450, speech_rate_wpm_ + 25);
    if (verb == "slower") speech_rate_wpm_ = std::max(80, speech_rate_wpm_ - 25);
    feedback_->set_voice(speech_gain_, speech_rate_wpm_, tone_volume_);
  } else {
    try {
      apply_user_command(*engine_, cmd);
    } catch (const Error& e) {
      ++summary.commands_refused;
      emit({{"t", t}, {"command", c.command}, {"source", c.source}, {"refused", e.what()}});
      feedback_->acknowledge(command_refusal_text(c.command), true, t);
      return;
    }
  }
  ++summary.commands;
  nlohmann::ordered_json line = {{"t", t}, {"command", cmd}, {"source", c.source}};
  if (cmd != trim(c.command)) line["as"] = c.command;
  if (c.t > 0 && c.source != "file") line["arrived"] = c.t;
  emit(line);
  spdlog::info("assist: command '{}' from {}", cmd, c.source);
  // Muted, a command is answered by its earcon alone; what was asked for (repeat, status) is said.
  if (words.empty() && !engine_->settings().mute) words = command_ack_text(cmd);
  feedback_->acknowledge(words, false, t);
  if (options_.observer) options_.observer->on_settings(engine_->settings());  // switches, mute, search
}

void AssistPipeline::watchdog_loop() {
  bool said = false;
  double said_for = -1;
  while (!done_) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const double since = busy_since_.load();
    if (since < 0 || since != said_for) said = false;
    if (since < 0 || said || slow_active_) continue;  // (already said: the monitor has it)
    const double t = now(nullptr);
    const double limit_s = options_.settings.fault_slow_ms / 1000.0;
    if (t - since <= limit_s) continue;
    FaultEvent e{t, FaultKind::system_slow, FaultState::start, since,
                 "one frame has taken " + std::to_string(static_cast<int>((t - since) * 1000)) + " ms so far"};
    feedback_->announce(e, t);  // thread-safe: the feedback's worker takes it
    said = true;
    said_for = since;
    std::lock_guard<std::mutex> lock(watchdog_mu_);
    watchdog_said_.push_back(e);
  }
}

void AssistPipeline::process(Frame& frame, AssistSummary& summary) {
  const auto frame_start = Clock::now();
  const double t_now = now(&frame);
  FaultObservation obs;
  obs.frame = true;
  auto fail = [&](const std::string& why) {
    ++summary.frames_failed;
    summary.errors.push_back(why);
    spdlog::warn("assist: frame {} skipped: {}", frame.name, why);
    if (options_.log_frames) emit({{"t", frame.t}, {"frame", frame.index}, {"name", frame.name}, {"error", why}});
    obs.usable = false;
    obs.error = why;
    faults(monitor_->observe(t_now, obs), summary);
    feedback_->advance(t_now);
    deliveries(summary);
  };
  if (!frame.ok()) return fail(frame.error);
  if (have_last_t_ && frame.t < last_t_) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "timestamp goes backwards: %.6f s after %.6f s (frame dropped)", frame.t, last_t_);
    return fail(std::string("frame ") + frame.name + ": " + buf);
  }

  // The wearer's commands: what arrived since the last frame, and the --commands lines due by now.
  apply_commands(t_now, summary);

  // Segmentation (the replay source brings its masks).
  auto t0 = Clock::now();
  FrameSegmentation seg;
  if (live_) busy_since_ = now(nullptr);
  try {
    if (!frame.masks) segmenter_->seek(frame.index);
    seg = frame.masks ? *frame.masks : segmenter_->segment(frame.bgr);
  } catch (const std::exception& e) {
    busy_since_ = -1;
    return fail("segmentation failed: " + std::string(e.what()));
  }
  if (frame.injected_delay_ms > 0 && live_)
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(frame.injected_delay_ms));
  busy_since_ = -1;
  {
    // what the watchdog said while the model ran: logged now, and the monitor knows it was said
    std::vector<FaultEvent> said;
    {
      std::lock_guard<std::mutex> lock(watchdog_mu_);
      said.swap(watchdog_said_);
    }
    for (const FaultEvent& e : said) {
      monitor_->mark_said(e.kind, e.since, e.t, e.reason);
      slow_active_ = true;
      record_fault(e, summary);  // the watchdog has said it already
    }
  }
  const double segmentation_ms =
      (frame.masks ? 0.0 : ms_since(t0)) + (live_ || frame.injected_delay_ms <= 0 ? 0.0 : frame.injected_delay_ms);
  const cv::Size size = frame.size();
  if (seg.transparency.size() != size || seg.general.size() != size)
    return fail("segmentation is " + std::to_string(seg.general.cols) + "x" + std::to_string(seg.general.rows) +
                " but the frame is " + std::to_string(size.width) + "x" + std::to_string(size.height));
  if (!frame.depth_error.empty() && options_.log_frames)
    emit({{"t", frame.t}, {"frame", frame.index}, {"name", frame.name}, {"depth_error", frame.depth_error}});

  // Per-frame measures, cycle aggregation and Algorithm 1. A frame without depth still counts:
  // only the obstacle function waits for depth.
  t0 = Clock::now();
  std::vector<Message> messages;
  FrameMeasures measures;
  try {
    measures = measure_frame(seg, frame.depth_m, options_.settings.obstacle_exclude_path, engine_->count_keys(),
                             options_.settings.object_min_area);
  } catch (const Error& e) {
    return fail(e.what());
  }
  messages = engine_->add_frame(frame.t, measures);
  const double decision_ms = ms_since(t0);
  last_t_ = frame.t;
  have_last_t_ = true;
  ++summary.frames_ok;

  // What the fault monitor sees of this frame.
  obs.usable = true;
  obs.depth = !frame.depth_m.empty() && cv::countNonZero(frame.depth_m > 0) > 0;
  if (!frame.bgr.empty()) {
    const cv::Scalar mean = cv::mean(frame.bgr);
    const double level = options_.settings.fault_dark_level + 1e-9;
    obs.dark = mean[0] < level && mean[1] < level && mean[2] < level;
  }
  const double processing_ms = ms_since(frame_start) + (live_ ? 0.0 : std::max(0.0, frame.injected_delay_ms));
  // A recording worked through offline waits for the model, so its speed is no fault there: only a
  // live run's processing time counts (and, offline, injected slowness alone, deterministically).
  obs.processing_ms = live_ ? processing_ms : std::max(0.0, frame.injected_delay_ms);
  const double t_after = live_ ? now(nullptr) : t_now;
  faults(monitor_->observe(t_after, obs), summary);
  slow_active_ = monitor_->active(FaultKind::system_slow);

  // Feedback and the event log. A recording's clock stands still while a frame is worked on, so
  // its capture time is moved back by the real processing time: the latency counts it.
  t0 = Clock::now();
  const double captured_t = live_ ? frame.t : frame.t - processing_ms / 1000.0;
  for (Message& m : messages) {
    m.text = message_text(m, engine_->settings());  // the words, made from the decision in one place
    emit(EventLog::message_line(m));
    ++summary.messages_per_function[function_name(m.function)];
    last_text_ = m.text;
    feedback_->submit(m, t_after, captured_t);
    summary.messages.push_back(std::move(m));
  }
  feedback_->advance(t_after);
  deliveries(summary);
  const double feedback_ms = ms_since(t0);

  // The view.
  t0 = Clock::now();
  if (view_) {
    try {
      view_->show(render_view(frame.bgr, seg, frame.depth_m, measures, options_.settings, last_text_), frame.index);
    } catch (const Error& e) {
      spdlog::error("assist: view: {}", e.what());
      view_.reset();  // stop trying, keep assisting
    }
  }
  const double view_ms = ms_since(t0);

  stage_ms_[kSegmentation].add(segmentation_ms);
  stage_ms_[kDecision].add(decision_ms);
  stage_ms_[kFeedback].add(feedback_ms);
  stage_ms_[kView].add(view_ms);
  logic_ms_.add(decision_ms + feedback_ms + view_ms);
  if (log_ && options_.log_frames) {
    nlohmann::ordered_json line = {
        {"t", frame.t},
        {"frame", frame.index},
        {"name", frame.name},
        {"timing_ms",
         {{"acquisition", stage_ms_[kAcquisition].last()},
          {"segmentation", segmentation_ms},
          {"decision", decision_ms},
          {"feedback", feedback_ms},
          {"view", view_ms}}},
        {"walkable", {measures.walkable[0], measures.walkable[1], measures.walkable[2]}},
        {"obstacle_depth_m", measures.obstacle_depth_m ? nlohmann::ordered_json(*measures.obstacle_depth_m) : nullptr},
        {"transparent_stuff",
         {{"glass door", measures.stuff_ratio(kTransGlassDoor)},
          {"glass wall", measures.stuff_ratio(kTransGlassWall)},
          {"glass window", measures.stuff_ratio(kTransWindow)}}},
        {"dropped_before", frame.dropped_before},
        {"messages", messages.size()}};
    log_->write(line);
  }
  if (options_.observer) {
    // live figures for a watcher: frames per second over the last second of frames, the latency so far
    recent_t_.push_back(frame.t);
    while (recent_t_.size() > 1 && recent_t_.front() < frame.t - 1.0) recent_t_.pop_front();
    const double span = recent_t_.back() - recent_t_.front();
    BoundedSample last_latencies;
    for (double ms : recent_latencies_ms_) last_latencies.add(ms);
    const StageTiming recent = stats("latency", last_latencies, -1);
    const nlohmann::json live = {{"t", frame.t},
                                 {"fps", span > 0 ? (recent_t_.size() - 1) / span : 0.0},
                                 {"latency_median_ms", recent.median_ms},
                                 {"latency_p95_ms", recent.p95_ms},
                                 {"frames_dropped", summary.frames_dropped},
                                 {"frames", summary.frames},
                                 {"muted", engine_->settings().mute}};
    options_.observer->on_frame(frame, seg, measures, last_text_, live);
  }
}

void AssistPipeline::emit(const nlohmann::ordered_json& line) {
  if (log_) log_->write(line);
  if (options_.observer) options_.observer->on_event(line);
}

AssistSummary run_assist(const AssistOptions& options, FrameSegmenter* segmenter) {
  AssistPipeline pipeline(options, segmenter);
  return pipeline.run();
}

}  // namespace t4t
