// t4t listen: the voice recogniser over a WAV file, as fast as it decodes: what it would say and do.
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include <fmt/format.h>

#include "command.h"
#include "t4t/assist/settings.h"
#include "t4t/assist/voice.h"
#include "t4t/core/error.h"

namespace t4t::cli {
namespace {
struct ListenArgs {
  std::string wav, config, presses;
  bool json = false, all = false, push_to_talk = false, no_confirm = false, no_denoise = false;
  VoiceSettings voice;
  std::vector<std::string> decoder_args;
};

// The options given on the command line, over control.voice of --config.
std::vector<std::pair<CLI::Option*, std::function<void(VoiceSettings&, const VoiceSettings&)>>> overrides;

// --presses: one press of the talk button a line, "DOWN UP" in seconds of the recording ('#' starts
// a comment).
std::vector<std::pair<double, double>> read_presses(const std::string& path) {
  std::ifstream in(path);
  check(in.good(), "--presses '" + path + "' does not open");
  std::vector<std::pair<double, double>> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    line = line.substr(0, line.find('#'));
    std::istringstream fields(line);
    double down = 0, up = 0;
    std::string rest;
    if (!(fields >> down)) {
      check(line.find_first_not_of(" \t\r") == std::string::npos,
            fmt::format("--presses '{}' line {}: '{}' is not 'DOWN UP' (seconds)", path, n, line));
      continue;
    }
    check(static_cast<bool>(fields >> up) && !(fields >> rest) && std::isfinite(down) && std::isfinite(up) &&
              down >= 0 && up > down,
          fmt::format("--presses '{}' line {}: '{}': expected 'DOWN UP', seconds with 0 <= DOWN < UP", path, n, line));
    out.emplace_back(down, up);
  }
  return out;
}

int run_listen(ListenArgs& a) {
  if (!a.config.empty()) {
    VoiceSettings v = load_assist_settings(a.config).voice;
    for (const auto& [opt, apply] : overrides)
      if (opt->count() > 0) apply(v, a.voice);
    a.voice = v;
  }
  a.voice.real_time = false;
  if (a.push_to_talk) a.voice.push_to_talk = true;
  if (a.no_confirm) a.voice.confirm = false;
  if (a.no_denoise) a.voice.denoise = false;
  if (!a.decoder_args.empty()) a.voice.decoder_args = a.decoder_args;
  std::vector<std::pair<double, double>> presses;
  if (!a.presses.empty()) {
    check(a.voice.push_to_talk, "--presses '" + a.presses + "': the talk button's presses need --push-to-talk");
    presses = read_presses(a.presses);
  }
  for (const VoiceEvent& e : listen_wav(a.wav, a.voice, presses)) {
    if (!a.all && e.command.empty() && e.say.empty()) continue;
    if (a.json) {
      nlohmann::json j = {{"t", e.t},
                          {"start", e.start},
                          {"decision", e.decision},
                          {"heard", e.heard},
                          {"wake_confidence", e.wake_confidence},
                          {"command_confidence", e.command_confidence},
                          {"margin", e.margin},
                          {"stray_speech_s", e.stray_speech_s},
                          {"snr_db", e.snr_db}};
      if (!e.second_heard.empty()) j["second_heard"] = e.second_heard;
      if (e.enrolled) j["enrolled"] = true;
      if (!e.command.empty()) j["command"] = e.command;
      if (!e.say.empty()) j["say"] = e.say;
      if (!e.asked.empty()) j["asked"] = e.asked;
      if (a.all) {  // the best path word by word: [word, start s, end s, confidence]
        nlohmann::json w = nlohmann::json::array();
        for (const auto& v : e.words) w.push_back({v.word, v.start, v.end, v.confidence});
        j["words"] = w;
      }
      std::cout << j.dump() << "\n";
    } else if (!e.command.empty()) {
      std::cout << fmt::format("{:8.2f}  command  {}\n", e.t, e.command);
    } else if (!e.say.empty()) {
      std::cout << fmt::format("{:8.2f}  say      {}\n", e.t, e.say);
    } else {
      std::cout << fmt::format("{:8.2f}  ignored  '{}' (wake {:.2f}, command {:.2f}, stray speech {:.2f} s)\n", e.t,
                               e.heard, e.wake_confidence, e.command_confidence, e.stray_speech_s);
    }
  }
  return 0;
}
}  // namespace

