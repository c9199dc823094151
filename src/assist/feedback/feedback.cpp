// The event log and the routing of messages to their channels.
#include <algorithm>
#include <chrono>
#include <cstdio>

#include <spdlog/spdlog.h>

#include "t4t/assist/feedback.h"
#include "t4t/core/error.h"
#include "t4t/core/fs.h"

namespace t4t {

EventLog::EventLog(std::filesystem::path path) : path_(std::move(path)) {
  partial_ = path_;
  partial_ += ".partial";
  if (path_.has_parent_path()) ensure_directory(path_.parent_path());
  out_.open(partial_, std::ios::binary | std::ios::trunc);
  if (!out_) throw Error("cannot write the event log '" + partial_.string() + "'");
}

EventLog::~EventLog() {
  try {
    close();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
  }
}

void EventLog::write(const nlohmann::ordered_json& line) {
  if (closed_) return;
  out_ << line.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << '\n';
  out_.flush();  // a line per event, visible at once (tail -f)
  // a fault is what a power loss must not take from the record: on disk before the run goes on
  if (line.contains("fault")) {
    try {
      sync_file(partial_);
    } catch (const Error& e) {
      spdlog::warn("{}", e.what());
    }
  }
}

void EventLog::close() {
  if (closed_) return;
  closed_ = true;
  out_.close();
  if (!out_) throw Error("cannot write the event log '" + partial_.string() + "' (disk full?)");
  sync_file(partial_);
  std::error_code ec;
  std::filesystem::rename(partial_, path_, ec);
  if (ec) throw Error("cannot write the event log '" + path_.string() + "': " + ec.message());
  sync_directory(path_.parent_path());
}

nlohmann::ordered_json EventLog::message_line(const Message& m) { return message_to_json(m); }

Feedback::Feedback(const AssistSettings& settings, std::unique_ptr<AudioOut> speech, std::unique_ptr<AudioOut> tones,
                   std::unique_ptr<HapticSink> haptic, bool vibration_as_tone)
    : settings_(settings),
      speech_out_(std::move(speech)),
      tone_out_(std::move(tones)),
      haptic_(std::move(haptic)),
      vibration_as_tone_(vibration_as_tone && !haptic_) {
  if (speech_out_) synth_ = std::make_unique<SpeechSynth>(settings_.speech_voice, settings_.speech_rate_wpm);
}

Feedback::~Feedback() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
    draining_ = false;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void Feedback::start_worker(std::function<double()> clock) {
  clock_ = std::move(clock);
  worker_ = std::thread([this] { worker_loop(); });
}

void Feedback::record(Delivery d) {
  std::lock_guard<std::mutex> lock(mu_);
  deliveries_.push_back(std::move(d));
}

std::vector<Delivery> Feedback::take_deliveries() {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<Delivery> out;
  out.swap(deliveries_);
  return out;
}

void Feedback::submit(const Message& message, double now, double captured_t) {
  Request r;
  r.message = message;
  r.now = now;
  r.captured_t = captured_t;
  enqueue(std::move(r));
}

void Feedback::announce(const FaultEvent& event, double now) {
  Request r;
  r.fault = true;
  r.event = event;
  r.now = now;
  r.captured_t = event.t;
  enqueue(std::move(r));
}

void Feedback::acknowledge(const std::string& words, bool refused, double now) {
  Request r;
  r.ack = true;
  r.refused = refused;
  r.words = words;
  r.now = now;
  r.captured_t = now;
  enqueue(std::move(r));
}

void Feedback::set_voice(double speech_gain, int rate_wpm, double tone_volume) {
  Request r;
  r.voice = true;
  r.gain = speech_gain;
  r.rate = rate_wpm;
  r.tone_volume = tone_volume;
  enqueue(std::move(r));
}

// The worker's inbox, or at once on the caller's thread.
void Feedback::enqueue(Request r) {
  if (!worker_.joinable()) return run(r, r.now);
  {
    std::lock_guard<std::mutex> lock(mu_);
    inbox_.push_back(std::move(r));
  }
  cv_.notify_all();
}

void Feedback::advance(double now) {
  if (worker_.joinable()) return;  // the worker keeps its own time
  follow_listening(now);
  handle(track_.advance(now));
}

void Feedback::follow_listening(double now) {
  if (listening_) hold_track(listening_(now), now);
}

void Feedback::hold_track(bool held, double now) {
  if (held != track_.held()) handle(track_.hold(held, now));
}

void Feedback::finish(double now, double max_wait_s) {
  if (!worker_.joinable()) {
    handle(track_.drain(now));
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
    draining_ = true;
    drain_deadline_ = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                              std::chrono::duration<double>(max_wait_s));
  }
  cv_.notify_all();
  worker_.join();
}

