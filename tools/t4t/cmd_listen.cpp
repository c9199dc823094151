// t4t listen: the voice recogniser over a WAV file, as fast as it decodes: what it would say and do.
#include <nlohmann/json.hpp>

#include <iostream>

#include <fmt/format.h>

#include "command.h"
#include "t4t/assist/voice.h"

namespace t4t::cli {
namespace {
struct ListenArgs {
  std::string wav;
  bool json = false, all = false, push_to_talk = false, no_confirm = false;
  VoiceSettings voice;
  std::vector<std::string> decoder_args;
};

int run_listen(ListenArgs& a) {
  a.voice.real_time = false;
  a.voice.push_to_talk = a.push_to_talk;
  a.voice.confirm = !a.no_confirm;
  a.voice.decoder_args = a.decoder_args;
  for (const VoiceEvent& e : listen_wav(a.wav, a.voice)) {
    if (!a.all && e.command.empty() && e.say.empty()) continue;
    if (a.json) {
      nlohmann::json j = {{"t", e.t},
                          {"decision", e.decision},
                          {"heard", e.heard},
                          {"wake_confidence", e.wake_confidence},
                          {"command_confidence", e.command_confidence}};
      if (!e.command.empty()) j["command"] = e.command;
      if (!e.say.empty()) j["say"] = e.say;
      if (!e.asked.empty()) j["asked"] = e.asked;
      std::cout << j.dump() << "\n";
    } else if (!e.command.empty()) {
      std::cout << fmt::format("{:8.2f}  command  {}\n", e.t, e.command);
    } else if (!e.say.empty()) {
      std::cout << fmt::format("{:8.2f}  say      {}\n", e.t, e.say);
    } else {
      std::cout << fmt::format("{:8.2f}  ignored  '{}' (wake {:.2f}, command {:.2f})\n", e.t, e.heard,
                               e.wake_confidence, e.command_confidence);
    }
  }
  return 0;
}
}  // namespace

T4T_COMMAND(listen) {
  static ListenArgs args;
  CLI::App* cmd = app.add_subcommand("listen", "voice commands in a WAV file (16 kHz mono), as fast as it decodes");
  cmd->add_option("--wav", args.wav, "the recording")->required();
  cmd->add_flag("--json", args.json, "one JSON object a line: t, decision, heard, confidences, command / say / asked");
  cmd->add_flag("--all", args.all, "also the utterances that were ignored (not addressed to the system)");
  cmd->add_option("--wake-word", args.voice.wake_word, "the wake word")->capture_default_str();
  cmd->add_flag("--push-to-talk", args.push_to_talk, "no wake word (the recording is what was said with the button held)");
  cmd->add_option("--wake-threshold", args.voice.wake_threshold, "confidence the wake word needs")->capture_default_str();
  cmd->add_option("--command-threshold", args.voice.command_threshold, "confidence a command needs, else 'say again'")
      ->capture_default_str();
  cmd->add_option("--confirm-timeout", args.voice.confirm_timeout_s, "seconds a safety-off command waits for 'yes'")
      ->capture_default_str();
  cmd->add_flag("--no-confirm", args.no_confirm, "run safety-off commands at once (measurements)");
  cmd->add_option("--decoder-arg", args.decoder_args, "a pocketsphinx option, repeated: --decoder-arg=-lw --decoder-arg=2");
  cmd->callback([] { exit_code() = run_listen(args); });
}

}  // namespace t4t::cli
