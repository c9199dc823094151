#include "t4t/assist/settings.h"

#include "t4t/assist/control.h"

#include <cmath>
#include <functional>
#include <map>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "t4t/core/error.h"
#include "t4t/core/fs.h"

namespace t4t {

namespace {
constexpr const char* kFunctionNames[kNumAssistFunctions] = {"obstacle", "transparency", "count",
                                                             "search",   "walkable",     "object"};
constexpr const char* kChannelNames[3] = {"vibration", "speech", "tone"};

std::string join_keys(const std::vector<std::string>& keys) {
  std::string s;
  for (const auto& k : keys) s += (s.empty() ? "" : ", ") + k;
  return s;
}

// Reads one YAML mapping, section by section. Every key must be claimed by a handler; the first one
// that is not is an error naming it (with its section) and listing the keys that are known.
class SettingsReader {
 public:
  explicit SettingsReader(std::string origin) : origin_(std::move(origin)) {}

  using Handler = std::function<void(const YAML::Node&, const std::string& key)>;
  void section(const YAML::Node& node, const std::string& prefix,
               const std::vector<std::pair<std::string, Handler>>& handlers) {
    if (!node.IsMap()) fail(prefix.empty() ? "the file" : prefix, "expected a mapping of settings");
    std::vector<std::string> known;
    for (const auto& h : handlers) known.push_back(h.first);
    for (const auto& item : node) {
      // "[a, b]: 1" has a list as its key: as<std::string>() would throw yaml-cpp's own exception
      if (!item.first.IsScalar()) fail(prefix.empty() ? "the file" : prefix, "keys must be names, not lists or mappings");
      const std::string key = item.first.Scalar();
      const std::string full = prefix.empty() ? key : prefix + "." + key;
      bool claimed = false;
      for (const auto& h : handlers) {
        if (h.first != key) continue;
        claimed = true;
        try {
          h.second(item.second, full);
        } catch (const YAML::Exception&) {
          fail(full, "value '" + scalar_text(item.second) + "' has the wrong type");
        }
      }
      if (!claimed) throw Error(origin_ + ": unknown key '" + full + "' (known keys" +
                                (prefix.empty() ? "" : " in '" + prefix + "'") + ": " + join_keys(known) + ")");
    }
  }

  double number(const YAML::Node& n, const std::string& key) {
    if (!n.IsScalar()) fail(key, "expected a number");
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "expected a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(key, "expected a finite number, got '" + n.Scalar() + "'");
    return v;
  }
  int integer(const YAML::Node& n, const std::string& key) {
    if (!n.IsScalar()) fail(key, "expected an integer");
    try {
      return n.as<int>();
    } catch (const YAML::Exception&) {
      fail(key, "expected an integer, got '" + n.Scalar() + "'");
    }
    return 0;
  }
  bool boolean(const YAML::Node& n, const std::string& key) {
    if (!n.IsScalar()) fail(key, "expected true or false");
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(key, "expected true or false, got '" + n.Scalar() + "'");
    }
    return false;
  }
  std::string text(const YAML::Node& n, const std::string& key) {
    if (n.IsNull()) return "";
    if (!n.IsScalar()) fail(key, "expected a text value");
    return n.Scalar();
  }
  std::vector<std::string> texts(const YAML::Node& n, const std::string& key) {
    if (n.IsNull()) return {};
    if (!n.IsSequence()) fail(key, "expected a list, e.g. [ceiling, wall]");
    std::vector<std::string> out;
    for (const auto& e : n) out.push_back(text(e, key));
    return out;
  }
  FeedbackChannel channel(const YAML::Node& n, const std::string& key) {
    try {
      return parse_channel(text(n, key));
    } catch (const Error& e) {
      fail(key, e.what());
    }
    return FeedbackChannel::speech;
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what) {
    throw Error(origin_ + ": setting '" + key + "': " + what);
  }

 private:
  static std::string scalar_text(const YAML::Node& n) { return n.IsScalar() ? n.Scalar() : "(not a single value)"; }
  std::string origin_;
};
}  // namespace

const char* function_name(AssistFunction f) { return kFunctionNames[static_cast<int>(f)]; }
const char* channel_name(FeedbackChannel c) { return kChannelNames[static_cast<int>(c)]; }