void Feedback::worker_loop() {
  for (;;) {
    std::deque<Request> batch;
    bool stopping = false, past_deadline = false;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait_for(lock, std::chrono::milliseconds(10), [this] { return stop_ || !inbox_.empty(); });
      batch.swap(inbox_);
      stopping = stop_;
      past_deadline = !draining_ || std::chrono::steady_clock::now() >= drain_deadline_;
    }
    for (const Request& r : batch) run(r, clock_());  // queue_sound follows the talk button first
    follow_listening(clock_());
    handle(track_.advance(clock_()));
    if (stopping && (track_.idle() || past_deadline)) {
      if (auto p = track_.playing()) {  // cut what still plays: the run is over
        auto it = sounds_.find(p->id);
        if (it != sounds_.end() && it->second.out) it->second.out->stop(clock_() - track_.playing_since());
      }
      return;
    }
  }
}

namespace {
bool urgent_message(const Message& m) {
  if (m.function == AssistFunction::obstacle || m.function == AssistFunction::transparency) return true;
  // "glass door, ahead" in place of a direction is a glass warning too
  return !m.blocked_by.empty();
}
}  // namespace

bool Feedback::vibrate(const VibrationPattern& p, const Message& m, const std::string& key, double decided_t,
                       double captured_t, double now) {
  Delivery d;
  d.t = now;
  d.key = key;
  d.text = m.text;
  d.decided_t = decided_t;
  try {
    haptic_->vibrate(p, m);
    nlohmann::json pulses = nlohmann::json::array();
    for (const auto& pulse : p) pulses.push_back({pulse.strength, pulse.on_ms, pulse.off_ms});
    d.what = "vibrated";
    d.latency_ms = (now - captured_t) * 1000;
    d.output = {{"haptic", haptic_->describe()}, {"pattern", pulses}};  // [strength, on ms, off ms]
  } catch (const std::exception& e) {
    spdlog::warn("feedback: vibration '{}' not delivered: {}", m.text, e.what());
    d.what = "failed";
    d.output = {{"haptic", haptic_->describe()}, {"error", e.what()}};
  }
  const bool ok = d.what == "vibrated";
  record(std::move(d));
  return ok;
}

void Feedback::queue_sound(Sound sound, bool urgent, bool warning, double deadline_t, double now) {
  TrackItem item;
  item.id = next_id_++;
  item.key = sound.key;
  item.urgent = urgent;
  item.warning = warning;
  item.decided_t = sound.decided_t;
  item.deadline_t = deadline_t;
  item.duration_s = sound.pcm.duration_s();
  sounds_[item.id] = std::move(sound);
  // The track follows the listening first when it begins (what comes now waits), last when it ends
  // (what comes now, the command's acknowledgement, goes before the sentences that waited)
  const bool listening = listening_ && listening_(now);
  if (listening) hold_track(true, now);
  handle(track_.submit(item, now));
  if (!listening) hold_track(false, now);
}

namespace {
void apply_gain(Pcm& pcm, double gain) {
  if (gain == 1) return;
  for (auto& v : pcm.samples) v = static_cast<int16_t>(std::clamp(v * gain, -32768.0, 32767.0));
}
}  // namespace

// An earcon, then the words when there is speech (the earcon alone on the tone output, or for "").
void Feedback::earcon_sound(Sound& s, Earcon earcon, const std::string& text) {
  if (synth_) {
    Pcm words;
    if (!text.empty()) {
      words = synth_->synthesize(text);
      apply_gain(words, speech_gain_);
    }
    s.pcm = render_earcon(earcon, words.samples.empty() ? settings_.audio_sample_rate : words.sample_rate,
                          settings_.tone_volume);
    s.pcm.samples.insert(s.pcm.samples.end(), words.samples.begin(), words.samples.end());
    s.out = speech_out_.get();
  } else if (tone_out_) {
    s.pcm = render_earcon(earcon, settings_.audio_sample_rate, settings_.tone_volume);
    s.out = tone_out_.get();
  }
}

