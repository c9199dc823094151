// The decision engine driven through generated replay sequences: every branch and threshold edge
// of Algorithm 1, separate cycles, switches, mute, search and count.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "replay_util.h"
#include "t4t/assist/decision.h"
#include "t4t/core/error.h"

namespace t4t {
namespace {

using testing::ReplayWriter;
using testing::Scene;
using testing::cycle_settings;
using testing::of_function;
using testing::run_replay;
using ::testing::HasSubstr;

// ---------------------------------------------------------------- obstacle
TEST(AssistObstacle, BelowOneMetreVibratesEveryObstacleCycle) {
  TempDir dir;
  ReplayWriter w(dir.path());
  w.add_many(Scene().depth_all(999), 20);  // t = 0.0 .. 1.9
  const auto s = run_replay(dir.path(), cycle_settings());
  ASSERT_EQ(s.messages.size(), 2u) << testing::texts(s);  // obstacle cycles [0,1) and [1,1.9]
  for (const auto& m : s.messages) {
    EXPECT_EQ(m.function, AssistFunction::obstacle);
    EXPECT_EQ(m.channel, FeedbackChannel::vibration);
    ASSERT_TRUE(m.distance_m.has_value());
    EXPECT_NEAR(*m.distance_m, 0.999, 1e-6);
  }
  EXPECT_NEAR(s.messages[0].t, 1.0, 1e-9);  // decided at the frame that closes the 1 s cycle
  EXPECT_NEAR(s.messages[1].t, 1.9, 1e-9);  // the end of the stream closes the last one
  EXPECT_EQ(s.messages[0].text, "obstacle, 1 metre");
  // the 2 s cycles of the other functions belong to the obstacle: nothing else was said
  EXPECT_EQ(s.messages_per_function.count("object"), 0u);
}

TEST(AssistObstacle, ExactlyAndAboveOneMetreDoNotWarn) {
  for (int mm : {1000, 1001}) {
    TempDir dir;
    ReplayWriter w(dir.path());
    w.add_many(Scene().depth_all(mm), 20);
    const auto s = run_replay(dir.path(), cycle_settings());
    EXPECT_TRUE(of_function(s, AssistFunction::obstacle).empty()) << mm << " mm: " << testing::texts(s);
    // priority 4 instead: the wall ahead, with its distance
    ASSERT_EQ(s.messages.size(), 1u) << testing::texts(s);
    EXPECT_EQ(s.messages[0].function, AssistFunction::object);
    EXPECT_EQ(s.messages[0].text, mm == 1000 ? "wall, ahead, 1 metre" : "wall, ahead, 1 metre");
  }
}

TEST(AssistObstacle, InvalidDepthEverywhereIsNoMeasurementNotClose) {
  TempDir dir;
  ReplayWriter w(dir.path());
  Scene glass = Scene().depth_all(0);
  glass.trans(cv::Rect(0, 0, 90, 36), kTransGlassDoor);  // 60% glass door; glass gives no depth
  w.add_many(glass, 20);
  const auto s = run_replay(dir.path(), cycle_settings());
  EXPECT_TRUE(of_function(s, AssistFunction::obstacle).empty()) << testing::texts(s);
  ASSERT_EQ(s.messages.size(), 1u) << testing::texts(s);
  EXPECT_EQ(s.messages[0].text, "glass door");
  EXPECT_EQ(s.messages[0].channel, FeedbackChannel::speech);
}

TEST(AssistObstacle, NoDepthAtAllObjectHasNoDistance) {
  TempDir dir;
  ReplayWriter w(dir.path());
  w.add_many(Scene().depth_all(0), 20);
  const auto s = run_replay(dir.path(), cycle_settings());
  ASSERT_EQ(s.messages.size(), 1u) << testing::texts(s);
  EXPECT_EQ(s.messages[0].text, "wall, ahead");
  EXPECT_FALSE(s.messages[0].distance_m.has_value());
}

TEST(AssistObstacle, ExcludingPathIgnoresTheFloorAhead) {
  TempDir dir;
  ReplayWriter w(dir.path());
  Scene sc;
  sc.floor_everywhere(50).depth(cv::Rect(0, 10, 90, 50), 500);  // close floor, far wall above: mean 0.92 m
  w.add_many(sc, 20);
  auto with_floor = run_replay(dir.path(), cycle_settings());
  EXPECT_FALSE(of_function(with_floor, AssistFunction::obstacle).empty());  // paper: all valid depth
  AssistSettings st = cycle_settings();
  st.obstacle_exclude_path = true;
  auto without = run_replay(dir.path(), st);
  EXPECT_TRUE(of_function(without, AssistFunction::obstacle).empty()) << testing::texts(without);
  ASSERT_FALSE(without.messages.empty());
  EXPECT_EQ(without.messages[0].text, "forward");
}

TEST(AssistObstacle, EarlyWarningIsNotLateByAggregation) {
  TempDir dir;
  ReplayWriter w(dir.path());
  w.add_span([](double t) { return Scene().depth_all(t < 0.45 ? 3000 : 500); }, 0, 2.0);
  AssistSettings early = cycle_settings();
  early.obstacle_early_frames = 3;
  const auto e = run_replay(dir.path(), early);
  const auto ew = of_function(e, AssistFunction::obstacle);
  ASSERT_GE(ew.size(), 2u) << testing::texts(e);
  EXPECT_NEAR(ew[0].t, 0.7, 1e-6);  // 3rd close frame (0.5, 0.6, 0.7)
  EXPECT_TRUE(ew[0].early);
  EXPECT_NEAR(ew[1].t, 1.7, 1e-6);  // then the regular 1 s cycle, restarted at 0.7

  // The paper's rule only: the first cycle averages 1.75 m, the warning waits for the second.
  const auto late = of_function(run_replay(dir.path(), cycle_settings()), AssistFunction::obstacle);
  ASSERT_FALSE(late.empty());
  EXPECT_GT(late[0].t, 1.5);
}

// ---------------------------------------------------------------- transparency
Scene glass_door_scene(int door_cols, int door_rows) {
  Scene s(100, 100);
  s.floor_everywhere(50);  // R = 0.5 in every third
  s.trans(cv::Rect(17, 0, door_cols, door_rows), kTransGlassDoor);
  return s;
}

TEST(AssistTransparency, GlassDoorAt51PercentIsSpoken) {
  TempDir dir;
  ReplayWriter w(dir.path());
  w.add_many(glass_door_scene(51, 100), 20);  // 5100 / 10000
  const auto s = run_replay(dir.path(), cycle_settings());
  ASSERT_EQ(s.messages.size(), 1u) << testing::texts(s);
  EXPECT_EQ(s.messages[0].function, AssistFunction::transparency);
  EXPECT_EQ(s.messages[0].text, "glass door");
  EXPECT_NEAR(s.messages[0].detail["ratio"].get<double>(), 0.51, 1e-9);
}

TEST(AssistTransparency, EarlyWarningNamesTheGlassBeforeTheCycleEnds) {
  // The door fills 30% of the view until 0.75 s, then 80%: the 2 s cycle's average (0.3 * 8 + 0.8 * 12)
  // / 20 = 0.6 first speaks at 2.0 s; the early warning speaks at the 3rd frame above 50% (1.0 s).
  TempDir dir;
  ReplayWriter w(dir.path());
  w.add_span([](double t) { return glass_door_scene(t < 0.75 ? 30 : 80, 100); }, 0, 3.9);
  AssistSettings early = cycle_settings();
  early.transparency_early_frames = 3;
  const auto e = run_replay(dir.path(), early);
  const auto glass = of_function(e, AssistFunction::transparency);
  ASSERT_GE(glass.size(), 2u) << testing::texts(e);
  EXPECT_NEAR(glass[0].t, 1.0, 1e-6);  // frames 0.8, 0.9, 1.0
  EXPECT_EQ(glass[0].text, "glass door");
  EXPECT_TRUE(glass[0].early);
  EXPECT_EQ(glass[0].detail["frames"].get<int>(), 3);
  EXPECT_NEAR(glass[0].detail["ratio"].get<double>(), 0.8, 1e-9);
  EXPECT_NEAR(glass[1].t, 3.0, 1e-6);  // then the regular cycle, restarted at 1.0
  EXPECT_FALSE(glass[1].early);
  // nothing else speaks at the frame of the early warning
  for (const auto& m : e.messages)
    if (std::abs(m.t - 1.0) < 1e-6) EXPECT_EQ(m.function, AssistFunction::transparency) << m.text;

  const auto late = of_function(run_replay(dir.path(), cycle_settings()), AssistFunction::transparency);
  ASSERT_FALSE(late.empty());
  EXPECT_NEAR(late[0].t, 2.0, 1e-6);
}

TEST(AssistTransparency, EarlyWarningWaitsForACloseObstacle) {
  // glass and a close obstacle at once: the vibration owns the frame; the glass follows a frame later
  TempDir dir;
  ReplayWriter w(dir.path());
  w.add_span([](double) { return glass_door_scene(80, 100).depth_all(500); }, 0, 0.9);
  AssistSettings st = cycle_settings();
  st.obstacle_early_frames = 3;
  st.transparency_early_frames = 3;
  const auto e = run_replay(dir.path(), st);
  ASSERT_GE(e.messages.size(), 2u) << testing::texts(e);
  EXPECT_EQ(e.messages[0].function, AssistFunction::obstacle);
  EXPECT_NEAR(e.messages[0].t, 0.2, 1e-6);
  EXPECT_EQ(e.messages[1].function, AssistFunction::transparency);
  EXPECT_NEAR(e.messages[1].t, 0.3, 1e-6);
}

TEST(AssistTransparency, EarlyWarningNeedsConsecutiveFrames) {
  // 80% glass every other frame: never 3 in a row, so only the cycle's average (0.55) speaks, at 2 s
  TempDir dir;
  ReplayWriter w(dir.path());
  w.add_span([](double t) { return glass_door_scene(std::lround(t * 10) % 2 ? 30 : 80, 100); }, 0, 2.5);
  AssistSettings early = cycle_settings();
  early.transparency_early_frames = 3;
  const auto glass = of_function(run_replay(dir.path(), early), AssistFunction::transparency);
  ASSERT_FALSE(glass.empty());
  EXPECT_NEAR(glass[0].t, 2.0, 1e-6);
  for (const auto& m : glass) EXPECT_FALSE(m.early) << m.t;
}

// A replay with the early glass warning (3 frames) at `share` of the view, and the cycles as the paper's
AssistSummary run_early_glass(const std::filesystem::path& dir, double share) {
  AssistSettings early = cycle_settings();
  early.transparency_early_frames = 3;
  early.transparency_early_ratio = share;
  return run_replay(dir, early);
}

// Exactly one glass message: the early warning at the third frame, naming `name`, `ratio` of the view glass
void expect_one_early_glass(const AssistSummary& e, const std::string& name, double ratio) {
  const auto glass = of_function(e, AssistFunction::transparency);
  ASSERT_EQ(glass.size(), 1u) << testing::texts(e);
  EXPECT_NEAR(glass[0].t, 0.2, 1e-6);
  EXPECT_EQ(glass[0].text, name);
  EXPECT_TRUE(glass[0].early);
  EXPECT_NEAR(glass[0].detail["ratio"].get<double>(), ratio, 1e-9);
}

TEST(AssistTransparency, EarlyWarningCountsAllGlassTogether) {
  // A pane split between door (35%) and wall (25%), as a model does close up: no class alone is above
  // 50%, so the cycle's rule (the paper's, per class) stays silent, but 60% of the view is glass and
  // the early warning names the larger part. At exactly its share together nothing fires (strict).
  for (int wall_cols : {25, 15}) {
    TempDir dir;
    ReplayWriter w(dir.path());
    Scene s(100, 100);
    s.floor_everywhere(50);
    s.trans(cv::Rect(0, 0, 35, 100), kTransGlassDoor).trans(cv::Rect(35, 0, wall_cols, 100), kTransGlassWall);
    w.add_many(s, 20);
    const auto e = run_early_glass(dir.path(), 0.5);
    if (wall_cols == 15) {
      EXPECT_TRUE(of_function(e, AssistFunction::transparency).empty()) << testing::texts(e);
      continue;
    }
    expect_one_early_glass(e, "glass door", 0.6);
    EXPECT_NEAR(of_function(e, AssistFunction::transparency)[0].detail["ratios"]["glass wall"].get<double>(), 0.25, 1e-9);
    // without the early warning the paper's per-class rule never names it
    EXPECT_TRUE(of_function(run_replay(dir.path(), cycle_settings()), AssistFunction::transparency).empty());
  }
}

TEST(AssistTransparency, EarlyWarningHasAShareOfItsOwn) {
  // 45% of the view glass door: under theta_trans, so the cycle's rule never names it; the early
  // warning names it after 3 frames when its own share is 0.4, and stays silent at 0.5
  TempDir dir;
  ReplayWriter w(dir.path());
  w.add_many(glass_door_scene(45, 100), 20);
  for (double share : {0.4, 0.5}) {
    const auto e = run_early_glass(dir.path(), share);
    if (share == 0.5) {
      EXPECT_TRUE(of_function(e, AssistFunction::transparency).empty()) << testing::texts(e);
      continue;
    }
    expect_one_early_glass(e, "glass door", 0.45);
    EXPECT_NEAR(of_function(e, AssistFunction::transparency)[0].detail["threshold"].get<double>(), 0.4, 1e-12);
  }
}

TEST(AssistTransparency, GlassDoorAt49And50PercentNeverGivesForward) {
  for (auto [cols, rows] : {std::pair{50, 98} /* 49% */, std::pair{50, 100} /* exactly 50%: strict > */}) {
    TempDir dir;
    ReplayWriter w(dir.path());
    w.add_many(glass_door_scene(cols, rows), 20);
    const auto s = run_replay(dir.path(), cycle_settings());
    ASSERT_EQ(s.messages.size(), 1u) << testing::texts(s);
    const Message& m = s.messages[0];
    EXPECT_EQ(m.function, AssistFunction::walkable) << m.text;
    // forward and left are behind the door; right is open: the safe instruction
    EXPECT_EQ(m.text, "right");
    EXPECT_THAT(m.detail["blocked"].dump(), HasSubstr("forward"));
    EXPECT_THAT(m.detail["blocked"].dump(), HasSubstr("left"));
  }
}

TEST(AssistTransparency, AllDirectionsBehindGlassSaysTheGlass) {
  TempDir dir;
  ReplayWriter w(dir.path());
  Scene s(90, 100);
  s.floor_everywhere(50).trans(cv::Rect(0, 0, 90, 45), kTransGlassWall);  // 45%: under theta_trans
  w.add_many(s, 20);
  const auto r = run_replay(dir.path(), cycle_settings());
  ASSERT_EQ(r.messages.size(), 1u) << testing::texts(r);
  EXPECT_EQ(r.messages[0].function, AssistFunction::walkable);
  EXPECT_EQ(r.messages[0].text, "glass wall, ahead");
  EXPECT_EQ(r.messages[0].blocked_by, "glass wall");
  EXPECT_EQ(r.messages[0].third, kForward);  // where the glass is
}

TEST(AssistTransparency, WindowIsSpokenAsGlassWindow) {
  TempDir dir;
  ReplayWriter w(dir.path());
  w.add_many(Scene().trans(cv::Rect(0, 0, 90, 40), kTransWindow), 20);
  const auto s = run_replay(dir.path(), cycle_settings());
  ASSERT_EQ(s.messages.size(), 1u);
  EXPECT_EQ(s.messages[0].text, "glass window");
}

// ---------------------------------------------------------------- walkable
TEST(AssistWalkable, EachThirdCanWin) {
  for (int third : {kLeft, kForward, kRight}) {
    TempDir dir;
    ReplayWriter w(dir.path());
    w.add_many(Scene().floor_in_third(third, 60), 20);
    const auto s = run_replay(dir.path(), cycle_settings());
    ASSERT_EQ(s.messages.size(), 1u) << testing::texts(s);
    EXPECT_EQ(s.messages[0].function, AssistFunction::walkable);
    EXPECT_EQ(s.messages[0].text, third_name(third));
  }
}

TEST(AssistWalkable, TiesGoForwardThenLeft) {
  struct Case {
    std::vector<int> thirds;
    std::string expected;
  };
  for (const Case& c : {Case{{kLeft, kRight}, "left"}, Case{{kLeft, kForward, kRight}, "forward"},
                        Case{{kForward, kRight}, "forward"}}) {
    TempDir dir;
    ReplayWriter w(dir.path());
    Scene s;
    for (int t : c.thirds) s.floor_in_third(t, 40);
    w.add_many(s, 20);
    const auto r = run_replay(dir.path(), cycle_settings());
    ASSERT_EQ(r.messages.size(), 1u);
    EXPECT_EQ(r.messages[0].text, c.expected);
  }
}

TEST(AssistWalkable, ThresholdIsStrict) {
  // R = 0.4 exactly (one frame: no averaging error): not walkable -> the nearest object
  {
    TempDir dir;
    ReplayWriter w(dir.path());
    w.add(Scene(90, 100).floor_everywhere(40), 0.0);
    const auto s = run_replay(dir.path(), cycle_settings());
    ASSERT_EQ(s.messages.size(), 1u);
    EXPECT_EQ(s.messages[0].function, AssistFunction::object) << s.messages[0].text;
  }
  for (auto [rows, walkable] : {std::pair{41, true}, std::pair{39, false}}) {
    TempDir dir;
    ReplayWriter w(dir.path());
    w.add_many(Scene(90, 100).floor_in_third(kRight, rows), 20);
    const auto s = run_replay(dir.path(), cycle_settings());
    ASSERT_EQ(s.messages.size(), 1u);
    EXPECT_EQ(s.messages[0].function, walkable ? AssistFunction::walkable : AssistFunction::object) << rows;
    if (walkable) EXPECT_EQ(s.messages[0].text, "right");
  }
}

// ---------------------------------------------------------------- objects
TEST(AssistObject, NothingWalkableAnnouncesTheNearestObjectWithDirectionAndDistance) {
  TempDir dir;
  ReplayWriter w(dir.path());
  Scene s;  // walls at 3 m, no floor
  s.general(cv::Rect(5, 10, 15, 20), general_key(4) - kTransClasses).depth(cv::Rect(5, 10, 15, 20), 1500);   // chair
  s.general(cv::Rect(65, 10, 15, 20), general_key(10) - kTransClasses).depth(cv::Rect(65, 10, 15, 20), 2500);  // table
  w.add_many(s, 20);
  const auto r = run_replay(dir.path(), cycle_settings());
  ASSERT_EQ(r.messages.size(), 1u) << testing::texts(r);
  const Message& m = r.messages[0];
  EXPECT_EQ(m.function, AssistFunction::object);
  EXPECT_EQ(m.text, "chair, left, 1.5 metres");
  EXPECT_EQ(m.third, kLeft);
  EXPECT_EQ(m.class_name, "chair");
  ASSERT_TRUE(m.distance_m.has_value());
  EXPECT_NEAR(*m.distance_m, 1.5, 1e-6);
}

TEST(AssistObject, TransparentThingsCountAndUnknownDistanceLoses) {
  TempDir dir;
  ReplayWriter w(dir.path());
  Scene s;
  s.general(cv::Rect(5, 10, 15, 20), 4).depth(cv::Rect(5, 10, 15, 20), 0);  // chair without depth
  s.general(cv::Rect(65, 10, 15, 20), 10).depth(cv::Rect(65, 10, 15, 20), 2500);
  s.trans(cv::Rect(40, 20, 8, 8), 7).depth(cv::Rect(40, 20, 8, 8), 1200);  // a cup ahead
  w.add_many(s, 20);
  const auto r = run_replay(dir.path(), cycle_settings());
  ASSERT_EQ(r.messages.size(), 1u);
  EXPECT_EQ(r.messages[0].text, "cup, ahead, 1.2 metres");
}

TEST(AssistObject, IgnoreAndNoObjectAtAll) {
  TempDir dir;
  ReplayWriter w(dir.path());
  w.add_many(Scene(), 20);  // only walls
  AssistSettings st = cycle_settings();
  st.object_ignore = {"wall"};
  EXPECT_TRUE(run_replay(dir.path(), st).messages.empty());  // nothing to say: silence
}

TEST(AssistObject, DistanceFormatting) {
  EXPECT_EQ(format_distance(1.5), "1.5 metres");
  EXPECT_EQ(format_distance(1.0), "1 metre");
  EXPECT_EQ(format_distance(0.96), "1 metre");
  EXPECT_EQ(format_distance(2.04), "2 metres");
  EXPECT_EQ(format_distance(0.83), "0.8 metres");
}

// ---------------------------------------------------------------- switches, mute, cycles
TEST(AssistSwitches, FunctionsOffFallThrough) {
  TempDir dir;
  ReplayWriter w(dir.path());
  Scene s;
  s.depth_all(500).floor_everywhere(40).trans(cv::Rect(0, 0, 90, 36), kTransGlassDoor);
  w.add_many(s, 20);
  AssistSettings st = cycle_settings();
  auto first = [&](const AssistSettings& x) {
    auto r = run_replay(dir.path(), x);
    return r.messages.empty() ? std::string("(silence)") : r.messages[0].text;
  };
  EXPECT_EQ(first(st), "obstacle, 0.5 metres");
  st.obstacle_on = false;
  EXPECT_EQ(first(st), "glass door");
  st.transparency_on = false;
  // floor R = 0.67 everywhere, but 60% of each third is glass door: the glass is said, not forward
  EXPECT_EQ(first(st), "glass door, ahead");
  st.walkable_on = false;
  EXPECT_EQ(first(st), "wall, ahead, 0.5 metres");
  st.object_on = false;
  EXPECT_EQ(first(st), "(silence)");
}

TEST(AssistSwitches, CommandSwitchesAFunctionOffMidStream) {
  TempDir dir;
  ReplayWriter w(dir.path());
  w.add_many(Scene().depth_all(500), 40);  // 0 .. 3.9 s
  const auto s = run_replay(dir.path(), cycle_settings(), {{2.0, "off obstacle"}});
  const auto ob = of_function(s, AssistFunction::obstacle);
  ASSERT_EQ(ob.size(), 1u) << testing::texts(s);  // t = 1.0 only; at 2.0 it was already off
  EXPECT_NEAR(ob[0].t, 1.0, 1e-9);
  EXPECT_FALSE(of_function(s, AssistFunction::object).empty());
}

TEST(AssistSwitches, MuteSilencesEverythingAndUnmuteResumes) {
  TempDir dir;
  ReplayWriter w(dir.path());
  w.add_many(Scene().depth_all(500), 40);
  AssistSettings st = cycle_settings();
  st.mute = true;
  const auto muted = run_replay(dir.path(), st);
  EXPECT_TRUE(muted.messages.empty());
  EXPECT_EQ(muted.muted, 4);  // four obstacle cycles decided, none said
  const auto resumed = run_replay(dir.path(), cycle_settings(), {{0, "mute"}, {2.5, "unmute"}});
  ASSERT_FALSE(resumed.messages.empty());
  for (const auto& m : resumed.messages) EXPECT_GE(m.t, 2.5);
}

TEST(AssistCycles, ObstacleCycleIsSeparateFromTheOthers) {
  TempDir dir;
  ReplayWriter w(dir.path());
  w.add_span(
      [](double t) {
        Scene s;
        s.depth_all(t < 0.95 ? 800 : 3000).trans(cv::Rect(0, 0, 90, 36), kTransGlassDoor);
        return s;
      },
      0, 4.0);
  const auto s = run_replay(dir.path(), cycle_settings());  // obstacle 1 s, others 2 s
  ASSERT_EQ(s.messages.size(), 3u) << testing::texts(s);
  EXPECT_EQ(s.messages[0].function, AssistFunction::obstacle);
  EXPECT_NEAR(s.messages[0].t, 1.0, 1e-9);
  EXPECT_EQ(s.messages[1].text, "glass door");
  EXPECT_NEAR(s.messages[1].t, 2.0, 1e-9);
  EXPECT_EQ(s.messages[2].text, "glass door");

  // The paper's single 2 s cycle averages the close second away: no warning at all.
  AssistSettings paper = cycle_settings();
  paper.cycle_obstacle_s = 2.0;
  const auto p = run_replay(dir.path(), paper);
  EXPECT_TRUE(of_function(p, AssistFunction::obstacle).empty()) << testing::texts(p);
}

TEST(AssistCycles, OneMessagePerCycleWithEqualCycles) {
  TempDir dir;
  ReplayWriter w(dir.path());
  Scene s;
  s.floor_everywhere(40).general(cv::Rect(5, 5, 10, 10), 4);
  w.add_many(s, 60);  // 6 s
  AssistSettings st = cycle_settings();
  st.cycle_obstacle_s = 2.0;
  const auto r = run_replay(dir.path(), st);
  ASSERT_EQ(r.messages.size(), 3u) << testing::texts(r);  // [0,2) [2,4) [4,5.9]
  for (const auto& m : r.messages) EXPECT_EQ(m.text, "forward");
}

// ---------------------------------------------------------------- search and count
Scene search_scene() {
  Scene s;
  s.floor_everywhere(30);
  s.trans(cv::Rect(70, 5, 10, 10), 7).depth(cv::Rect(70, 5, 10, 10), 800);  // a cup, right, 0.8 m
  return s;
}

TEST(AssistSearch, AnnouncesOnlyTheNamedClass) {
  TempDir dir;
  ReplayWriter w(dir.path());
  w.add_many(search_scene(), 20);
  {
    const auto r = run_replay(dir.path(), cycle_settings());
    ASSERT_EQ(r.messages.size(), 1u);
    EXPECT_EQ(r.messages[0].text, "forward");
  }
  {
    AssistSettings st = cycle_settings();
    st.search_target = "cup";
    const auto r = run_replay(dir.path(), st);
    ASSERT_EQ(r.messages.size(), 1u) << testing::texts(r);
    EXPECT_EQ(r.messages[0].function, AssistFunction::search);
    EXPECT_EQ(r.messages[0].text, "cup, right, 0.8 metres");
  }
  {
    // a class that is not there: the walker keeps the walking directions, no other object is named
    const auto r = run_replay(dir.path(), cycle_settings(), {{0, "search chair"}});
    ASSERT_EQ(r.messages.size(), 1u);
    EXPECT_EQ(r.messages[0].text, "forward");
    EXPECT_TRUE(of_function(r, AssistFunction::object).empty());
  }
  DecisionEngine e(AssistSettings{});
  EXPECT_THROW(e.set_search("unicorn"), Error);
}

Scene chairs_scene() {
  Scene s;
  for (int x : {5, 40, 70}) s.general(cv::Rect(x, 5, 8, 8), 4);
  s.general(cv::Rect(20, 40, 20, 10), 10);
  return s;
}

TEST(AssistCount, AnswersOnceAtTheNextObjectCycle) {
  TempDir dir;
  ReplayWriter w(dir.path());
  w.add_many(chairs_scene(), 40);
  const auto r = run_replay(dir.path(), cycle_settings(), {{0, "count chair"}});
  ASSERT_EQ(r.messages.size(), 2u) << testing::texts(r);
  EXPECT_EQ(r.messages[0].function, AssistFunction::count);
  EXPECT_EQ(r.messages[0].text, "3 chairs");
  EXPECT_NEAR(r.messages[0].t, 2.0, 1e-9);
  ASSERT_EQ(r.messages[0].counts.size(), 1u);
  EXPECT_EQ(r.messages[0].counts[0], (std::pair<std::string, int>("chair", 3)));
  EXPECT_EQ(r.messages[1].function, AssistFunction::object);  // the next cycle: normal again
}

TEST(AssistCount, AllObjectsAndAbsentClass) {
  TempDir dir;
  ReplayWriter w(dir.path());
  w.add_many(chairs_scene(), 20);
  const auto all = run_replay(dir.path(), cycle_settings(), {{0, "count"}});
  ASSERT_FALSE(all.messages.empty());
  EXPECT_THAT(all.messages[0].text, HasSubstr("3 chairs"));
  EXPECT_THAT(all.messages[0].text, HasSubstr("1 table"));
  const auto none = run_replay(dir.path(), cycle_settings(), {{0, "count cup"}});
  ASSERT_FALSE(none.messages.empty());
  EXPECT_EQ(none.messages[0].text, "no cups");
}

TEST(AssistCount, SafetyComesBeforeTheAnswer) {
  TempDir dir;
  ReplayWriter w(dir.path());
  w.add_span([](double t) { return t < 2.0 ? chairs_scene().trans(cv::Rect(0, 0, 90, 40), kTransGlassWall) : chairs_scene(); },
             0, 4.0);
  const auto r = run_replay(dir.path(), cycle_settings(), {{0, "count chair"}});
  ASSERT_EQ(r.messages.size(), 2u) << testing::texts(r);
  EXPECT_EQ(r.messages[0].text, "glass wall");
  EXPECT_EQ(r.messages[1].text, "3 chairs");  // the request waited one cycle
}

TEST(AssistCommands, BadCommandsAreErrors) {
  DecisionEngine e(AssistSettings{});
  EXPECT_THROW(apply_user_command(e, "dance"), Error);
  EXPECT_THROW(apply_user_command(e, "off teleport"), Error);
  EXPECT_THROW(apply_user_command(e, "count unicorns"), Error);
  EXPECT_NO_THROW(apply_user_command(e, "search off"));
}

}  // namespace
}  // namespace t4t
