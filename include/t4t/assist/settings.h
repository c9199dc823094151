#pragma once
// Every setting of the navigation-assistance system, with the paper's defaults (Trans4Trans,
// Algorithm 1: theta_obstacle 1.0 m, theta_trans 0.5, theta_walkable 0.4, a 2 s cycle) plus the
// features the paper's user study asked for (a faster 1 s obstacle cycle, switches, channels,
// search and count). configs/assist.yaml holds the same values; a key that is not listed here is
// an error naming the key, so a typo never silently falls back to a default.
#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "t4t/data/condition.h"

namespace t4t {

// The assistance functions, in priority order (obstacle first). Search and count answer user
// requests; they rank between the safety functions (obstacle, transparency) and walkable.
enum class AssistFunction { obstacle = 0, transparency = 1, count = 2, search = 3, walkable = 4, object = 5 };
constexpr int kNumAssistFunctions = 6;
// How a message reaches the walker.
enum class FeedbackChannel { vibration, speech, tone };

const char* function_name(AssistFunction f);  // "obstacle", "transparency", ...
const char* channel_name(FeedbackChannel c);  // "vibration", "speech", "tone"
// Throw t4t::Error listing the valid names.
AssistFunction parse_function(const std::string& name);
FeedbackChannel parse_channel(const std::string& name);

// Voice commands (t4t/assist/voice.h), configs/assist.yaml's control.voice.
struct VoiceSettings {
  // The wake word. "navigator": four syllables that pocketsphinx's en-us model tells apart from
  // everyday words (N AE V AH G EY T ER, in its dictionary), and that people rarely say near a walker.
  std::string wake_word = "navigator";
  // Push-to-talk instead of the wake word: only audio while set_push_to_talk(true) counts.
  bool push_to_talk = false;
  // A press held longer than this is not a command (a stuck button, the trigger held by the grip):
  // its audio is dropped, the wearer is told once, and nothing is listened to until it is let go.
  // While the button is held (up to this long) the system's normal sentences wait and one in
  // progress stops, so that the wearer's words are heard; obstacle, glass and fault warnings still play.
  double push_to_talk_max_s = 10.0;
  // Confidence: three measures of each utterance, each with a threshold below which it is not taken,
  // one set for quiet utterances and one for noisy ones (chosen on espeak-ng voices apart from the
  // reported ones: scripts/voice_accuracy.sh, docs/assist.md).
  // 1. The grammar path's acoustic log-likelihood per frame (natural log) minus that of the best
  //    free phone sequence over the same frames (0: as good as any phones; speech forced into the
  //    grammar that is not a command scores far lower). Below `wake_threshold` on the wake word:
  //    not addressed to us, ignored. Below `command_threshold` on the command: "say again".
  // 2. The margin: how far the heard command's path beats the best path of every other command
  //    (log-likelihood difference, natural log, per 10 ms frame of the command's words; 1000: no
  //    other command stayed within the beam). Below `margin_threshold`: "say again".
  // 3. Quiet or noisy: an utterance less than `noisy_below_snr_db` over the noise floor (its
  //    loudest 100 ms over the 20th percentile of the 3 s before it) is held to the noisy_*
  //    thresholds, on the lower of the two denoised decodes' measures (`denoise`).
  // 4. Talk: `stray_speech_s` seconds or more of the utterance that its path takes as silence or
  //    noise while free phones fit them better by more than -`stray_confidence` per frame (speech
  //    around the words: "the navigator on the ship checked the map"): not addressed to us, ignored.
  double wake_threshold = -4.5;
  double command_threshold = -5.0;
  double margin_threshold = 0.25;
  double noisy_wake_threshold = -5.5;
  double noisy_command_threshold = -6.0;
  double noisy_margin_threshold = 0.36;
  // Push-to-talk has no wake word to pass: a noisy utterance is held to these instead of
  // noisy_command_threshold and noisy_margin_threshold (babble gave 1-3% wrong commands with those).
  double push_to_talk_noisy_command_threshold = -4.5;
  double push_to_talk_noisy_margin_threshold = 0.4;
  double noisy_below_snr_db = 40;
  double stray_speech_s = 0.5;
  double stray_confidence = -4.0;
  // Noise suppression for noisy utterances: decoded twice after a log-MMSE filter (the noise
  // spectrum of the pause before the utterance, held fixed and tracked through it), and a command
  // counts only when both decodes hear it; the noisy_* thresholds apply to the lower of their
  // measures. false: noisy utterances are decoded as they are, once.
  bool denoise = true;
  // A safety-off command (off obstacle, off transparency, mute) waits this long for "yes".
  double confirm_timeout_s = 5.0;
  bool confirm = true;  // false: run those at once (measurements only)
  // Extra classes for search/count, beside the engine's object classes: spoken words = command
  // words. Words missing from the model's dictionary need a pronunciation in `pronunciations`.
  std::vector<std::string> extra_classes;
  std::map<std::string, std::string> pronunciations;  // word -> CMU phones, e.g. "AH N M Y UW T" (variants: "A|B")
  // A WAV file is read in real time against the clock given to start() (sample n no earlier than
  // start + n/16000 s). false: as fast as it decodes, stamped start + n/16000 (`t4t listen`).
  bool real_time = true;
  // More pocketsphinx options, e.g. {"-lw", "2"} (tuning).
  std::vector<std::string> decoder_args;
  // The acoustic model and dictionary (Debian's pocketsphinx-en-us).
  std::string model_dir = "/usr/share/pocketsphinx/model/en-us";
  // The wearer's own acoustic model, adapted to their voice by scripts/voice_enroll.sh (a directory
  // holding en-us/): quiet utterances are decoded with it, noisy ones with model_dir's. Empty: none.
  std::string enrolled_model_dir;
};

struct AssistSettings {
  // Seconds per decision cycle, per function (the paper: n = 2 s for everything; the user study
  // asked for a faster obstacle warning). Search and count follow cycle_object.
  double cycle_obstacle_s = 1.0, cycle_transparency_s = 2.0, cycle_walkable_s = 2.0, cycle_object_s = 2.0;

