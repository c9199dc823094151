#pragma once
// Each subcommand of `t4t` lives in its own file and registers itself here, so adding a command
// touches no other file:
//   static int run_info(const InfoOptions&);
//   T4T_COMMAND(info) { auto* cmd = app.add_subcommand("info", "..."); ...; cmd->callback([]{ exit_code() = run(...); }); }
#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace t4t::cli {

using CommandSetup = std::function<void(CLI::App& app)>;

bool register_command(const std::string& name, CommandSetup setup);
// The exit code the chosen command sets (0 = success).
int& exit_code();

// "512x512" or "512" -> {height, width}; throws t4t::Error on anything else.
std::pair<int, int> parse_size(const std::string& text);
// "12,13" -> {12, 13}; throws t4t::Error on anything else.
std::vector<int> parse_int_list(const std::string& text, const std::string& what);
std::vector<double> parse_double_list(const std::string& text, const std::string& what);
std::vector<std::string> split(const std::string& text, char sep);

}  // namespace t4t::cli

#define T4T_COMMAND(name)                                                                 \
  static void t4t_setup_command_##name(CLI::App& app);                                   \
  static const bool t4t_registered_##name = ::t4t::cli::register_command(#name, t4t_setup_command_##name); \
  static void t4t_setup_command_##name(CLI::App& app)
