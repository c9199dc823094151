// End to end: a generated TUM-layout walk through the real dual-head model and the whole
// assistance pipeline, as `t4t assist` runs it; checks the event log, the view and the timing.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <fstream>

#include "t4t/sim/walk.h"
#include "test_util.h"

using namespace t4t;
namespace fs = std::filesystem;

TEST(AssistEndToEnd, TumWalkThroughTheModel) {
  TempDir dir;
  sim::WalkOptions w;
  w.out = dir.path() / "walks";
  w.walks = 1;
  w.frames = 36;  // 3.6 s at 10 fps: one obstacle cycle after another and at least one 2 s cycle
  w.fps = 10;
  w.height = 96;
  w.width = 128;
  w.seed = 11;
  sim::write_walks(w);
  fs::path walk;
  for (const auto& e : fs::directory_iterator(w.out))
    if (e.is_directory()) walk = e.path();
  ASSERT_TRUE(fs::exists(walk / "rgb.txt"));
  const fs::path events = dir.path() / "events.jsonl", view = dir.path() / "view";
  std::string out;
  const std::string cmd = (build_dir() / "t4t").string() + " assist --source tum:" + walk.string() +
                          " --model pvt_tiny --classes 12,13 --checkpoint " +
                          (reference_dir() / "pvt_tiny_dual_e64_c12_c13.pth").string() +
                          " --size 64x96 --depth-scale 1000 --events " + events.string() + " --view " + view.string() +
                          " --speech wav:" + (dir.path() / "speech").string() + " --haptic log --threads 2";
  ASSERT_EQ(run_command(cmd, &out), 0) << out;
  // the timing summary, beside the paper's numbers
  for (const char* stage : {"acquisition", "segmentation", "decision", "feedback"})
    EXPECT_NE(out.find(stage), std::string::npos) << stage << "\n" << out;
  EXPECT_NE(out.find("101.5"), std::string::npos) << out;
  // the event log: JSON lines; messages have the documented keys and source timestamps
  std::ifstream in(events);
  ASSERT_TRUE(in.good());
  std::string line;
  int messages = 0, frames = 0;
  double last_t = -1;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j.contains("frame")) ++frames;
    if (!j.contains("function")) continue;
    ++messages;
    for (const char* key : {"t", "function", "channel", "text", "detail"}) EXPECT_TRUE(j.contains(key)) << line;
    const std::string f = j["function"], c = j["channel"];
    EXPECT_TRUE(f == "obstacle" || f == "transparency" || f == "walkable" || f == "object" || f == "search" || f == "count") << line;
    EXPECT_TRUE(c == "vibration" || c == "speech" || c == "tone") << line;
    const double t = j["t"];
    EXPECT_GE(t, last_t) << "messages in time order";
    EXPECT_LE(t, 3.6 + 1e-6) << "t comes from the source's timestamps, not the wall clock";
    last_t = t;
  }
  EXPECT_EQ(frames, 36);
  EXPECT_GE(messages, 2) << "at least one message per 2 s cycle";
  // the view: one overlay image per frame
  int pngs = 0;
  for (const auto& e : fs::directory_iterator(view)) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, 36);
}

// ---------------------------------------------------------------------------------------------
// Clean stop and crash safety: SIGTERM/SIGINT finish the event log under its name, a kill -9
// leaves valid JSON lines up to the last complete one, and a run that ends on a fault exits non-zero.
#include <csignal>
#include <sys/wait.h>
#include <unistd.h>

#include "assist/replay_util.h"