  // Algorithm 1's thresholds. The comparisons are strict, as in the paper:
  // obstacle if mean depth < obstacle_m; transparency if ratio > transparency; walkable if R > walkable.
  double obstacle_m = 1.0, transparency = 0.5, walkable = 0.4;

  // Functions on/off (search and count are on whenever a request is active) and mute-all.
  bool obstacle_on = true, transparency_on = true, walkable_on = true, object_on = true;
  bool mute = false;

  // The channel of each function (the paper: vibration for obstacles, speech for the rest).
  std::array<FeedbackChannel, kNumAssistFunctions> channels = {
      FeedbackChannel::vibration, FeedbackChannel::speech, FeedbackChannel::speech,
      FeedbackChannel::speech,    FeedbackChannel::speech, FeedbackChannel::speech};

  // Depth: raw 16-bit units per metre. 0 = the source's own convention (TUM RGB-D 5000, every other
  // source 1000 = millimetres, the RealSense convention). Depth 0 is "no measurement", never "close".
  double depth_scale = 0;

  // Obstacle: leave floor (path) pixels out of the mean depth (the floor ahead is not an obstacle);
  // the paper averages all valid depth, so this is off by default.
  bool obstacle_exclude_path = false;
  // Early warning, so that aggregation never makes a warning late: when this many consecutive frames
  // each have mean depth < obstacle_m, the warning is given at once instead of at the cycle's end
  // (the obstacle cycle then restarts). 0 = off (the paper's behaviour: only at the cycle's end).
  int obstacle_early_frames = 3;
  // The same for glass: when this many consecutive frames each have more than `transparency` of the
  // view covered by transparent stuff (window, glass door and glass wall together: close up, a model
  // often splits one pane between them), the glass with the largest share is named at once (the
  // transparency cycle then restarts; the cycle's own rule stays the paper's, per class). Glass often
  // gives no depth, so the obstacle warning cannot stand in for it; with a 2 s cycle the walker can
  // be within 1 m before the cycle's average says "glass door". 0 = off (only at the cycle's end).
  int transparency_early_frames = 3;
  // The share of the view, all glass together, that counts for that streak. Below the paper's 0.5:
  // a model's masks cover less of a pane than the truth does (the demo model's peak at 40-44% of the
  // view where the truth has 56%), and a smaller share comes earlier, further from the pane; chosen
  // on that walk and the sim-bench walks of seed 0, checked on those of seed 1 (README).
  double transparency_early_ratio = 0.4;

  // Safety: a walking direction is never offered while transparent stuff (window, glass door,
  // glass wall) covers more than this fraction of that third; the walker hears the glass instead
  // ("glass door, ahead"). This is what keeps a wrong "forward" away from a closed glass door that
  // covers less than `transparency` of the whole image.
  double walkable_block_transparent = 0.2;

  // Objects: a class in a third is noise below this average fraction of the image.
  double object_min_area = 0.005;
  bool object_direction = true, object_distance = true;
  // Class names never announced as objects (e.g. [ceiling, wall]); the spec's default is none.
  std::vector<std::string> object_ignore;

  // Search mode: a class name (e.g. "chair") or "" for off. While on, only that class is announced
  // as an object (with direction and distance), and it ranks above walkable.
  std::string search_target;