AssistFunction parse_function(const std::string& name) {
  for (int i = 0; i < kNumAssistFunctions; ++i)
    if (name == kFunctionNames[i]) return static_cast<AssistFunction>(i);
  throw Error("unknown assistance function '" + name +
              "'; expected obstacle, transparency, walkable, object, search or count");
}

FeedbackChannel parse_channel(const std::string& name) {
  for (int i = 0; i < 3; ++i)
    if (name == kChannelNames[i]) return static_cast<FeedbackChannel>(i);
  throw Error("unknown feedback channel '" + name + "'; expected vibration, speech or tone");
}

double AssistSettings::cycle_s(AssistFunction f) const {
  switch (f) {
    case AssistFunction::obstacle: return cycle_obstacle_s;
    case AssistFunction::transparency: return cycle_transparency_s;
    case AssistFunction::walkable: return cycle_walkable_s;
    default: return cycle_object_s;  // object, search, count
  }
}

bool AssistSettings::enabled(AssistFunction f) const {
  switch (f) {
    case AssistFunction::obstacle: return obstacle_on;
    case AssistFunction::transparency: return transparency_on;
    case AssistFunction::walkable: return walkable_on;
    case AssistFunction::object: return object_on;
    default: return true;
  }
}

void AssistSettings::validate() const {
  auto need = [](bool ok, const std::string& key, const std::string& what) {
    if (!ok) throw Error("assist setting '" + key + "': " + what);
  };
  // NaN passes no comparison below only by luck of how each is written: refuse it (and infinity) first
  const std::pair<const char*, double> numbers[] = {
      {"cycles.obstacle", cycle_obstacle_s}, {"cycles.transparency", cycle_transparency_s},
      {"cycles.walkable", cycle_walkable_s}, {"cycles.object", cycle_object_s},
      {"thresholds.obstacle_m", obstacle_m}, {"thresholds.transparency", transparency},
      {"thresholds.walkable", walkable}, {"depth.scale", depth_scale},
      {"transparency.early_warning_ratio", transparency_early_ratio},
      {"walkable.block_transparent", walkable_block_transparent}, {"object.min_area", object_min_area},
      {"tone.frequency_hz", tone_frequency_hz}, {"tone.volume", tone_volume}, {"source.fps", source_fps},
      {"source.tum_max_difference_s", tum_max_difference_s}, {"faults.after_s", fault_after_s},
      {"faults.repeat_s", fault_repeat_s}, {"faults.slow_ms", fault_slow_ms}, {"faults.dark_level", fault_dark_level},
      {"faults.dropped_ratio", fault_dropped_ratio}, {"faults.thermal_c", fault_thermal_c},
      {"control.long_press_s", control_long_press_s}, {"control.double_press_s", control_double_press_s}};
  for (const auto& [key, v] : numbers) need(std::isfinite(v), key, "must be a finite number");
  need(cycle_obstacle_s > 0, "cycles.obstacle", "must be > 0 seconds");
  need(cycle_transparency_s > 0, "cycles.transparency", "must be > 0 seconds");
  need(cycle_walkable_s > 0, "cycles.walkable", "must be > 0 seconds");
  need(cycle_object_s > 0, "cycles.object", "must be > 0 seconds");
  need(obstacle_m > 0, "thresholds.obstacle_m", "must be > 0 metres");
  need(transparency >= 0 && transparency <= 1, "thresholds.transparency", "must be in 0..1");
  need(walkable >= 0 && walkable <= 1, "thresholds.walkable", "must be in 0..1");
  need(depth_scale >= 0, "depth.scale", "must be >= 0 (0 = the source's own scale)");
  need(obstacle_early_frames >= 0, "obstacle.early_warning_frames", "must be >= 0 (0 = off)");
  need(transparency_early_frames >= 0, "transparency.early_warning_frames", "must be >= 0 (0 = off)");
  need(transparency_early_ratio >= 0 && transparency_early_ratio <= 1, "transparency.early_warning_ratio",
       "must be in 0..1");
  need(walkable_block_transparent >= 0 && walkable_block_transparent <= 1, "walkable.block_transparent",
       "must be in 0..1");
  need(object_min_area >= 0 && object_min_area <= 1, "object.min_area", "must be in 0..1");
  need(speech_rate_wpm >= 80 && speech_rate_wpm <= 450, "speech.rate_wpm", "must be in 80..450");
  need(tone_frequency_hz >= 100 && tone_frequency_hz <= 8000, "tone.frequency_hz", "must be in 100..8000");
  need(tone_volume > 0 && tone_volume <= 1, "tone.volume", "must be in (0, 1]");
  need(audio_sample_rate >= 8000 && audio_sample_rate <= 96000, "audio.sample_rate", "must be in 8000..96000");
  need(source_fps > 0, "source.fps", "must be > 0");
  need(tum_max_difference_s > 0, "source.tum_max_difference_s", "must be > 0");
  need(fault_after_s > 0 && fault_after_s <= 1, "faults.after_s", "must be in (0, 1] seconds (a fault is said within 1 s)");
  need(fault_repeat_s == 0 || (fault_repeat_s >= 1 && fault_repeat_s <= 3600), "faults.repeat_s",
       "must be 0 (say only the start) or in 1..3600 seconds");
  need(fault_slow_ms > 0, "faults.slow_ms", "must be > 0 milliseconds");
  need(fault_dark_level >= 0 && fault_dark_level < 255, "faults.dark_level", "must be in 0..254");
  need(fault_dropped_ratio > 0 && fault_dropped_ratio <= 1, "faults.dropped_ratio", "must be in (0, 1]");
  need(fault_thermal_c == 0 || (fault_thermal_c >= 40 && fault_thermal_c <= 150), "faults.thermal_c",
       "must be 0 (off) or in 40..150 degrees Celsius");
  // (the condition section's ranges refuse NaN and infinity too)
  if (const auto e = condition_option_error(condition_options))
    need(false, "condition." + e->option, e->option + " " + e->problem);
  need(control_long_press_s >= 0.2 && control_long_press_s <= 5, "control.long_press_s", "must be in 0.2..5 seconds");
  need(control_double_press_s >= 0.1 && control_double_press_s <= 1, "control.double_press_s",
       "must be in 0.1..1 seconds");
  const VoiceSettings& v = voice;
  for (const auto& [key, x] : {std::pair<const char*, double>{"control.voice.wake_threshold", v.wake_threshold},
                               {"control.voice.command_threshold", v.command_threshold},
                               {"control.voice.margin_threshold", v.margin_threshold},
                               {"control.voice.noisy_wake_threshold", v.noisy_wake_threshold},
                               {"control.voice.noisy_command_threshold", v.noisy_command_threshold},
                               {"control.voice.noisy_margin_threshold", v.noisy_margin_threshold},
                               {"control.voice.push_to_talk_noisy_command_threshold", v.push_to_talk_noisy_command_threshold},
                               {"control.voice.push_to_talk_noisy_margin_threshold", v.push_to_talk_noisy_margin_threshold},
                               {"control.voice.noisy_below_snr_db", v.noisy_below_snr_db},
                               {"control.voice.stray_speech_s", v.stray_speech_s},
                               {"control.voice.stray_confidence", v.stray_confidence},
                               {"control.voice.confirm_timeout_s", v.confirm_timeout_s},
                               {"control.voice.push_to_talk_max_s", v.push_to_talk_max_s}})
    need(std::isfinite(x), key, "must be a finite number");
  auto lower_words = [](const std::string& w, bool spaces) {
    if (w.empty() || w.front() == ' ' || w.back() == ' ') return false;
    for (char c : w)
      if (!((c >= 'a' && c <= 'z') || c == '\'' || (spaces && c == ' '))) return false;
    return true;
  };
  need(lower_words(v.wake_word, false), "control.voice.wake_word",
       "'" + v.wake_word + "' must be one word in lower-case letters (e.g. navigator)");
  for (const auto& [key, x] : {std::pair<const char*, double>{"control.voice.wake_threshold", v.wake_threshold},
                               {"control.voice.command_threshold", v.command_threshold},
                               {"control.voice.noisy_wake_threshold", v.noisy_wake_threshold},
                               {"control.voice.noisy_command_threshold", v.noisy_command_threshold},
                               {"control.voice.push_to_talk_noisy_command_threshold", v.push_to_talk_noisy_command_threshold},
                               {"control.voice.stray_confidence", v.stray_confidence}})
    need(x >= -20 && x <= 5, key, "must be in -20..5 (log-likelihood per frame against free phones)");
  // per frame since 2026-12-24 (before: over the whole path, 10 and 50): an old value is refused, not
  // taken for a threshold no command could pass
  need(v.margin_threshold >= 0 && v.margin_threshold <= 5, "control.voice.margin_threshold",
       "must be in 0..5 (log-likelihood per frame of the command over the next best command; 0.25 by default)");
  need(v.noisy_margin_threshold >= 0 && v.noisy_margin_threshold <= 5, "control.voice.noisy_margin_threshold",
       "must be in 0..5 (log-likelihood per frame of the command over the next best command; 0.36 by default)");
  need(v.push_to_talk_noisy_margin_threshold >= 0 && v.push_to_talk_noisy_margin_threshold <= 5,
       "control.voice.push_to_talk_noisy_margin_threshold",
       "must be in 0..5 (log-likelihood per frame of the command over the next best command; 0.4 by default)");
  need(v.stray_speech_s >= 0.1 && v.stray_speech_s <= 10, "control.voice.stray_speech_s", "must be in 0.1..10 seconds");
  need(v.noisy_below_snr_db >= 0 && v.noisy_below_snr_db <= 100, "control.voice.noisy_below_snr_db",
       "must be in 0..100 dB");
  need(v.confirm_timeout_s >= 1 && v.confirm_timeout_s <= 60, "control.voice.confirm_timeout_s",
       "must be in 1..60 seconds");
  need(v.push_to_talk_max_s >= 2 && v.push_to_talk_max_s <= 60, "control.voice.push_to_talk_max_s",
       "must be in 2..60 seconds (the longest a command is held for)");
  for (const auto& c : v.extra_classes)
    need(lower_words(c, true), "control.voice.extra_classes",
         "'" + c + "' must be lower-case words (e.g. bus stop)");
  for (const auto& [w, phones] : v.pronunciations) {
    need(lower_words(w, false), "control.voice.pronunciations." + w, "the word must be in lower-case letters");
    bool ok = !phones.empty();
    for (char c : phones) ok = ok && ((c >= 'A' && c <= 'Z') || c == ' ' || c == '|');
    need(ok, "control.voice.pronunciations." + w,
         "'" + phones + "' must be CMU phones in capitals, variants split by '|' (e.g. AH N M Y UW T)");
  }
  need(!v.model_dir.empty(), "control.voice.model_dir", "must name the acoustic model's directory");
  bool talk_button = false;
  for (const auto& [key, command] : control_buttons) talk_button = talk_button || command == kTalkButton;
  need(!v.push_to_talk || talk_button, "control.voice.push_to_talk",
       "is true, but no button is mapped to 'talk' in control.buttons (e.g. BTN_TR2: talk): the voice would never "
       "listen");
  for (const auto& [key, command] : control_keys) {
    need(key.size() == 1 && key[0] > ' ' && key[0] < 127, "control.keys." + key,
         "a terminal key is one printable character (e.g. m, 1, +)");
    need(command != kTalkButton, "control.keys." + key,
         "'talk' (push-to-talk) needs a button that is held (control.buttons): a terminal cannot tell that a key is held");
    const std::string why = check_command(command);
    need(why.empty(), "control.keys." + key, "command '" + command + "': " + why);
  }
  for (const auto& [key, command] : control_buttons) {
    const auto slash = key.find('/');
    const std::string name = key.substr(0, slash), press = slash == std::string::npos ? "" : key.substr(slash + 1);
    need(evdev_key_code(name) >= 0, "control.buttons." + name,
         "unknown key name '" + name + "' (expected a Linux input key name such as BTN_SOUTH, BTN_TL, KEY_PAGEDOWN, "
         "KEY_VOLUMEUP, or CODE_N)");
    need(press == "short" || press == "long" || press == "double", "control.buttons." + name,
         "press '" + press + "' must be short, long or double");
    if (command == kTalkButton) {  // held while speaking: the key has nothing else
      const bool alone = press == "short" && control_buttons.count(name + "/long") == 0 &&
                         control_buttons.count(name + "/double") == 0;
      need(alone, "control.buttons." + name,
           "'talk' (push-to-talk, held while speaking) must be the key's only command (" + name + ": talk)");
      continue;
    }
    const std::string why = check_command(command);
    need(why.empty(), "control.buttons." + name + "." + press, "command '" + command + "': " + why);
  }
}

