#pragma once
// Running helper programs (espeak-ng, an audio player) without a shell, so no text is ever
// interpreted as a command (internal).
#include <atomic>
#include <string>
#include <vector>

namespace t4t::detail {

// Whether `program` is found on PATH.
bool program_on_path(const std::string& program);
// Runs argv, returns its stdout; throws t4t::Error when it cannot start or exits non-zero.
std::string run_capture_stdout(const std::vector<std::string>& argv);
// Runs argv with `input` on its stdin and waits; returns the exit status (-1: could not start;
// -SIGNAL: killed by that signal). `pid`, when given, holds the child's pid while it runs (0 after),
// so that another thread can stop it.
int run_with_stdin(const std::vector<std::string>& argv, const std::string& input, std::atomic<int>* pid = nullptr);

}  // namespace t4t::detail