  // Speech and tones.
  std::string speech_voice = "en";
  int speech_rate_wpm = 175;
  double tone_frequency_hz = 880;  // one fixed pitch: volume and rhythm carry the meaning
  double tone_volume = 0.8;
  int audio_sample_rate = 22050;

  // Sources without timestamps (a folder of pairs without frames.txt, a camera without a clock):
  // frames are spaced 1/fps apart.
  double source_fps = 10;
  // TUM RGB-D association: the largest colour/depth timestamp difference accepted (associate.py).
  double tum_max_difference_s = 0.02;

  // Faults: every way the system can stop seeing is said (earcon + phrase) within a second of its
  // start, repeated while it lasts, and its end is said too (see t4t/assist/faults.h).
  double fault_after_s = 0.5;     // a condition that lasts this long is a fault
  double fault_repeat_s = 10;     // said again this often while it lasts; 0 = only at its start
  double fault_slow_ms = 500;     // p95 of the frame processing time over the last second above this
  double fault_dark_level = 8;    // mean brightness (0..255) below which a colour frame is black
  double fault_dropped_ratio = 0.5;  // share of unreadable frames over the last second
  double fault_thermal_c = 85;    // a thermal zone above this many degrees Celsius; 0 = not watched

  // The camera front end before the model (t4t/data/condition.h): salt-and-pepper values, sensor
  // noise, washed-out levels and a strong colour cast restored at the model's input size; a clean
  // frame passes unchanged. New settings (the phone page's) reach the segmenter at once.
  bool condition = true;
  ConditionOptions condition_options;
  // the options the segmenter takes: condition_options when `condition`, else none
  std::optional<ConditionOptions> condition_front_end() const {
    return condition ? std::optional<ConditionOptions>(condition_options) : std::nullopt;
  }

  // Live control (t4t/assist/control.h). Terminal single keys (a TTY on --control stdin): key -> command.
  std::map<std::string, std::string> control_keys = {
      {"m", "toggle mute"},        {"s", "search next"},       {"c", "count"},
      {"r", "repeat"},             {"i", "status"},            {"1", "toggle obstacle"},
      {"2", "toggle transparency"}, {"3", "toggle walkable"},  {"4", "toggle object"},
      {"+", "louder"},             {"-", "quieter"},           {">", "faster"},
      {"<", "slower"}};
  // Input-device buttons (--control evdev:/dev/input/eventN): "KEY_NAME/press" -> command, press
  // one of short, long, double; or "KEY_NAME/short" -> "talk" (kTalkButton, t4t/assist/control.h):
  // held while speaking, push-to-talk. Defaults: a common gamepad (A/B/X/Y, shoulder buttons) and a
  // 3-button presenter clicker (page up, page down, the "blank screen" key B).
  std::map<std::string, std::string> control_buttons = {
      {"BTN_SOUTH/short", "repeat"},        {"BTN_SOUTH/long", "status"},
      {"BTN_EAST/short", "toggle mute"},    {"BTN_NORTH/short", "count"},
      {"BTN_WEST/short", "search next"},    {"BTN_WEST/long", "search off"},
      {"BTN_TL/short", "quieter"},          {"BTN_TR/short", "louder"},
      {"BTN_TL/long", "slower"},            {"BTN_TR/long", "faster"},
      {"BTN_SELECT/long", "toggle transparency"}, {"BTN_START/long", "toggle obstacle"},
      {"KEY_PAGEDOWN/short", "repeat"},     {"KEY_PAGEDOWN/long", "status"},
      {"KEY_PAGEDOWN/double", "count"},     {"KEY_PAGEUP/short", "search next"},
      {"KEY_PAGEUP/long", "search off"},    {"KEY_B/short", "toggle mute"},
      {"BTN_TR2/short", "talk"}};  // the right trigger, held: push-to-talk (control.voice.push_to_talk)
  double control_long_press_s = 0.6;     // held this long: a long press
  double control_double_press_s = 0.35;  // a second press within this after the first: a double press
  VoiceSettings voice;                   // --control voice (control.voice)

  double cycle_s(AssistFunction f) const;
  bool enabled(AssistFunction f) const;  // for search/count: true (they follow the request)
  FeedbackChannel channel(AssistFunction f) const { return channels[static_cast<int>(f)]; }
  // Throws t4t::Error naming the first setting out of range.
  void validate() const;
};

// Reads a YAML settings file (missing keys keep their defaults). Throws t4t::Error naming the file
// and the key on an unknown key, a wrong type or a value out of range.
AssistSettings load_assist_settings(const std::filesystem::path& path);
AssistSettings parse_assist_settings(const std::string& yaml_text, const std::string& origin = "settings");
// The settings as YAML text in the layout of configs/assist.yaml.
std::string assist_settings_to_yaml(const AssistSettings& s);

}  // namespace t4t
