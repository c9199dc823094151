// libFuzzer target: the text the wearer (or a file) gives a running `t4t assist`. The first byte
// picks what the rest is:
//   0  a --commands file ("SECONDS COMMAND" lines, src/assist/pipeline.cpp load_user_commands)
//   1  live command lines on standard input, through the real input (make_control_input("stdin")
//      reading a pipe on fd 0) and the command check every queued command goes through
//   2  a --faults plan (parse_fault_plan)
//   3  a --source spec and a --serve address (parse_source_spec, parse_serve_address)
//   4  a recorded input device: struct input_event records read by the evdev input's own code on the
//      recording's clock (replay_input_events), with the shipped button map
// Each ends in a value or a t4t::Error.
#include <sys/ioctl.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <thread>

#include "fuzz_util.h"
#include "t4t/assist/control.h"
#include "t4t/assist/pipeline.h"
#include "t4t/assist/source.h"
#include "t4t/assist/web.h"
#include "t4t/core/error.h"

using namespace t4t;

namespace {
void live_lines(const std::string& text) {
  int p[2];
  if (::pipe(p) != 0) fuzz::bug("pipe");
  if (p[0] != STDIN_FILENO) {  // fd 0 is free after the last input: pipe() may give it back
    if (::dup2(p[0], STDIN_FILENO) < 0) fuzz::bug("dup2");
    ::close(p[0]);
  }
  AssistSettings settings;
  auto input = make_control_input("stdin", settings);
  CommandQueue queue;
  input->start(queue, [] { return 1.0; });
  size_t at = 0;
  while (at < text.size()) {  // a pipe holds 64 KiB; the input reads while this writes
    const ssize_t n = ::write(p[1], text.data() + at, text.size() - at);
    if (n <= 0) break;
    at += static_cast<size_t>(n);
  }
  ::close(p[1]);
  // stop() ends the input's thread at its next poll: first let it read everything
  for (int left = 1, i = 0; left > 0 && i < 20000 && ::ioctl(STDIN_FILENO, FIONREAD, &left) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::microseconds(20));
  std::this_thread::sleep_for(std::chrono::microseconds(200));
  input->stop();
  ::close(STDIN_FILENO);
  for (const auto& c : queue.drain()) {
    if (c.source != "stdin") fuzz::bug("a stdin line came from '" + c.source + "'");
    (void)check_command(c.command);
  }
}
void input_events(const std::string& bytes) {
  const auto path = fuzz::fresh_dir() / "event0";
  fuzz::put(path, bytes);
  CommandQueue queue;
  replay_input_events(path.string(), AssistSettings{}, queue);
  double last = 0;
  for (const auto& c : queue.drain()) {
    if (c.source != "evdev") fuzz::bug("a button press came from '" + c.source + "'");
    if (!std::isfinite(c.t) || c.t < last) fuzz::bug("a button press at time " + std::to_string(c.t));
    last = c.t;
    if (c.say.empty()) (void)check_command(c.command);
  }
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::signal(SIGPIPE, SIG_IGN);  // an input that stopped reading: write() fails instead
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 5) {
      case 0: {
        const auto path = fuzz::fresh_dir() / "commands.txt";
        fuzz::put(path, text);
        for (const auto& c : load_user_commands(path)) (void)check_command(c.command);
        break;
      }
      case 1: live_lines(text); break;
      case 2: (void)parse_fault_plan(text); break;
      case 4: input_events(text); break;
      default: {
        const auto parts = fuzz::split_parts(text, 2);
        try {
          (void)parse_source_spec(parts[0]);
        } catch (const Error&) {
        }
        if (parts.size() > 1) {
          std::string host;
          int port = 0;
          parse_serve_address(parts[1], host, port);
          if (port < 0 || port > 65535) fuzz::bug("parse_serve_address gave port " + std::to_string(port));
          (void)is_loopback_address(host);
        }
      }
    }
  } catch (const Error&) {
  }
  return 0;
}
