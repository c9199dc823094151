// t4t: the one command-line tool of the project. Each subcommand is in its own cmd_*.cpp file.
#include <cstdlib>
#include <iostream>
#include <map>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "command.h"
#include "t4t/core/error.h"
#include "t4t/runtime/inference.h"

namespace t4t::cli {

static std::map<std::string, CommandSetup>& registry() {
  static std::map<std::string, CommandSetup> r;
  return r;
}

bool register_command(const std::string& name, CommandSetup setup) {
  registry()[name] = std::move(setup);
  return true;
}

int& exit_code() {
  static int code = 0;
  return code;
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : text) {
    if (c == sep) { out.push_back(cur); cur.clear(); }
    else cur += c;
  }
  out.push_back(cur);
  return out;
}

std::vector<int> parse_int_list(const std::string& text, const std::string& what) {
  std::vector<int> out;
  for (const auto& part : split(text, ',')) {
    try {
      size_t used = 0;
      const int v = std::stoi(part, &used);
      if (used != part.size()) throw std::invalid_argument(part);
      out.push_back(v);
    } catch (const std::exception&) {
      throw Error(what + ": '" + text + "' is not a comma-separated list of integers (e.g. 12,13)");
    }
  }
  return out;
}

std::vector<double> parse_double_list(const std::string& text, const std::string& what) {
  std::vector<double> out;
  for (const auto& part : split(text, ',')) {
    try {
      size_t used = 0;
      const double v = std::stod(part, &used);
      if (used != part.size()) throw std::invalid_argument(part);
      out.push_back(v);
    } catch (const std::exception&) {
      throw Error(what + ": '" + text + "' is not a comma-separated list of numbers (e.g. 0.75,1,1.25)");
    }
  }
  return out;
}

std::pair<int, int> parse_size(const std::string& text) {
  auto parts = split(text, 'x');
  if (parts.size() == 1) parts.push_back(parts[0]);
  std::vector<int> hw;
  try {
    for (const auto& p : parts) {
      size_t used = 0;
      hw.push_back(std::stoi(p, &used));
      if (used != p.size()) throw std::invalid_argument(p);
    }
  } catch (const std::exception&) {
    throw Error("--size: '" + text + "' is not HEIGHTxWIDTH (e.g. 512x512)");
  }
  if (hw.size() != 2 || hw[0] <= 0 || hw[1] <= 0) throw Error("--size: '" + text + "' is not HEIGHTxWIDTH (e.g. 512x512)");
  if (hw[0] > 1 << 15 || hw[1] > 1 << 15)  // as TRAIN.CROP_SIZE: larger is a typo, not an image
    throw Error("--size: '" + text + "' is larger than 32768 pixels on a side");
  return {hw[0], hw[1]};
}

}  // namespace t4t::cli

int main(int argc, char** argv) {
  CLI::App app{"t4t: Trans4Trans in C++ - transparent-object and indoor-scene segmentation, "
               "training, evaluation and navigation assistance"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "t4t 0.1.0");
  for (auto& [name, setup] : t4t::cli::registry()) setup(app);
  // Logs, warnings and progress go to stderr: stdout carries only the output asked for (tables, JSON).
  spdlog::set_default_logger(spdlog::stderr_color_mt("t4t"));
  try {
    t4t::use_available_cpus();  // each command's --threads N overrides it
    t4t::keep_freed_memory();   // twice the training speed: no page faults on every step's activations
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const t4t::Error& e) {
    std::cerr << "t4t: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    // libtorch and OpenCV errors carry long backtraces: keep the first line
    std::string msg = e.what();
    const auto nl = msg.find('\n');
    if (nl != std::string::npos) msg = msg.substr(0, nl);
    std::cerr << "t4t: error: " << msg << "\n";
    return 1;
  }
  return t4t::cli::exit_code();
}