T4T_COMMAND(listen) {
  static ListenArgs args;
  CLI::App* cmd = app.add_subcommand("listen", "voice commands in a WAV file (any rate and channels: converted to 16 kHz mono), as fast as it decodes");
  cmd->add_option("--wav", args.wav, "the recording")->required();
  cmd->add_flag("--json", args.json, "one JSON object a line: t, decision, heard, confidences, command / say / asked");
  cmd->add_flag("--all", args.all, "also the utterances that were ignored (not addressed to the system)");
  cmd->add_option("--config", args.config, "assistance settings (YAML): control.voice gives the defaults below");
  auto over = [](CLI::Option* o, auto member) {
    overrides.emplace_back(o, [member](VoiceSettings& to, const VoiceSettings& from) { to.*member = from.*member; });
    return o;
  };
  over(cmd->add_option("--wake-word", args.voice.wake_word, "the wake word")->capture_default_str(),
       &VoiceSettings::wake_word);
  cmd->add_flag("--push-to-talk", args.push_to_talk,
                "no wake word: the recording is what was said with the talk button held (or see --presses)");
  cmd->add_option("--presses", args.presses,
                  "with --push-to-talk: a file of the talk button's presses, 'DOWN UP' seconds a line; only what is "
                  "said while it is held counts");
  over(cmd->add_option("--wake-threshold", args.voice.wake_threshold, "confidence the wake word needs")
           ->capture_default_str(),
       &VoiceSettings::wake_threshold);
  over(cmd->add_option("--command-threshold", args.voice.command_threshold, "confidence a command needs, else 'say again'")
           ->capture_default_str(),
       &VoiceSettings::command_threshold);
  over(cmd->add_option("--margin-threshold", args.voice.margin_threshold,
                       "how far a command must beat the best other one (per frame of its words), else 'say again'")
           ->capture_default_str(),
       &VoiceSettings::margin_threshold);
  over(cmd->add_option("--noisy-wake-threshold", args.voice.noisy_wake_threshold, "the wake word's below --noisy-below-snr")
           ->capture_default_str(),
       &VoiceSettings::noisy_wake_threshold);
  over(cmd->add_option("--noisy-command-threshold", args.voice.noisy_command_threshold,
                       "the command's below --noisy-below-snr")
           ->capture_default_str(),
       &VoiceSettings::noisy_command_threshold);
  over(cmd->add_option("--noisy-margin-threshold", args.voice.noisy_margin_threshold,
                       "the margin needed below --noisy-below-snr")
           ->capture_default_str(),
       &VoiceSettings::noisy_margin_threshold);
  over(cmd->add_option("--noisy-below-snr", args.voice.noisy_below_snr_db,
                       "an utterance less than this many dB over the noise floor is noisy")
           ->capture_default_str(),
       &VoiceSettings::noisy_below_snr_db);
  over(cmd->add_option("--stray-speech", args.voice.stray_speech_s,
                       "seconds of speech around the words that make an utterance talk, ignored")
           ->capture_default_str(),
       &VoiceSettings::stray_speech_s);
  over(cmd->add_option("--confirm-timeout", args.voice.confirm_timeout_s, "seconds a safety-off command waits for 'yes'")
           ->capture_default_str(),
       &VoiceSettings::confirm_timeout_s);
  cmd->add_flag("--no-confirm", args.no_confirm, "run safety-off commands at once (measurements)");
  cmd->add_flag("--no-denoise", args.no_denoise, "decode noisy utterances as they are, once (no noise suppression)");
  over(cmd->add_option("--enrolled-model", args.voice.enrolled_model_dir,
                       "the wearer's enrolled model (scripts/voice_enroll.sh), for quiet utterances"),
       &VoiceSettings::enrolled_model_dir);
  cmd->add_option("--decoder-arg", args.decoder_args, "a pocketsphinx option, repeated: --decoder-arg=-lw --decoder-arg=2");
  cmd->callback([] { exit_code() = run_listen(args); });
}

}  // namespace t4t::cli
