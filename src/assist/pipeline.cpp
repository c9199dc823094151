#include "t4t/assist/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sstream>

#include <spdlog/spdlog.h>

#include "t4t/core/error.h"
#include "t4t/core/fs.h"

namespace t4t {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

enum Stage { kAcquisition, kSegmentation, kDecision, kFeedback, kView, kNumStages };
constexpr const char* kStageNames[kNumStages] = {"acquisition", "segmentation", "decision", "feedback", "view"};
// The paper's laptop: acquisition 0.14 ms, segmentation 101.5 ms, assistance logic 74.47 ms.
constexpr double kPaperMs[kNumStages] = {0.14, 101.5, 74.47, -1, -1};

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

StageTiming stats(const std::string& stage, std::vector<double> v, double paper) {
  StageTiming t;
  t.stage = stage;
  t.paper_ms = paper;
  if (v.empty()) return t;
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  t.mean_ms = sum / v.size();
  t.median_ms = v[v.size() / 2];
  t.p95_ms = v[std::min(v.size() - 1, static_cast<size_t>(0.95 * (v.size() - 1) + 0.5))];
  t.max_ms = v.back();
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
          {"paper_total_ms", 176.11}};
}

std::string AssistSummary::timing_table() const {
  std::string s = "| stage | mean ms | median ms | p95 ms | max ms | paper ms |\n|---|---:|---:|---:|---:|---:|\n";
  char buf[256];
  for (const auto& t : timing) {
    char paper[32] = "-";
    if (t.paper_ms >= 0) std::snprintf(paper, sizeof paper, "%.2f", t.paper_ms);
    std::snprintf(buf, sizeof buf, "| %s | %.3f | %.3f | %.3f | %.3f | %s |\n", t.stage.c_str(), t.mean_ms,
                  t.median_ms, t.p95_ms, t.max_ms, paper);
    s += buf;
  }
  std::snprintf(buf, sizeof buf, "| total | %.3f | | | | 176.11 |\n", total_mean_ms);
  s += buf;
  s += "(paper: acquisition 0.14, segmentation 101.5, assistance logic 74.47 ms on its laptop; "
       "here decision = measures + aggregation + Algorithm 1, feedback = speech/tone/vibration output)\n";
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
  engine_ = std::make_unique<DecisionEngine>(options_.settings, source_->has_depth());
  std::stable_sort(options_.commands.begin(), options_.commands.end(),
                   [](const UserCommand& a, const UserCommand& b) { return a.t < b.t; });
  stage_ms_.assign(kNumStages, {});
}

void AssistPipeline::set_haptic(std::unique_ptr<HapticSink> haptic) {
  haptic_override_ = std::move(haptic);
  haptic_overridden_ = true;
}

AssistSummary AssistPipeline::run() {
  const AssistSettings& s = options_.settings;
  std::string tones = options_.tones;
  if (tones == "auto") tones = options_.speech;
  auto haptic = haptic_overridden_ ? std::move(haptic_override_)
                                   : (uses_channel(s, FeedbackChannel::vibration) ? make_haptic_sink(options_.haptic)
                                                                                  : nullptr);
  feedback_ = std::make_unique<Feedback>(s, make_audio_out(options_.speech),
                                         uses_channel(s, FeedbackChannel::tone) ? make_audio_out(tones) : nullptr,
                                         std::move(haptic));
  if (!options_.events_path.empty()) log_ = std::make_unique<EventLog>(options_.events_path);
  view_ = make_view_sink(options_.view, s.source_fps);
  spdlog::info("assist: {}", source_->describe());
  if (log_)
    log_->write({{"session",
                  {{"source", options_.source},
                   {"describe", source_->describe()},
                   {"has_depth", source_->has_depth()},
                   {"depth_scale", source_->depth_scale()},
                   {"timestamps", source_->has_timestamps() ? "source" : "clock"}}}});

  AssistSummary summary;
  for (;;) {
    if (options_.max_frames > 0 && summary.frames >= options_.max_frames) break;
    const auto t0 = Clock::now();
    std::optional<Frame> frame = source_->next();
    const double acquisition_ms = ms_since(t0);
    if (!frame) break;
    ++summary.frames;
    stage_ms_[kAcquisition].push_back(acquisition_ms);
    process(*frame, summary);
  }

  // End of stream: the open cycles close at the last frame's time.
  if (have_last_t_) {
    for (Message& m : engine_->flush(last_t_)) {
      m.detail["output"] = feedback_->deliver(m);
      if (log_) log_->write(EventLog::message_line(m));
      ++summary.messages_per_function[function_name(m.function)];
      summary.messages.push_back(std::move(m));
    }
  }
  summary.muted = engine_->muted_messages();
  // acquisition counts every frame; the later stages only the frames that got that far
  for (int i = 0; i < kNumStages; ++i) {
    summary.timing.push_back(stats(kStageNames[i], stage_ms_[i], kPaperMs[i]));
    summary.total_mean_ms += summary.timing.back().mean_ms;
  }
  if (log_) {
    log_->write({{"summary", nlohmann::ordered_json(summary.to_json())}});
    log_->close();
  }
  view_.reset();  // finishes a video file
  return summary;
}

