// t4t assist: the navigation-assistance system. Reads a colour(+depth) stream, segments every frame
// with both heads of a dual-head model (or replays recorded masks), and gives the walker one message
// per cycle by the paper's priorities: obstacle (vibration), transparent stuff, walkable direction,
// nearest object (speech), plus search and count requests.
//   t4t assist --source tum:DIR --checkpoint ck.pth --events run.jsonl --view view.mp4 --speech wav:out/speech
//   t4t assist --source replay:DIR --config configs/assist.yaml --events run.jsonl
#include <atomic>
#include <csignal>
#include <iostream>

#include <signal.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "command.h"
#include "model_args.h"
#include "t4t/assist/pipeline.h"
#include "t4t/assist/settings.h"
#include "t4t/assist/web.h"
#include "t4t/core/error.h"
#include "t4t/model/config.h"
#include "t4t/runtime/segmenter.h"

namespace t4t::cli {
namespace {

std::atomic<bool>& stop_requested() {
  static std::atomic<bool> flag{false};
  return flag;
}
extern "C" void on_stop_signal(int) { stop_requested().store(true); }

// SIGINT and SIGTERM ask the pipeline to finish (a second one ends the process at once).
struct StopSignals {
  StopSignals() {
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;  // the second signal has its default effect
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
  struct sigaction old_int {}, old_term {};
};

struct AssistArgs {
  ModelArgs model;
  std::string source, checkpoint, size = "512x512", device = "cpu", dtype = "float32";
  const CLI::Option* size_flag = nullptr;
  int threads = 0;
  std::string config, events, view = "off", speech = "auto", tones = "auto", haptic = "auto", faults;
  std::string commands_file, search, serve;
  std::vector<std::string> off, controls;
  double depth_scale = -1;
  bool mute = false, no_frame_log = false, realtime = false;
  int max_frames = 0;
};

int run_assist_command(const AssistArgs& a) {
  AssistOptions o;
  o.source = a.source;
  o.settings = a.config.empty() ? AssistSettings{} : load_assist_settings(a.config);
  if (a.depth_scale >= 0) o.settings.depth_scale = a.depth_scale;
  if (a.mute) o.settings.mute = true;
  if (!a.search.empty()) o.settings.search_target = a.search;
  for (const auto& f : a.off) {
    switch (parse_function(f)) {
      case AssistFunction::obstacle: o.settings.obstacle_on = false; break;
      case AssistFunction::transparency: o.settings.transparency_on = false; break;
      case AssistFunction::walkable: o.settings.walkable_on = false; break;
      case AssistFunction::object: o.settings.object_on = false; break;
      default: throw Error("--off: '" + f + "' cannot be switched off (only obstacle, transparency, walkable, object)");
    }
  }
  o.settings.validate();
  o.events_path = a.events;
  o.view = a.view;
  o.speech = a.speech;
  if (o.speech == "auto") {
    o.speech = audio_output_available() ? "audio" : "off";
    if (o.speech == "off")
      spdlog::info("assist: no audio device here; speech is off (use --speech wav:DIR to write WAV files)");
  }
  o.tones = a.tones;
  o.haptic = a.haptic;
  o.max_frames = a.max_frames;
  o.log_frames = !a.no_frame_log;
  o.faults = a.faults;
  o.realtime = a.realtime;
  o.controls = a.controls;
  o.stop = &stop_requested();
  if (!a.commands_file.empty()) o.commands = load_user_commands(a.commands_file);

  // The network runs only for sources without their own masks.
  std::unique_ptr<FrameSegmenter> segmenter;
  if (parse_source_spec(a.source).kind != "replay") {
    const std::string checkpoint = weights_for(a.model, a.checkpoint, "t4t assist");
    segmenter = make_dual_head_segmenter(a.model, checkpoint, input_size_for(a.size_flag, a.size, checkpoint), a.device, a.dtype, a.threads,
                                         "t4t assist: RANDOM weights (--random-weights): the messages mean nothing",
                                         o.settings.condition_front_end());
  }

  // --serve: the phone page (t4t/assist/web.h), watching the pipeline and feeding its command queue.
  CommandQueue web_commands;
  std::unique_ptr<WebServer> web;
  if (!a.serve.empty()) {
    WebServerOptions wo;
    parse_serve_address(a.serve, wo.host, wo.port);
    wo.settings = o.settings;
    web = std::make_unique<WebServer>(wo, &web_commands);
    web->start();
    if (!is_loopback_address(wo.host))
      std::cerr << "warning: --serve on " << wo.host
                << ", not only this machine: anyone on that network who learns the URL can watch and control it\n";
    std::cerr << "assist: web page at " << web->url() << "\n" << std::flush;
    o.observer = web.get();
    o.extra_commands = &web_commands;
  }

  // SIGINT/SIGTERM finish the run: the event log, the video and the WAVs end under their names.
  StopSignals signals;
  const AssistSummary s = run_assist(o, segmenter.get());
  if (web) web->stop();
  std::cout << fmt::format("frames: {} ({} used, {} failed), messages: {}", s.frames, s.frames_ok, s.frames_failed,
                           s.messages.size());
  for (const auto& [f, n] : s.messages_per_function) std::cout << fmt::format(", {} {}", f, n);
  if (s.muted) std::cout << fmt::format(", muted {}", s.muted);
  std::cout << "\n\n" << s.timing_table();
  if (!a.events.empty()) std::cout << "event log: " << a.events << "\n";
  if (s.frames > 0 && s.frames_ok == 0)
    throw Error("no frame of '" + a.source + "' could be used; first problem: " + s.errors.front());
  if (s.ended_on_fault()) {
    std::string names;
    for (const auto& f : s.faults_at_end) names += (names.empty() ? "" : ", ") + f;
    spdlog::error("assist: the run ended on a fault: {}", names);
    return 3;
  }
  return 0;
}

}  // namespace

T4T_COMMAND(assist) {
  static AssistArgs args;
  CLI::App* cmd = app.add_subcommand("assist", "navigation assistance: RGB-D frames to vibration, speech and tones");
  cmd->add_option("--source", args.source,
                  "camera:N | tum:DIR | pairs:DIR | video:FILE | replay:DIR | realsense[:SERIAL]")
      ->required();
  add_model_options(cmd, args.model);
  add_weights_options(cmd, args.model, args.checkpoint);
  args.size_flag = cmd->add_option("--size", args.size,
                                   "model input size HEIGHTxWIDTH, multiples of 32 (default: the size.txt beside the checkpoint, else this)")
                       ->capture_default_str();
  cmd->add_option("--device", args.device, "cpu, cuda, cuda:N")->capture_default_str();
  cmd->add_option("--dtype", args.dtype, "float32, bfloat16 or int8 (int8: a checkpoint calibrated by t4t calibrate-int8)")->capture_default_str();
  cmd->add_option("--threads", args.threads, "CPU threads for the model (0: one per available core)");
  cmd->add_option("--config", args.config, "assistance settings (YAML, see configs/assist.yaml)");
  cmd->add_option("--events", args.events, "JSON-lines event log to write");
  cmd->add_option("--view", args.view, "window | DIR (PNG files) | FILE.mp4 | FILE.avi | off")->capture_default_str();
  cmd->add_option("--speech", args.speech, "audio | wav:DIR | off | auto (audio when a device exists)")
      ->capture_default_str();
  cmd->add_option("--tones", args.tones, "audio | wav:DIR | off | auto (where speech goes)")->capture_default_str();
  cmd->add_option("--haptic", args.haptic,
                  "auto (a rumble device, else the vibrations as tones) | evdev:/dev/input/eventN | log | off")
      ->capture_default_str();
  cmd->add_option("--faults", args.faults,
                  "inject faults for a test: KIND:FROM-TO[,...] (drop, stall, gone, black, nodepth, slow, nohaptic; seconds)");
  cmd->add_option("--control", args.controls,
                  "live commands from: stdin (lines; single keys on a terminal), evdev:/dev/input/eventN (buttons), "
                  "voice[:FILE.wav|alsa[:DEVICE]] (repeatable; key maps in configs/assist.yaml)");
  cmd->add_flag("--realtime", args.realtime,
                "play a recording in real time on a capture thread, newest frame winning (live sources always do)");
  cmd->add_option("--commands", args.commands_file,
                  "user requests, lines 'SECONDS COMMAND': mute, unmute, on|off FUNCTION, search CLASS, count [CLASS]");
  cmd->add_option("--search", args.search, "search mode from the start: announce only this class (e.g. chair)");
  cmd->add_option("--off", args.off, "switch functions off: obstacle, transparency, walkable, object")->delimiter(',');
  cmd->add_flag("--mute", args.mute, "start muted");
  cmd->add_option("--serve", args.serve,
                  "web page to watch and control the run: PORT (on 127.0.0.1) or ADDR:PORT; the URL with its access "
                  "token is printed on stderr");
  cmd->add_option("--depth-scale", args.depth_scale, "raw depth units per metre (1000 mm, 5000 TUM); default: the source's");
  cmd->add_option("--max-frames", args.max_frames, "stop after this many frames (0: the whole stream)");
  cmd->add_flag("--no-frame-log", args.no_frame_log, "leave the per-frame timing lines out of the event log");
  cmd->callback([] { exit_code() = run_assist_command(args); });
}

}  // namespace t4t::cli
