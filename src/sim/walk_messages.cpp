// The ground-truth messages of a walk: the decision engine over the walk's exact masks and depth.
#include <sstream>

#include <spdlog/spdlog.h>

#include "t4t/assist/feedback.h"
#include "t4t/assist/pipeline.h"
#include "t4t/core/error.h"
#include "t4t/sim/bench.h"

namespace t4t::sim {

namespace {
// The pipeline says which source it opened at info level; over many walks that is noise.
struct QuietAssist {
  spdlog::level::level_enum old = spdlog::get_level();
  QuietAssist() {
    if (old < spdlog::level::warn) spdlog::set_level(spdlog::level::warn);
  }
  ~QuietAssist() { spdlog::set_level(old); }
};
}  // namespace

AssistSettings walk_assist_settings(AssistSettings settings) {
  settings.depth_scale = 1000;  // walks store depth in millimetres (walk.json "depth_scale"), not TUM's 5000
  return settings;
}

std::vector<Message> ground_truth_messages(const fs::path& walk_dir, const AssistSettings& settings) {
  AssistOptions o;
  o.source = "replay:" + (walk_dir / "gt").string();
  o.settings = walk_assist_settings(settings);
  o.speech = o.tones = o.haptic = o.view = "off";
  o.log_frames = false;
  QuietAssist quiet;
  AssistSummary s = run_assist(o, nullptr);
  check(s.frames_failed == 0, "ground truth of walk '" + walk_dir.string() + "': " +
                                  std::to_string(s.frames_failed) + " frame(s) could not be read; first: " +
                                  (s.errors.empty() ? std::string() : s.errors.front()));
  for (Message& m : s.messages)
    if (m.detail.is_object()) m.detail.erase("output");  // where the feedback went is not ground truth
  return s.messages;
}

std::vector<Message> write_ground_truth_messages(const fs::path& walk_dir, const AssistSettings& settings) {
  std::vector<Message> messages = ground_truth_messages(walk_dir, settings);
  write_messages_jsonl(walk_dir / "gt" / "messages.jsonl", messages);
  return messages;
}

void write_messages_jsonl(const fs::path& path, const std::vector<Message>& messages) {
  std::string text;
  for (const Message& m : messages) text += EventLog::message_line(m).dump() + "\n";
  write_file_atomically(path, text);
}

std::vector<Message> read_messages_jsonl(const fs::path& path) {
  std::istringstream in(read_file(path));
  std::vector<Message> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = path.string() + ":" + std::to_string(n) + ": ";
    try {
      out.push_back(message_from_json(nlohmann::ordered_json::parse(line)));
    } catch (const nlohmann::json::exception& e) {
      throw Error(where + "expected a message line {\"t\", \"function\", \"channel\", \"text\", \"detail\"}: " +
                  e.what());
    } catch (const Error& e) {
      throw Error(where + e.what());
    }
  }
  return out;
}

}  // namespace t4t::sim
