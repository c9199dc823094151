#include "t4t/assist/source.h"

#include "t4t/core/error.h"
#include "t4t/core/fs.h"

namespace t4t {

std::unique_ptr<FrameSource> make_replay_source(const fs::path& dir, const AssistSettings& s);
std::unique_ptr<FrameSource> make_tum_source(const fs::path& dir, const AssistSettings& s);
std::unique_ptr<FrameSource> make_pairs_source(const fs::path& dir, const AssistSettings& s);
std::unique_ptr<FrameSource> make_camera_source(int index, const AssistSettings& s);
std::unique_ptr<FrameSource> make_video_source(const std::string& path, const AssistSettings& s);
std::unique_ptr<FrameSource> make_realsense_source(const std::string& serial, const AssistSettings& s);

static const char* kSourceForms = "camera:N, tum:DIR, pairs:DIR, video:FILE, replay:DIR or realsense[:SERIAL]";

SourceSpec parse_source_spec(const std::string& text) {
  if (text == "realsense") return {"realsense", ""};
  const auto colon = text.find(':');
  if (colon == std::string::npos)
    throw Error("--source: '" + text + "' is not a source; expected " + kSourceForms);
  SourceSpec s{text.substr(0, colon), text.substr(colon + 1)};
  for (const char* k : {"camera", "tum", "pairs", "video", "replay", "realsense"})
    if (s.kind == k) {
      if (s.arg.empty() && s.kind != "realsense")
        throw Error("--source: '" + text + "' names no " + (s.kind == "camera" ? "device index" : "path") +
                    "; expected " + kSourceForms);
      if (s.kind == "camera") {
        size_t used = 0;
        int index = -1;
        try {
          index = std::stoi(s.arg, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != s.arg.size() || index < 0)
          throw Error("--source: camera index '" + s.arg + "' is not a number >= 0 (e.g. camera:0)");
      }
      return s;
    }
  throw Error("--source: unknown source kind '" + s.kind + "' in '" + text + "'; expected " + kSourceForms);
}

std::unique_ptr<FrameSource> open_source(const SourceSpec& spec, const AssistSettings& settings) {
  if (spec.kind == "replay") return make_replay_source(spec.arg, settings);
  if (spec.kind == "tum") return make_tum_source(spec.arg, settings);
  if (spec.kind == "pairs") return make_pairs_source(spec.arg, settings);
  if (spec.kind == "video") return make_video_source(spec.arg, settings);
  if (spec.kind == "camera") return make_camera_source(std::stoi(spec.arg), settings);
  if (spec.kind == "realsense") return make_realsense_source(spec.arg, settings);
  throw Error("unknown source kind '" + spec.kind + "'; expected " + kSourceForms);
}

std::unique_ptr<FrameSource> open_source(const std::string& text, const AssistSettings& settings) {
  return open_source(parse_source_spec(text), settings);
}

}  // namespace t4t
