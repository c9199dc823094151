// The event log and the routing of messages to their channels.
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
}

void EventLog::close() {
  if (closed_) return;
  closed_ = true;
  out_.close();
  if (!out_) throw Error("cannot write the event log '" + partial_.string() + "' (disk full?)");
  std::error_code ec;
  std::filesystem::rename(partial_, path_, ec);
  if (ec) throw Error("cannot write the event log '" + path_.string() + "': " + ec.message());
}

nlohmann::ordered_json EventLog::message_line(const Message& m) {
  return {{"t", m.t},
          {"function", function_name(m.function)},
          {"channel", channel_name(m.channel)},
          {"text", m.text},
          {"detail", m.detail.is_null() ? nlohmann::ordered_json::object() : nlohmann::ordered_json(m.detail)}};
}

Feedback::Feedback(const AssistSettings& settings, std::unique_ptr<AudioOut> speech, std::unique_ptr<AudioOut> tones,
                   std::unique_ptr<HapticSink> haptic)
    : settings_(settings), speech_out_(std::move(speech)), tone_out_(std::move(tones)), haptic_(std::move(haptic)) {
  if (speech_out_) synth_ = std::make_unique<SpeechSynth>(settings_.speech_voice, settings_.speech_rate_wpm);
}

Feedback::~Feedback() = default;

nlohmann::json Feedback::deliver(const Message& m) {
  nlohmann::json done = nlohmann::json::object();
  char name[64];
  std::snprintf(name, sizeof name, "%06d_%s", count_++, function_name(m.function));
  try {
    switch (m.channel) {
      case FeedbackChannel::speech:
        if (speech_out_) {
          const Pcm pcm = synth_->synthesize(m.text);
          const std::string wav = speech_out_->play(pcm, name);
          done["audio"] = wav.empty() ? "device" : wav;
          done["audio_s"] = pcm.duration_s();
        }
        break;
      case FeedbackChannel::tone:
        if (tone_out_) {
          const Pcm pcm = render_tone(m, settings_);
          const std::string wav = tone_out_->play(pcm, name);
          done["audio"] = wav.empty() ? "device" : wav;
          done["audio_s"] = pcm.duration_s();
        }
        break;
      case FeedbackChannel::vibration:
        if (haptic_) {
          const VibrationPattern p = vibration_pattern(m, settings_);
          haptic_->vibrate(p, m);
          nlohmann::json pulses = nlohmann::json::array();
          for (const auto& pulse : p) pulses.push_back({pulse.strength, pulse.on_ms, pulse.off_ms});
          done["pattern"] = pulses;  // [strength, on ms, off ms] per pulse
        }
        break;
    }
  } catch (const std::exception& e) {
    // A failing output device must not stop the assistance: log it, keep going.
    spdlog::warn("feedback: {} message '{}' not delivered: {}", channel_name(m.channel), m.text, e.what());
    done["error"] = e.what();
  }
  return done;
}

}  // namespace t4t