AssistSettings parse_assist_settings(const std::string& yaml_text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw Error(origin + ": not valid YAML: " + e.what());
  }
  AssistSettings s;
  if (root.IsNull()) return s;  // an empty file: all defaults
  SettingsReader r(origin);
  auto num = [&r](double& v) { return [&r, &v](const YAML::Node& n, const std::string& k) { v = r.number(n, k); }; };
  auto integer = [&r](int& v) { return [&r, &v](const YAML::Node& n, const std::string& k) { v = r.integer(n, k); }; };
  auto flag = [&r](bool& v) { return [&r, &v](const YAML::Node& n, const std::string& k) { v = r.boolean(n, k); }; };
  auto text = [&r](std::string& v) { return [&r, &v](const YAML::Node& n, const std::string& k) { v = r.text(n, k); }; };
  auto chan = [&r, &s](AssistFunction f) {
    return [&r, &s, f](const YAML::Node& n, const std::string& k) { s.channels[static_cast<int>(f)] = r.channel(n, k); };
  };
  using H = SettingsReader::Handler;
  auto sub = [&r](const std::string& name, std::vector<std::pair<std::string, H>> handlers) {
    return std::pair<std::string, H>(name, [&r, handlers](const YAML::Node& n, const std::string& k) {
      r.section(n, k, handlers);
    });
  };
  r.section(root, "",
            {sub("cycles", {{"obstacle", num(s.cycle_obstacle_s)},
                            {"transparency", num(s.cycle_transparency_s)},
                            {"walkable", num(s.cycle_walkable_s)},
                            {"object", num(s.cycle_object_s)}}),
             sub("thresholds", {{"obstacle_m", num(s.obstacle_m)},
                                {"transparency", num(s.transparency)},
                                {"walkable", num(s.walkable)}}),
             sub("functions", {{"obstacle", flag(s.obstacle_on)},
                               {"transparency", flag(s.transparency_on)},
                               {"walkable", flag(s.walkable_on)},
                               {"object", flag(s.object_on)}}),
             {"mute", flag(s.mute)},
             sub("channels", {{"obstacle", chan(AssistFunction::obstacle)},
                              {"transparency", chan(AssistFunction::transparency)},
                              {"walkable", chan(AssistFunction::walkable)},
                              {"object", chan(AssistFunction::object)},
                              {"search", chan(AssistFunction::search)},
                              {"count", chan(AssistFunction::count)}}),
             sub("depth", {{"scale", num(s.depth_scale)}}),
             sub("obstacle", {{"exclude_path", flag(s.obstacle_exclude_path)},
                              {"early_warning_frames", integer(s.obstacle_early_frames)}}),
             sub("transparency", {{"early_warning_frames", integer(s.transparency_early_frames)},
                                  {"early_warning_ratio", num(s.transparency_early_ratio)}}),
             sub("walkable", {{"block_transparent", num(s.walkable_block_transparent)}}),
             sub("object", {{"min_area", num(s.object_min_area)},
                            {"direction", flag(s.object_direction)},
                            {"distance", flag(s.object_distance)},
                            {"ignore", [&r, &s](const YAML::Node& n, const std::string& k) {
                               s.object_ignore = r.texts(n, k);
                             }}}),
             sub("search", {{"target", text(s.search_target)}}),
             sub("speech", {{"voice", text(s.speech_voice)}, {"rate_wpm", integer(s.speech_rate_wpm)}}),
             sub("tone", {{"frequency_hz", num(s.tone_frequency_hz)}, {"volume", num(s.tone_volume)}}),
             sub("audio", {{"sample_rate", integer(s.audio_sample_rate)}}),
             sub("source", {{"fps", num(s.source_fps)}, {"tum_max_difference_s", num(s.tum_max_difference_s)}}),
             sub("condition", {{"enabled", flag(s.condition)},
                               {"impulse", flag(s.condition_options.impulse)},
                               {"impulse_min_share", num(s.condition_options.impulse_min_share)},
                               {"denoise", flag(s.condition_options.denoise)},
                               {"noise_threshold", num(s.condition_options.noise_threshold)},
                               {"denoise_method", text(s.condition_options.denoise_method)},
                               {"blur_per_sqrt_noise", num(s.condition_options.blur_per_sqrt_noise)},
                               {"max_blur", num(s.condition_options.max_blur)},
                               {"levels", flag(s.condition_options.levels)},
                               {"min_range", num(s.condition_options.min_range)},
                               {"max_gain", num(s.condition_options.max_gain)},
                               {"white_balance", flag(s.condition_options.white_balance)},
                               {"max_cast", num(s.condition_options.max_cast)}}),
             sub("faults", {{"after_s", num(s.fault_after_s)},
                            {"repeat_s", num(s.fault_repeat_s)},
                            {"slow_ms", num(s.fault_slow_ms)},
                            {"dark_level", num(s.fault_dark_level)},
                            {"dropped_ratio", num(s.fault_dropped_ratio)},
                            {"thermal_c", num(s.fault_thermal_c)}}),
             sub("control",
                 {{"long_press_s", num(s.control_long_press_s)},
                  {"double_press_s", num(s.control_double_press_s)},
                  sub("voice", {{"wake_word", text(s.voice.wake_word)},
                                {"push_to_talk", flag(s.voice.push_to_talk)},
                                {"push_to_talk_max_s", num(s.voice.push_to_talk_max_s)},
                                {"wake_threshold", num(s.voice.wake_threshold)},
                                {"command_threshold", num(s.voice.command_threshold)},
                                {"margin_threshold", num(s.voice.margin_threshold)},
                                {"noisy_wake_threshold", num(s.voice.noisy_wake_threshold)},
                                {"noisy_command_threshold", num(s.voice.noisy_command_threshold)},
                                {"noisy_margin_threshold", num(s.voice.noisy_margin_threshold)},
                                {"push_to_talk_noisy_command_threshold", num(s.voice.push_to_talk_noisy_command_threshold)},
                                {"push_to_talk_noisy_margin_threshold", num(s.voice.push_to_talk_noisy_margin_threshold)},
                                {"noisy_below_snr_db", num(s.voice.noisy_below_snr_db)},
                                {"stray_speech_s", num(s.voice.stray_speech_s)},
                                {"stray_confidence", num(s.voice.stray_confidence)},
                                {"denoise", flag(s.voice.denoise)},
                                {"confirm", flag(s.voice.confirm)},
                                {"confirm_timeout_s", num(s.voice.confirm_timeout_s)},
                                {"extra_classes", [&r, &s](const YAML::Node& n, const std::string& k) {
                                   s.voice.extra_classes = r.texts(n, k);
                                 }},
                                {"pronunciations", [&r, &s](const YAML::Node& n, const std::string& k) {
                                   if (!n.IsMap()) r.fail(k, "expected a mapping WORD: PHONES, e.g. {unmute: AH N M Y UW T}");
                                   s.voice.pronunciations.clear();
                                   for (const auto& item : n) {
                                     const std::string w = item.first.as<std::string>();
                                     s.voice.pronunciations[w] = r.text(item.second, k + "." + w);
                                   }
                                 }},
                                {"model_dir", text(s.voice.model_dir)},
                                {"enrolled_model_dir", text(s.voice.enrolled_model_dir)}}),
                  {"keys",
                   [&r, &s](const YAML::Node& n, const std::string& k) {
                     if (!n.IsMap()) r.fail(k, "expected a mapping KEY: COMMAND, e.g. {m: toggle mute}");
                     s.control_keys.clear();
                     for (const auto& item : n) {
                       const std::string key = item.first.as<std::string>();
                       s.control_keys[key] = r.text(item.second, k + "." + key);
                     }
                   }},
                  {"buttons", [&r, &s](const YAML::Node& n, const std::string& k) {
                     if (!n.IsMap())
                       r.fail(k, "expected a mapping KEY_NAME: COMMAND or KEY_NAME: {short: C, long: C, double: C}");
                     s.control_buttons.clear();
                     for (const auto& item : n) {
                       const std::string key = item.first.as<std::string>(), full = k + "." + key;
                       if (item.second.IsScalar()) {
                         s.control_buttons[key + "/short"] = r.text(item.second, full);
                         continue;
                       }
                       if (!item.second.IsMap()) r.fail(full, "expected a command or {short: C, long: C, double: C}");
                       for (const auto& press : item.second) {
                         const std::string p = press.first.as<std::string>();
                         if (p != "short" && p != "long" && p != "double")
                           r.fail(full + "." + p, "unknown press '" + p + "'; expected short, long or double");
                         s.control_buttons[key + "/" + p] = r.text(press.second, full + "." + p);
                       }
                     }
                   }}})});
  try {
    s.validate();
  } catch (const Error& e) {
    throw Error(origin + ": " + e.what());
  }
  return s;
}