void AssistPipeline::process(Frame& frame, AssistSummary& summary) {
  auto fail = [&](const std::string& why) {
    ++summary.frames_failed;
    summary.errors.push_back(why);
    spdlog::warn("assist: frame {} skipped: {}", frame.name, why);
    if (log_ && options_.log_frames)
      log_->write({{"t", frame.t}, {"frame", frame.index}, {"name", frame.name}, {"error", why}});
  };
  if (!frame.ok()) return fail(frame.error);
  if (have_last_t_ && frame.t < last_t_) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "timestamp goes backwards: %.6f s after %.6f s (frame dropped)", frame.t, last_t_);
    return fail(std::string("frame ") + frame.name + ": " + buf);
  }

  // User requests due by this frame's time.
  while (next_command_ < options_.commands.size() && options_.commands[next_command_].t <= frame.t) {
    const UserCommand& c = options_.commands[next_command_++];
    try {
      apply_user_command(*engine_, c.command);
      if (log_) log_->write({{"t", frame.t}, {"command", c.command}});
    } catch (const Error& e) {
      spdlog::warn("assist: {}", e.what());
    }
  }

  // Segmentation (the replay source brings its masks).
  auto t0 = Clock::now();
  FrameSegmentation seg;
  try {
    seg = frame.masks ? *frame.masks : segmenter_->segment(frame.bgr);
  } catch (const std::exception& e) {
    return fail("segmentation failed: " + std::string(e.what()));
  }
  const double segmentation_ms = frame.masks ? 0.0 : ms_since(t0);
  const cv::Size size = frame.size();
  if (seg.transparency.size() != size || seg.general.size() != size)
    return fail("segmentation is " + std::to_string(seg.general.cols) + "x" + std::to_string(seg.general.rows) +
                " but the frame is " + std::to_string(size.width) + "x" + std::to_string(size.height));

  // Per-frame measures, cycle aggregation and Algorithm 1.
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

  // Feedback and the event log.
  t0 = Clock::now();
  for (Message& m : messages) {
    m.detail["output"] = feedback_->deliver(m);
    if (log_) log_->write(EventLog::message_line(m));
    ++summary.messages_per_function[function_name(m.function)];
    last_text_ = m.text;
    summary.messages.push_back(std::move(m));
  }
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

  stage_ms_[kSegmentation].push_back(segmentation_ms);
  stage_ms_[kDecision].push_back(decision_ms);
  stage_ms_[kFeedback].push_back(feedback_ms);
  stage_ms_[kView].push_back(view_ms);
  if (log_ && options_.log_frames) {
    nlohmann::ordered_json line = {
        {"t", frame.t},
        {"frame", frame.index},
        {"name", frame.name},
        {"timing_ms",
         {{"acquisition", stage_ms_[kAcquisition].back()},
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
        {"messages", messages.size()}};
    log_->write(line);
  }
}

AssistSummary run_assist(const AssistOptions& options, FrameSegmenter* segmenter) {
  AssistPipeline pipeline(options, segmenter);
  return pipeline.run();
}

}  // namespace t4t