void Feedback::run(const Request& r, double now) {
  char name[96];
  if (r.voice) {
    speech_gain_ = r.gain;
    settings_.speech_rate_wpm = r.rate;
    settings_.tone_volume = r.tone_volume;
    if (synth_) synth_->set_rate(r.rate);
    return;
  }
  if (r.ack) {
    std::snprintf(name, sizeof name, "%06d_%s", count_++, r.refused ? "refused" : "ack");
    Sound s;
    s.key = "ack";
    s.text = r.words;
    s.name = name;
    s.decided_t = r.now;
    s.captured_t = r.now;
    const Earcon earcon = r.refused ? Earcon::refused : Earcon::ack;
    try {
      earcon_sound(s, earcon, r.words);
    } catch (const std::exception& ex) {
      record({now, "failed", "ack", r.words, r.now, -1, {{"error", ex.what()}}});
      return;
    }
    if (!s.out) return;
    queue_sound(std::move(s), true, false, r.now + 2.0, now);
    return;
  }
  if (r.fault) {
    const FaultEvent& e = r.event;
    const std::string key = std::string("fault:") + fault_name(e.kind) + (e.state == FaultState::end ? ":end" : "");
    const std::string text = fault_text(e.kind, e.state);
    std::snprintf(name, sizeof name, "%06d_fault_%s", count_++, fault_name(e.kind));
    const Earcon earcon = e.state == FaultState::end ? Earcon::fault_end : Earcon::fault_start;
    // On a rumble device, a fault's start also vibrates: three long pulses, unlike every message.
    if (haptic_ && haptic_->is_device() && e.state == FaultState::start && e.kind != FaultKind::vibration_lost) {
      Message m;
      m.t = e.t;
      m.text = text;
      vibrate(VibrationPattern(3, VibrationPulse{1.0, 400, 200}), m, key, e.t, r.captured_t, now);
    }
    Sound s;
    s.key = key;
    s.text = text;
    s.name = name;
    s.decided_t = e.t;
    s.captured_t = r.captured_t;
    try {
      earcon_sound(s, earcon, text);
    } catch (const std::exception& ex) {
      record({now, "failed", key, text, e.t, -1, {{"error", ex.what()}}});
      return;
    }
    if (!s.out) return;  // no audio at all: the event log and stderr carry it
    const double deadline = e.t + (settings_.fault_repeat_s > 0 ? settings_.fault_repeat_s : 10.0);
    queue_sound(std::move(s), true, true, deadline, now);
    return;
  }

  const Message& m = r.message;
  const std::string key = function_name(m.function);
  std::snprintf(name, sizeof name, "%06d_%s", count_++, function_name(m.function));
  const double deadline = m.t + settings_.cycle_s(m.function);
  Sound s;
  s.key = key;
  s.text = m.text;
  s.name = name;
  s.decided_t = m.t;
  s.captured_t = r.captured_t;
  try {
    switch (m.channel) {
      case FeedbackChannel::speech:
        if (!speech_out_) return;
        s.pcm = synth_->synthesize(m.text);
        apply_gain(s.pcm, speech_gain_);
        s.out = speech_out_.get();
        break;
      case FeedbackChannel::tone:
        if (!tone_out_) return;
        s.pcm = render_tone(m, settings_);
        s.out = tone_out_.get();
        break;
      case FeedbackChannel::vibration: {
        const VibrationPattern p = vibration_pattern(m, settings_);
        if (haptic_ && vibrate(p, m, key, m.t, r.captured_t, now)) return;
        // no rumble device (auto), or it failed now: the pattern as a tone, so a warning is heard
        if (!haptic_ && !vibration_as_tone_) return;
        s.out = tone_out_ ? tone_out_.get() : speech_out_.get();
        if (!s.out) return;
        s.pcm = render_vibration_tone(p, settings_);
        break;
      }
    }
  } catch (const std::exception& e) {
    spdlog::warn("feedback: {} message '{}' not delivered: {}", channel_name(m.channel), m.text, e.what());
    record({now, "failed", key, m.text, m.t, -1, {{"error", e.what()}}});
    return;
  }
  queue_sound(std::move(s), urgent_message(m), urgent_message(m), deadline, now);
}

void Feedback::handle(const std::vector<TrackEvent>& events) {
  for (const TrackEvent& ev : events) {
    auto it = sounds_.find(ev.id);
    if (it == sounds_.end()) continue;
    Sound& s = it->second;
    Delivery d;
    d.t = ev.t;
    d.key = s.key;
    d.text = s.text;
    d.decided_t = s.decided_t;
    switch (ev.kind) {
      case TrackEvent::started:
        try {
          const std::string wav = s.out->play(s.pcm, s.name);
          d.what = "started";
          busy_until_ = ev.t + s.pcm.duration_s();
          d.latency_ms = (ev.t - s.captured_t) * 1000;
          d.output = {{"audio", wav.empty() ? "device" : wav}, {"audio_s", s.pcm.duration_s()}};
          s.started_t = ev.t;
        } catch (const std::exception& e) {
          spdlog::warn("feedback: '{}' not played: {}", s.text, e.what());
          d.what = "failed";
          d.output = {{"error", e.what()}};
        }
        {
          const bool failed = d.what == "failed";
          record(std::move(d));
          if (failed) sounds_.erase(it);
        }
        continue;
      case TrackEvent::finished:
        sounds_.erase(it);
        continue;
      case TrackEvent::interrupted:
        if (s.out) s.out->stop(ev.t - s.started_t);
        busy_until_ = ev.t;
        d.what = "interrupted";
        d.output = {{"played_s", ev.t - s.started_t}};
        if (ev.by_hold) d.output["by"] = listening_by_;
        break;
      case TrackEvent::dropped:
        d.what = "dropped";
        d.output = {{"age_s", ev.t - s.decided_t}};
        break;
      case TrackEvent::replaced:
        d.what = "replaced";
        break;
    }
    record(std::move(d));
    sounds_.erase(it);
  }
  for (AudioOut* out : {speech_out_.get(), tone_out_.get()}) {
    if (!out) continue;
    const std::string err = out->take_error();
    if (!err.empty()) record({events.empty() ? 0.0 : events.back().t, "failed", "audio", "", 0, -1, {{"error", err}}});
  }
}

}  // namespace t4t
