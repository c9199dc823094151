// scripts/train_demo_model.sh, the demo model's recipe: its first stage on a tiny size writes a
// checkpoint that loads, a second run skips what is done, and --dry-run lists the whole chain.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <regex>
#include <set>
#include <sstream>

#include "test_util.h"

using namespace t4t;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {
std::string t4t_bin() { return (build_dir() / "t4t").string(); }
std::string script() { return (source_dir() / "scripts" / "train_demo_model.sh").string(); }

// The script's stdout alone (its progress goes to stderr).
int run_stdout(const std::string& args, std::string* out) {
  return run_command("{ bash " + script() + " --t4t " + t4t_bin() + " " + args + " 2>/dev/null; }", out);
}

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> lines;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

// The stages of the chain: 48 training runs and 9 averages; the tries (6, 14, 17, 20, 22, 23, 28,
// 53-55, 66-68) are not in it.
const std::vector<int> kStages = {1,  2,  3,  4,  5,  7,  8,  9,  10, 11, 12, 13, 15, 16, 18, 19, 21, 24, 25,
                                  26, 27, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40, 41, 42, 43, 44, 45,
                                  46, 47, 48, 49, 50, 51, 52, 56, 57, 58, 59, 60, 61, 62, 63, 64, 65, 69, 70};
const std::set<int> kAverages = {27, 32, 36, 40, 44, 51, 60, 65, 70};
}  // namespace

TEST(RecipeScript, DryRunListsEveryStageThroughTheFinalConvert) {
  TempDir dir;
  std::string out;
  ASSERT_EQ(run_stdout("--dry-run --work " + (dir.path() / "w").string(), &out), 0) << out;
  EXPECT_FALSE(fs::exists(dir.path() / "w")) << "a dry run writes nothing";
  const auto lines = lines_of(out);
  // every stage once, in order, each with its kind
  std::vector<int> stages;
  const std::regex header(R"(# stage (\d+) \((train|average)\))");
  std::smatch m;
  for (const auto& l : lines)
    if (std::regex_match(l, m, header)) {
      const int s = std::stoi(m[1]);
      stages.push_back(s);
      EXPECT_EQ(m[2] == "average", kAverages.count(s) == 1) << l;
    }
  EXPECT_EQ(stages, kStages);
  // the commands of a stage: its own config (which exists) and the --init the record names
  auto commands_of = [&](int stage) {
    std::string block;
    bool in = false;
    for (const auto& l : lines) {
      if (l.rfind("# stage ", 0) == 0) in = l.rfind("# stage " + std::to_string(stage) + " ", 0) == 0;
      else if (in) block += l + "\n";
    }
    return block;
  };
  std::set<std::string> configs_used;
  for (int s : kStages) {
    if (kAverages.count(s)) continue;
    const std::string name = s == 1 ? "pvtv2_b1_dual_sim.yaml" : "pvtv2_b1_dual_sim_stage" + std::to_string(s) + ".yaml";
    const fs::path config = source_dir() / "configs" / "sim" / name;
    EXPECT_THAT(commands_of(s), HasSubstr(" train --config " + config.string())) << "stage " << s;
    EXPECT_TRUE(fs::exists(config)) << config;
    configs_used.insert(name);
  }
  // configs/sim holds no config of the tries up to stage 65; of the later tries only 66-68, which
  // docs/robustness.md records (stage 69's config builds on stage 67's)
  const std::regex stage_file(R"(pvtv2_b1_dual_sim(_stage(\d+))?\.yaml)");
  for (const auto& e : fs::directory_iterator(source_dir() / "configs" / "sim")) {
    const std::string name = e.path().filename().string();
    if (!std::regex_match(name, m, stage_file)) continue;
    const int stage = m[2].matched ? std::stoi(m[2]) : 1;
    if (stage < 66 || stage > 68) EXPECT_EQ(configs_used.count(name), 1u) << e.path() << " is not used by the recipe";
  }
  EXPECT_THAT(commands_of(2), HasSubstr("--init " + (dir.path() / "w" / "runs" / "demo" / "final.pth").string()));
  EXPECT_THAT(commands_of(8), HasSubstr("--init " + (dir.path() / "w" / "runs" / "demo7" / "t4t_demo7.pth").string()));
  EXPECT_THAT(commands_of(29), HasSubstr("--init " + (dir.path() / "w" / "runs" / "t4t_demo27.pth").string()));
  EXPECT_THAT(commands_of(61), HasSubstr("--init " + (dir.path() / "w" / "runs" / "t4t_demo60.pth").string()));
  EXPECT_THAT(commands_of(24), HasSubstr("--drop-path 0"));
  EXPECT_THAT(commands_of(21), ::testing::Not(HasSubstr("--drop-path")));
  EXPECT_THAT(commands_of(48), HasSubstr("--prefer eyeglass,cup,shelf --candidates 10000"));
  // stage 65: stage 60 twice and the float16 endpoints of 61-64, written as float16 state dict
  const std::string s65 = commands_of(65);
  EXPECT_THAT(s65, HasSubstr(" convert --checkpoint " + (dir.path() / "w" / "runs" / "t4t_demo60.pth").string() +
                             " --average "));
  EXPECT_THAT(s65, HasSubstr((dir.path() / "w" / "runs" / "demo64" / "t4t_demo64.pth").string()));
  EXPECT_THAT(s65, HasSubstr("--weights 2,1,1,1,1"));
  EXPECT_THAT(s65, HasSubstr("--model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only"));
  // stage 69 starts from stage 65 on walk views; the shipped weights are 65 and 69 half each
  const std::string s69 = commands_of(69);
  EXPECT_THAT(s69, HasSubstr("--init " + (dir.path() / "w" / "runs" / "t4t_demo65.pth").string()));
  EXPECT_THAT(s69, HasSubstr("--seed 593 --room-views 0.35 --walk-views 0.5"));
  EXPECT_THAT(s69, HasSubstr("--seed 596 --appearance wide"));
  const std::string last = commands_of(70);
  EXPECT_THAT(last, HasSubstr(" convert --checkpoint " + (dir.path() / "w" / "runs" / "t4t_demo65.pth").string() +
                              " --average " + (dir.path() / "w" / "runs" / "demo69" / "best.pth").string() + " --out "));
  EXPECT_THAT(last, HasSubstr("--model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only"));
  EXPECT_THAT(last, HasSubstr((dir.path() / "w" / "t4t_demo.pth").string()));
  EXPECT_THAT(s65, ::testing::Not(HasSubstr((dir.path() / "w" / "t4t_demo.pth").string())));
  // bad arguments are refused with a message
  EXPECT_NE(run_command("bash " + script() + " --from 71 --dry-run", &out), 0);
  EXPECT_THAT(out, HasSubstr("--from: '71'"));
}