namespace {

// Starts `t4t assist` on a replay played in real time; returns its pid.
pid_t start_assist(const fs::path& replay, const fs::path& events, const fs::path& speech) {
  const std::string t4t = (build_dir() / "t4t").string();
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string src = "replay:" + replay.string(), ev = events.string(), sp = "wav:" + speech.string();
    freopen("/dev/null", "w", stdout);
    execl(t4t.c_str(), t4t.c_str(), "assist", "--source", src.c_str(), "--realtime", "--events", ev.c_str(),
          "--speech", sp.c_str(), "--haptic", "log", static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

fs::path long_replay(const fs::path& dir) {
  t4t::testing::ReplayWriter w(dir);
  w.add_span([](double t) { return t4t::testing::Scene().floor_in_third(static_cast<int>(t) % 3, 40); }, 0.0, 60.0);
  return dir;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

std::vector<nlohmann::json> complete_lines(const fs::path& p, bool* all_valid) {
  std::ifstream in(p);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<nlohmann::json> out;
  *all_valid = true;
  size_t start = 0;
  for (size_t nl; (nl = text.find('\n', start)) != std::string::npos; start = nl + 1) {
    try {
      out.push_back(nlohmann::json::parse(text.substr(start, nl - start)));
    } catch (const std::exception&) {
      *all_valid = false;
    }
  }
  return out;
}

}  // namespace

TEST(AssistStop, SigtermAndSigintFinishTheEventLogUnderItsName) {
  TempDir dir;
  const fs::path replay = long_replay(dir.path() / "seq");
  for (int sig : {SIGTERM, SIGINT}) {
    const fs::path events = dir.path() / ("events_" + std::to_string(sig) + ".jsonl");
    const pid_t pid = start_assist(replay, events, dir.path() / "speech");
    ASSERT_GT(pid, 0);
    // wait until it runs (its log exists), then stop it
    for (int i = 0; i < 200 && !fs::exists(events.string() + ".partial"); ++i) usleep(50000);
    usleep(1500000);
    kill(pid, sig);
    const int status = wait_exit(pid);
    ASSERT_TRUE(WIFEXITED(status)) << "signal " << sig << " must end it cleanly, not kill it";
    EXPECT_EQ(WEXITSTATUS(status), 0);
    ASSERT_TRUE(fs::exists(events)) << "the event log under its final name";
    EXPECT_FALSE(fs::exists(events.string() + ".partial"));
    bool valid = false;
    const auto lines = complete_lines(events, &valid);
    EXPECT_TRUE(valid);
    ASSERT_FALSE(lines.empty());
    ASSERT_TRUE(lines.back().contains("summary"));
    EXPECT_TRUE(lines.back()["summary"]["stopped"].get<bool>());
    EXPECT_LT(lines.back()["summary"]["frames"].get<int>(), 600) << "stopped before the end";
  }
  // the WAVs under their final names, no temporary files left
  for (const auto& e : fs::directory_iterator(dir.path() / "speech"))
    EXPECT_EQ(e.path().extension(), ".wav") << e.path();
}

TEST(AssistStop, KillNineLeavesValidJsonLines) {
  TempDir dir;
  const fs::path replay = long_replay(dir.path() / "seq");
  const fs::path events = dir.path() / "events.jsonl";
  const pid_t pid = start_assist(replay, events, dir.path() / "speech");
  for (int i = 0; i < 200 && !fs::exists(events.string() + ".partial"); ++i) usleep(50000);
  usleep(2000000);
  kill(pid, SIGKILL);
  wait_exit(pid);
  bool valid = false;
  const auto lines = complete_lines(events.string() + ".partial", &valid);
  EXPECT_TRUE(valid) << "every complete line is JSON";
  EXPECT_GT(lines.size(), 5u);
  EXPECT_TRUE(lines.front().contains("session"));
}

TEST(AssistStop, RunEndingOnAFaultExitsNonZero) {
  TempDir dir;
  t4t::testing::ReplayWriter w(dir.path() / "seq");
  w.add_span([](double) { return t4t::testing::Scene().floor_everywhere(30); }, 0.0, 4.0);
  const std::string t4t = (build_dir() / "t4t").string();
  std::string out;
  const std::string base = t4t + " assist --source replay:" + (dir.path() / "seq").string() + " --speech off";
  EXPECT_EQ(run_command(base + " --faults stall:1-2", &out), 0) << out;
  EXPECT_EQ(run_command(base + " --faults gone:3-9 2>&1", &out), 3) << out;
  EXPECT_NE(out.find("ended on a fault: camera_lost"), std::string::npos) << out;
  EXPECT_NE(run_command(base + " --faults melt:1-2 2>&1", &out), 0);
  EXPECT_NE(out.find("unknown fault kind 'melt'"), std::string::npos) << out;
}

TEST(AssistStop, SimBenchFaultsAreSaidWithinOneSecond) {
  const std::string t4t = (build_dir() / "t4t").string();
  std::string out;
  ASSERT_EQ(run_command(t4t + " sim-bench --ground-truth --walks 2 --frames 120 --size 60x80 --json "
                              "--faults stall:1-2.5,nodepth:4-6,gone:7-9,black:10-11",
                        &out),
            0)
      << out;
  const auto j = nlohmann::json::parse(out.substr(out.find('{')));
  ASSERT_TRUE(j["faults"].is_object()) << j.dump();
  EXPECT_EQ(j["faults"]["injected"].get<int>(), 8);
  EXPECT_EQ(j["faults"]["said_within_1s"].get<int>(), 8);
  EXPECT_EQ(j["faults"]["said_late"].get<int>(), 0);
  EXPECT_LE(j["faults"]["max_delay_s"].get<double>(), 1.0);
}

// ---------------------------------------------------------------------------------------------
// Live control through the real binary: command lines on standard input, and single keys on a
// terminal (a pseudo-terminal, as under tmux or ssh).
#include <pty.h>
#include <cstring>
#include <thread>

namespace {
std::vector<nlohmann::json> command_lines(const fs::path& events) {
  std::vector<nlohmann::json> out;
  std::ifstream in(events);
  std::string line;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j.contains("command")) out.push_back(j);
  }
  return out;
}
}  // namespace

TEST(AssistControl, CommandLinesOnStandardInput) {
  TempDir dir;
  t4t::testing::ReplayWriter w(dir.path() / "seq");
  w.add_span([](double) { return t4t::testing::Scene().floor_everywhere(30); }, 0.0, 3.0);
  const fs::path events = dir.path() / "e.jsonl";
  std::string out;
  const std::string cmd = "printf 'mute\\n# a comment\\nsearch chair\\nsearch chiar\\n' | " +
                          (build_dir() / "t4t").string() + " assist --source replay:" + (dir.path() / "seq").string() +
                          " --realtime --control stdin --speech off --events " + events.string();
  ASSERT_EQ(run_command(cmd, &out), 0) << out;
  const auto lines = command_lines(events);
  ASSERT_EQ(lines.size(), 3u) << out;
  EXPECT_EQ(lines[0]["command"], "mute");
  EXPECT_EQ(lines[0]["source"], "stdin");
  EXPECT_EQ(lines[1]["command"], "search chair");
  EXPECT_TRUE(lines[2].contains("refused"));
  EXPECT_LT(lines[0]["t"].get<double>(), 1.0) << "applied within a frame of its arrival";
}

TEST(AssistControl, SingleKeysOnATerminal) {
  TempDir dir;
  t4t::testing::ReplayWriter w(dir.path() / "seq");
  w.add_span([](double) { return t4t::testing::Scene().floor_everywhere(30); }, 0.0, 4.0);
  const fs::path events = dir.path() / "e.jsonl";
  const std::string t4t = (build_dir() / "t4t").string(), src = "replay:" + (dir.path() / "seq").string(),
                    ev = events.string();
  int master = -1;
  const pid_t pid = forkpty(&master, nullptr, nullptr, nullptr);
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(t4t.c_str(), t4t.c_str(), "assist", "--source", src.c_str(), "--realtime", "--control", "stdin",
          "--speech", "off", "--events", ev.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // read what it prints (so it never blocks on a full terminal) while typing keys
  std::thread reader([master] {
    char buf[512];
    while (::read(master, buf, sizeof buf) > 0) {
    }
  });
  usleep(1200000);
  for (const char* keys : {"m", "1", "i", ":search chair\r", "z"}) {
    ASSERT_GT(::write(master, keys, std::strlen(keys)), 0);
    usleep(300000);
  }
  const int status = wait_exit(pid);
  ::close(master);
  reader.join();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  const auto lines = command_lines(events);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0]["command"], "mute");
  EXPECT_EQ(lines[0]["as"], "toggle mute");
  EXPECT_EQ(lines[0]["source"], "tty");
  EXPECT_EQ(lines[1]["command"], "off obstacle");
  EXPECT_EQ(lines[2]["command"], "status");
  EXPECT_EQ(lines[3]["command"], "search chair");
  // a key without a command is answered, not ignored
  std::ifstream in(events);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(all.find("key z has no command"), std::string::npos);
}