AssistSettings load_assist_settings(const std::filesystem::path& path) {
  return parse_assist_settings(read_file(path), "assist settings '" + path.string() + "'");
}

std::string assist_settings_to_yaml(const AssistSettings& s) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  auto map = [&e](const char* name, const std::function<void()>& body) {
    e << YAML::Key << name << YAML::Value << YAML::BeginMap;
    body();
    e << YAML::EndMap;
  };
  map("cycles", [&] {
    e << YAML::Key << "obstacle" << YAML::Value << s.cycle_obstacle_s << YAML::Key << "transparency" << YAML::Value
      << s.cycle_transparency_s << YAML::Key << "walkable" << YAML::Value << s.cycle_walkable_s << YAML::Key
      << "object" << YAML::Value << s.cycle_object_s;
  });
  map("thresholds", [&] {
    e << YAML::Key << "obstacle_m" << YAML::Value << s.obstacle_m << YAML::Key << "transparency" << YAML::Value
      << s.transparency << YAML::Key << "walkable" << YAML::Value << s.walkable;
  });
  map("functions", [&] {
    e << YAML::Key << "obstacle" << YAML::Value << s.obstacle_on << YAML::Key << "transparency" << YAML::Value
      << s.transparency_on << YAML::Key << "walkable" << YAML::Value << s.walkable_on << YAML::Key << "object"
      << YAML::Value << s.object_on;
  });
  e << YAML::Key << "mute" << YAML::Value << s.mute;
  map("channels", [&] {
    for (AssistFunction f : {AssistFunction::obstacle, AssistFunction::transparency, AssistFunction::walkable,
                             AssistFunction::object, AssistFunction::search, AssistFunction::count})
      e << YAML::Key << function_name(f) << YAML::Value << channel_name(s.channel(f));
  });
  map("depth", [&] { e << YAML::Key << "scale" << YAML::Value << s.depth_scale; });
  map("obstacle", [&] {
    e << YAML::Key << "exclude_path" << YAML::Value << s.obstacle_exclude_path << YAML::Key
      << "early_warning_frames" << YAML::Value << s.obstacle_early_frames;
  });
  map("transparency", [&] {
    e << YAML::Key << "early_warning_frames" << YAML::Value << s.transparency_early_frames << YAML::Key
      << "early_warning_ratio" << YAML::Value << s.transparency_early_ratio;
  });
  map("walkable", [&] { e << YAML::Key << "block_transparent" << YAML::Value << s.walkable_block_transparent; });
  map("object", [&] {
    e << YAML::Key << "min_area" << YAML::Value << s.object_min_area << YAML::Key << "direction" << YAML::Value
      << s.object_direction << YAML::Key << "distance" << YAML::Value << s.object_distance << YAML::Key << "ignore"
      << YAML::Value << YAML::Flow << s.object_ignore;
  });
  map("search", [&] { e << YAML::Key << "target" << YAML::Value << s.search_target; });
  map("speech", [&] {
    e << YAML::Key << "voice" << YAML::Value << s.speech_voice << YAML::Key << "rate_wpm" << YAML::Value
      << s.speech_rate_wpm;
  });
  map("tone", [&] {
    e << YAML::Key << "frequency_hz" << YAML::Value << s.tone_frequency_hz << YAML::Key << "volume" << YAML::Value
      << s.tone_volume;
  });
  map("audio", [&] { e << YAML::Key << "sample_rate" << YAML::Value << s.audio_sample_rate; });
  map("source", [&] {
    e << YAML::Key << "fps" << YAML::Value << s.source_fps << YAML::Key << "tum_max_difference_s" << YAML::Value
      << s.tum_max_difference_s;
  });
  map("control", [&] {
    e << YAML::Key << "long_press_s" << YAML::Value << s.control_long_press_s << YAML::Key << "double_press_s"
      << YAML::Value << s.control_double_press_s;
    const VoiceSettings& v = s.voice;
    e << YAML::Key << "voice" << YAML::Value << YAML::BeginMap << YAML::Key << "wake_word" << YAML::Value
      << v.wake_word << YAML::Key << "push_to_talk" << YAML::Value << v.push_to_talk << YAML::Key << "push_to_talk_max_s"
      << YAML::Value << v.push_to_talk_max_s << YAML::Key << "wake_threshold"
      << YAML::Value << v.wake_threshold << YAML::Key << "command_threshold" << YAML::Value << v.command_threshold
      << YAML::Key << "margin_threshold" << YAML::Value << v.margin_threshold << YAML::Key << "noisy_wake_threshold"
      << YAML::Value << v.noisy_wake_threshold << YAML::Key << "noisy_command_threshold" << YAML::Value
      << v.noisy_command_threshold << YAML::Key << "noisy_margin_threshold" << YAML::Value << v.noisy_margin_threshold
      << YAML::Key << "push_to_talk_noisy_command_threshold" << YAML::Value << v.push_to_talk_noisy_command_threshold
      << YAML::Key << "push_to_talk_noisy_margin_threshold" << YAML::Value << v.push_to_talk_noisy_margin_threshold << YAML::Key << "noisy_below_snr_db"
      << YAML::Value << v.noisy_below_snr_db << YAML::Key << "stray_speech_s" << YAML::Value << v.stray_speech_s
      << YAML::Key << "stray_confidence" << YAML::Value << v.stray_confidence << YAML::Key << "denoise" << YAML::Value << v.denoise << YAML::Key << "confirm"
      << YAML::Value << v.confirm << YAML::Key << "confirm_timeout_s" << YAML::Value << v.confirm_timeout_s
      << YAML::Key << "extra_classes" << YAML::Value << YAML::Flow << v.extra_classes << YAML::Key
      << "pronunciations" << YAML::Value << YAML::BeginMap;
    for (const auto& [w, p] : v.pronunciations) e << YAML::Key << w << YAML::Value << p;
    e << YAML::EndMap << YAML::Key << "model_dir" << YAML::Value << v.model_dir << YAML::Key << "enrolled_model_dir"
      << YAML::Value << v.enrolled_model_dir << YAML::EndMap;
    e << YAML::Key << "keys" << YAML::Value << YAML::BeginMap;
    for (const auto& [k, c] : s.control_keys) e << YAML::Key << k << YAML::Value << c;
    e << YAML::EndMap << YAML::Key << "buttons" << YAML::Value << YAML::BeginMap;
    std::map<std::string, std::map<std::string, std::string>> by_key;
    for (const auto& [k, c] : s.control_buttons) {
      const auto slash = k.find('/');
      by_key[k.substr(0, slash)][slash == std::string::npos ? "short" : k.substr(slash + 1)] = c;
    }
    for (const auto& [k, presses] : by_key) {
      e << YAML::Key << k << YAML::Value << YAML::Flow << YAML::BeginMap;
      for (const auto& [p, c] : presses) e << YAML::Key << p << YAML::Value << c;
      e << YAML::EndMap;
    }
    e << YAML::EndMap;
  });
  map("condition", [&] {
    const ConditionOptions& c = s.condition_options;
    e << YAML::Key << "enabled" << YAML::Value << s.condition << YAML::Key << "impulse" << YAML::Value << c.impulse
      << YAML::Key << "impulse_min_share" << YAML::Value << c.impulse_min_share << YAML::Key << "denoise"
      << YAML::Value << c.denoise << YAML::Key << "noise_threshold" << YAML::Value << c.noise_threshold
      << YAML::Key << "denoise_method" << YAML::Value << c.denoise_method << YAML::Key << "blur_per_sqrt_noise"
      << YAML::Value << c.blur_per_sqrt_noise << YAML::Key << "max_blur" << YAML::Value << c.max_blur << YAML::Key
      << "levels" << YAML::Value << c.levels << YAML::Key << "min_range" << YAML::Value << c.min_range << YAML::Key
      << "max_gain" << YAML::Value << c.max_gain << YAML::Key << "white_balance" << YAML::Value << c.white_balance
      << YAML::Key << "max_cast" << YAML::Value << c.max_cast;
  });
  map("faults", [&] {
    e << YAML::Key << "after_s" << YAML::Value << s.fault_after_s << YAML::Key << "repeat_s" << YAML::Value
      << s.fault_repeat_s << YAML::Key << "slow_ms" << YAML::Value << s.fault_slow_ms << YAML::Key << "dark_level"
      << YAML::Value << s.fault_dark_level << YAML::Key << "dropped_ratio" << YAML::Value << s.fault_dropped_ratio
      << YAML::Key << "thermal_c" << YAML::Value << s.fault_thermal_c;
  });
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace t4t