TEST(RecipeScript, TinyFirstStageWritesACheckpointThatLoadsAndIsNotRunTwice) {
  TempDir dir;
  const fs::path work = dir.path() / "w";
  std::string log;
  ASSERT_EQ(run_command("bash " + script() + " --t4t " + t4t_bin() + " --tiny --to 1 --work " + work.string(), &log), 0)
      << log;
  const fs::path run = work / "runs" / "demo";
  ASSERT_TRUE(fs::exists(run / "best.pth")) << log;
  EXPECT_TRUE(fs::exists(run / "final.pth"));
  EXPECT_FALSE(fs::exists(work / "runs" / "demo.tmp"));
  EXPECT_FALSE(fs::exists(work / "data" / "t10k.tmp"));
  EXPECT_TRUE(fs::exists(work / "data" / "s2d" / "area_5a"));
  for (const fs::path ck : {run / "best.pth", run / "t4t_demo1.pth"}) {
    ASSERT_EQ(run_command(t4t_bin() + " info --checkpoint " + ck.string() + " --size 64x64", &log), 0) << log;
    EXPECT_THAT(log, HasSubstr("pvtv2_b1")) << log;
  }
  // again: everything is there, nothing runs
  const auto stamp = fs::last_write_time(run / "best.pth");
  ASSERT_EQ(run_command("bash " + script() + " --t4t " + t4t_bin() + " --tiny --to 1 --work " + work.string(), &log), 0)
      << log;
  EXPECT_THAT(log, HasSubstr("done already: " + (run / "t4t_demo1.pth").string()));
  EXPECT_EQ(fs::last_write_time(run / "best.pth"), stamp);
  // a stage whose start is missing names it
  EXPECT_NE(run_command("bash " + script() + " --t4t " + t4t_bin() + " --tiny --from 3 --to 3 --work " + work.string(), &log),
            0);
  EXPECT_THAT(log, HasSubstr((work / "runs" / "demo2" / "best.pth").string()));
}
