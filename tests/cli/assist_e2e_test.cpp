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
