// Power-loss safety of what `t4t train` writes (issue 38): a run killed with SIGKILL at random
// points, 20 times, mid-epoch, mid-validation or mid-write, leaves only files that load. Every
// checkpoint and snapshot goes to a temporary name, is fsync'ed, renamed and its folder fsync'ed
// (src/core/fs.cpp), so a name that exists always holds a whole file.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <thread>

#include "t4t/checkpoint/checkpoint.h"
#include "t4t/core/config.h"
#include "t4t/sim/dataset.h"
#include "test_util.h"

using namespace t4t;
namespace fs = std::filesystem;

namespace {
// Starts `t4t train` on the tiny dataset, output to `out` (its log to out.log); returns its pid.
pid_t start_training(const fs::path& data, const fs::path& out) {
  const std::string bin = (build_dir() / "t4t").string();
  std::vector<std::string> args = {bin, "train", "--dataset", "trans10k", "--data-root", data.string(),
                                   "--model", "pvt_tiny", "--size", "64x64", "--epochs", "1000", "--batch", "2",
                                   "--threads", "1", "--out", out.string()};
  const std::string log = out.string() + ".log";
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}
}  // namespace

TEST(TrainKill, EveryFileLeftBySigkillLoads) {
  TempDir dir;
  sim::DatasetOptions d;
  d.format = "trans10k";
  d.out = dir.path() / "data";
  d.train = 4;  // two iterations an epoch: a snapshot, a validation and a best.pth every epoch
  d.val = 2;
  d.test = 0;
  d.height = 64;
  d.width = 64;
  d.seed = 7;
  d.threads = 1;
  sim::write_dataset(d);

  // each kill comes at a random moment within the first epochs after the first snapshot appeared
  // (so whatever the machine's speed, it falls among epochs, validations and checkpoint writes)
  std::mt19937 rng(38);
  std::uniform_int_distribution<int> delay_ms(0, 2500);
  int runs_with_files = 0, files_checked = 0;
  for (int k = 0; k < 20; ++k) {
    const fs::path out = dir.path() / ("run" + std::to_string(k));
    const pid_t pid = start_training(d.out, out);
    ASSERT_GT(pid, 0);
    int status = 0;
    bool running = true;
    const auto t0 = std::chrono::steady_clock::now();
    while (running && !fs::exists(out / "snapshot_last.pth") && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      running = ::waitpid(pid, &status, WNOHANG) == 0;
    }
    const int ms = delay_ms(rng);
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
    const bool still_running = running && ::waitpid(pid, &status, WNOHANG) == 0;
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(still_running) << "t4t train ended by itself (see " << out << ".log)";
    if (!fs::exists(out)) continue;
    bool any = false;
    for (const auto& e : fs::directory_iterator(out)) {
      const fs::path p = e.path();
      const std::string name = p.filename().string();
      if (name.find(".tmp.") != std::string::npos) continue;  // a write the kill cut short: never renamed
      if (p.extension() == ".pth") {
        any = true;
        ++files_checked;
        EXPECT_NO_THROW(read_torch_file(p.string())) << "kill " << k << " after " << ms << " ms: " << p;
        EXPECT_NO_THROW(load_state_dict(p.string())) << "kill " << k << " after " << ms << " ms: " << p;
      } else if (name == "config.yaml") {
        ++files_checked;
        EXPECT_NO_THROW(load_config(p)) << "kill " << k << " after " << ms << " ms: " << p;
      }
    }
    runs_with_files += any;
    std::printf("kill %d: %d ms after the first snapshot; files so far: %d, all loaded\n", k, ms, files_checked);
    std::fflush(stdout);
    std::error_code ec;
    fs::remove_all(out, ec);  // a snapshot of the tiny model is 160 MB: keep one run's on disk at a time
  }
  EXPECT_EQ(runs_with_files, 20);
  std::printf("20 SIGKILLs: %d runs had checkpoints, %d files checked, all loaded\n", runs_with_files, files_checked);
}
