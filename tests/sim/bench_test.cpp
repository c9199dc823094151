// sim-bench: ground-truth messages of walks, the scoring against hand-made message lists, and the
// closed loop in its ground-truth (sanity) mode.
#include <gtest/gtest.h>

#include <sstream>

#include <nlohmann/json.hpp>

#include "t4t/core/error.h"
#include "t4t/core/fs.h"
#include "t4t/sim/bench.h"
#include "t4t/sim/seeds.h"
#include "t4t/sim/walk.h"
#include "test_util.h"

namespace t4t::sim {
namespace {

int third_of(const std::string& w) { return w == "left" ? kLeft : w == "right" ? kRight : kForward; }

// A decision from the words it is spoken as ("chair, left, 1.5 metres", "glass door", "forward",
// "glass door, ahead" (walkable, blocked), "obstacle, 0.9 metres"): the hand-made lists read well.
Message msg(double t, AssistFunction f, const std::string& text, double cycle_start = -1, double cycle_end = -1) {
  Message m;
  m.t = t;
  m.function = f;
  m.channel = f == AssistFunction::obstacle ? FeedbackChannel::vibration : FeedbackChannel::speech;
  m.text = text;
  m.detail = nlohmann::json::object();
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string p; std::getline(in, p, ',');) parts.push_back(p.substr(p.find_first_not_of(' ')));
  auto metres = [](const std::string& p) { return std::stod(p.substr(0, p.find(' '))); };
  switch (f) {
    case AssistFunction::obstacle: m.distance_m = parts.size() > 1 ? metres(parts[1]) : 0.9; break;
    case AssistFunction::transparency: m.class_name = parts.at(0); break;
    case AssistFunction::walkable:
      if (parts.size() == 1) m.third = third_of(parts[0]);
      else m.blocked_by = parts[0], m.third = third_of(parts[1]);
      break;
    case AssistFunction::count: break;
    default:
      m.class_name = parts.at(0);
      if (parts.size() > 1) m.third = third_of(parts[1]);
      if (parts.size() > 2) m.distance_m = metres(parts[2]);
  }
  if (cycle_start >= 0) m.cycle = {cycle_start, cycle_end, 20};
  return m;
}
// A message that closes the 2 s cycle ending at t.
Message cyc(double t, AssistFunction f, const std::string& text) { return msg(t, f, text, t - 2.0, t); }

// 100 frames at 10 fps (10 s): a glass door (object 7) ahead from 6 m, within 1 m from frame 72
// (t = 7.2 s), out of the way (turned) from frame 86.
nlohmann::json hand_made_walk() {
  nlohmann::json frames = nlohmann::json::array();
  for (int i = 0; i < 100; ++i) {
    const double d = 6.0 - 0.07 * i;
    const bool ahead = i < 86;
    frames.push_back({{"index", i},
                      {"seconds", i / 10.0},
                      {"glass_distance", ahead ? nlohmann::json(d) : nlohmann::json(nullptr)},
                      {"glass_object", ahead ? 7 : -1},
                      {"glass_class", ahead ? 5 : 0}});
  }
  return {{"fps", 10},
          {"frames", 100},
          {"frame_list", frames},
          {"glass_obstacles", {{{"object", 7}, {"class", 5}, {"class_name", "glass door"}, {"first_frame_within_1m", 72}}}}};
}

// What the ground truth says on that walk: objects, then the glass door in the cycle [4, 6).
std::vector<Message> hand_made_truth() {
  return {cyc(2.0, AssistFunction::object, "wall, left, 2.7 metres"),
          cyc(4.0, AssistFunction::object, "wall, left, 2.2 metres"),
          cyc(6.0, AssistFunction::transparency, "glass door"),
          cyc(8.0, AssistFunction::transparency, "glass door"),
          cyc(9.9, AssistFunction::object, "door, ahead, 1 metre")};
}

const FunctionScore& function_score(const SimBenchResult& r, const std::string& name) {
  for (const auto& f : r.functions)
    if (f.function == name) return f;
  throw Error("no function " + name);
}

TEST(SimBenchScore, SameMessagesAgreeEverywhere) {
  const auto truth = hand_made_truth();
  const SimBenchResult r = score_walk("walk_x", truth, truth, hand_made_walk());
  EXPECT_DOUBLE_EQ(r.overall_agreement(), 1.0);
  EXPECT_DOUBLE_EQ(r.all_functions_agreement(), 1.0);
  ASSERT_EQ(r.glass_obstacles, 1);
  EXPECT_EQ(r.glass_warned, 1);
  EXPECT_DOUBLE_EQ(r.glass_recall(), 1.0);
  ASSERT_EQ(r.delays_cycles.size(), 1u);
  EXPECT_DOUBLE_EQ(r.delays_cycles[0], 0.0);
  EXPECT_EQ(r.false_glass_warnings, 0);
  // 10 s of walk: 10 obstacle cycles of 1 s, 5 cycles of 2 s for the others
  EXPECT_EQ(function_score(r, "obstacle").cycles, 10);
  EXPECT_EQ(function_score(r, "transparency").cycles, 5);
  EXPECT_EQ(function_score(r, "object").cycles, 5);
  EXPECT_EQ(r.cycles, 10 + 5 + 5 + 5);  // obstacle, transparency, walkable, object
  EXPECT_EQ(r.walks.at(0).walk, "walk_x");
}

TEST(SimBenchScore, MissedGlassWarningLowersRecallAndAgreement) {
  auto system = hand_made_truth();
  system[2] = cyc(6.0, AssistFunction::object, "door, ahead, 2 metres");  // the glass door is not named
  system[3] = cyc(8.0, AssistFunction::object, "door, ahead, 1 metre");
  const SimBenchResult r = score_walk("walk_x", system, hand_made_truth(), hand_made_walk());
  EXPECT_EQ(r.glass_warned, 0);
  EXPECT_EQ(r.gt_glass_warned, 1);
  EXPECT_DOUBLE_EQ(r.glass_recall(), 0.0);
  EXPECT_TRUE(r.delays_cycles.empty());  // no first warning to compare
  EXPECT_EQ(function_score(r, "transparency").agree, 3);  // 2 of 5 cycles differ
  EXPECT_EQ(function_score(r, "object").agree, 3);
  EXPECT_LT(r.overall_agreement(), 1.0);
  EXPECT_NEAR(r.overall_agreement(), (10.0 + 3 + 5 + 3) / 25.0, 1e-12);
}

TEST(SimBenchScore, LateWarningHasPositiveDelayAndMissesTheDeadline) {
  auto system = hand_made_truth();
  system[2] = cyc(6.0, AssistFunction::object, "wall, left, 1.5 metres");  // glass said one cycle late: at 8 s
  const SimBenchResult r = score_walk("walk_x", system, hand_made_truth(), hand_made_walk());
  EXPECT_EQ(r.glass_warned, 0);  // 8.0 s is after 7.2 s, the first frame within 1 m
  ASSERT_EQ(r.delays_cycles.size(), 1u);
  EXPECT_DOUBLE_EQ(r.delays_cycles[0], 1.0);
  EXPECT_GT(r.mean_delay_cycles(), 0.0);
  const auto& g = r.walks.at(0).glass.at(0);
  EXPECT_DOUBLE_EQ(*g.system_first_t, 8.0);
  EXPECT_DOUBLE_EQ(*g.gt_first_t, 6.0);
  EXPECT_DOUBLE_EQ(g.t_within_1m, 7.2);
}

TEST(SimBenchScore, EarlyVibrationCountsAsWarning) {
  auto system = hand_made_truth();
  system[2] = cyc(6.0, AssistFunction::object, "wall, left, 1.5 metres");
  system.insert(system.begin() + 3, msg(7.1, AssistFunction::obstacle, "obstacle, 0.9 metres"));  // early, no cycle
  const SimBenchResult r = score_walk("walk_x", system, hand_made_truth(), hand_made_walk());
  EXPECT_EQ(r.glass_warned, 1);
  EXPECT_NEAR(r.delays_cycles.at(0), (7.1 - 6.0) / 2.0, 1e-12);
  // the vibration lands in obstacle cycle [7, 8), where the ground truth is silent
  EXPECT_EQ(function_score(r, "obstacle").agree, 9);
}

TEST(SimBenchScore, GlassOfAnotherClassWarnsButDoesNotName) {
  auto system = hand_made_truth();
  system[2] = cyc(6.0, AssistFunction::transparency, "glass wall");  // glass, but the wrong kind
  system[3] = cyc(8.0, AssistFunction::transparency, "glass wall");
  const SimBenchResult r = score_walk("walk_x", system, hand_made_truth(), hand_made_walk());
  EXPECT_EQ(r.glass_warned, 1);  // the walker was told of glass ahead in time
  EXPECT_EQ(r.glass_named, 0);
  EXPECT_DOUBLE_EQ(r.glass_recall(), 1.0);
  EXPECT_DOUBLE_EQ(r.glass_named_recall(), 0.0);
  EXPECT_DOUBLE_EQ(r.delays_cycles.at(0), 0.0);
  EXPECT_EQ(function_score(r, "transparency").agree, 3);  // the texts differ: no cycle agreement
  EXPECT_FALSE(r.walks.at(0).glass.at(0).system_named);
  const auto j = r.to_json();
  EXPECT_EQ(j["glass"]["named_before_1m"].get<int>(), 0);
  EXPECT_EQ(j["glass"]["warned_before_1m"].get<int>(), 1);
  EXPECT_NE(r.table().find("named its class"), std::string::npos);

  const SimBenchResult same = score_walk("walk_x", hand_made_truth(), hand_made_truth(), hand_made_walk());
  EXPECT_EQ(same.glass_named, 1);
  EXPECT_DOUBLE_EQ(same.glass_named_recall(), 1.0);
}

TEST(SimBenchScore, FalseGlassWarningsCountPerMinute) {
  auto system = hand_made_truth();
  // glass in the first cycle, when the glass door is still 6 m away and the truth says "wall"
  system.insert(system.begin() + 1, cyc(2.0, AssistFunction::transparency, "glass window"));
  const SimBenchResult r = score_walk("walk_x", system, hand_made_truth(), hand_made_walk());
  EXPECT_EQ(r.false_glass_warnings, 1);
  EXPECT_NEAR(r.minutes, 10.0 / 60.0, 1e-12);
  EXPECT_NEAR(r.false_warnings_per_minute(), 6.0, 1e-9);
  EXPECT_EQ(r.glass_warned, 1);  // the real warning is still there

  // glass named in [8, 10), where the truth says "door" but the glass door is within 3 m, is no false warning
  auto near = hand_made_truth();
  near[4] = cyc(9.9, AssistFunction::transparency, "glass wall");
  EXPECT_EQ(score_walk("walk_x", near, hand_made_truth(), hand_made_walk()).false_glass_warnings, 0);
}

TEST(SimBenchScore, SpokenDistancesAgreeWithinTolerance) {
  const Message a = cyc(2, AssistFunction::object, "chair, left, 1.5 metres");
  EXPECT_TRUE(messages_agree(a, cyc(2, AssistFunction::object, "chair, left, 1.8 metres"), 0.5));
  EXPECT_FALSE(messages_agree(a, cyc(2, AssistFunction::object, "chair, left, 1.8 metres"), 0.5, true));
  EXPECT_FALSE(messages_agree(a, cyc(2, AssistFunction::object, "chair, left, 2.5 metres"), 0.5));
  EXPECT_FALSE(messages_agree(a, cyc(2, AssistFunction::object, "chair, right, 1.5 metres"), 0.5));
  EXPECT_FALSE(messages_agree(a, cyc(2, AssistFunction::object, "chair, left"), 0.5));
  EXPECT_TRUE(messages_agree(cyc(2, AssistFunction::object, "table, ahead, 1 metre"),
                             cyc(2, AssistFunction::object, "table, ahead, 1.2 metres"), 0.5));
  EXPECT_FALSE(messages_agree(a, cyc(2, AssistFunction::search, "chair, left, 1.5 metres"), 0.5));
  Message tone = a;
  tone.channel = FeedbackChannel::tone;
  EXPECT_FALSE(messages_agree(a, tone, 0.5));
}

TEST(SimBenchScore, DecisionsAreComparedNotWords) {
  // the same decision in other words agrees; the same words over another decision do not
  Message a = cyc(2, AssistFunction::object, "chair, left, 1.5 metres");
  Message reworded = a;
  reworded.text = "a chair on your left at one and a half metres";
  EXPECT_TRUE(messages_agree(a, reworded, 0.5, true));
  Message other = a;
  other.class_name = "table";
  EXPECT_FALSE(messages_agree(a, other, 0.5));
  // what the walker is not told is not compared (object.direction / object.distance off)
  Message right = a;
  right.third = kRight;
  AssistSettings quiet;
  quiet.object_direction = false;
  EXPECT_FALSE(messages_agree(a, right, 0.5));
  EXPECT_TRUE(messages_agree(a, right, 0.5, false, quiet));
  quiet.object_distance = false;
  Message far = right;
  far.distance_m = 6.0;
  EXPECT_TRUE(messages_agree(a, far, 0.5, false, quiet));
  // a blocked path names its glass: another glass disagrees
  EXPECT_FALSE(messages_agree(cyc(2, AssistFunction::walkable, "glass door, ahead"),
                              cyc(2, AssistFunction::walkable, "glass wall, ahead"), 0.5));
  EXPECT_FALSE(messages_agree(cyc(2, AssistFunction::walkable, "glass door, ahead"),
                              cyc(2, AssistFunction::walkable, "forward"), 0.5));
  Message c1 = cyc(2, AssistFunction::count, "2 chairs"), c2 = c1;
  c1.counts = {{"chair", 2}};
  c2.counts = {{"chair", 3}};
  EXPECT_FALSE(messages_agree(c1, c2, 0.5));
}

TEST(SimBenchScore, PrecisionRecallAndSpokenCycles) {
  auto system = hand_made_truth();
  // one object message wrong (not a hit), one extra glass message in [0, 2) (not in the truth)
  system[1] = cyc(4.0, AssistFunction::object, "table, right, 2.2 metres");
  system.insert(system.begin(), cyc(2.0, AssistFunction::transparency, "glass wall"));
  const SimBenchResult r = score_walk("walk_x", system, hand_made_truth(), hand_made_walk());
  const FunctionScore& t = function_score(r, "transparency");
  EXPECT_EQ(t.system_messages, 3);
  EXPECT_EQ(t.gt_messages, 2);
  EXPECT_EQ(t.hits, 2);
  EXPECT_EQ(t.precision().k, 2);
  EXPECT_EQ(t.precision().n, 3);
  EXPECT_DOUBLE_EQ(t.recall().rate(), 1.0);
  EXPECT_EQ(t.spoken, 3);        // [0,2) system only, [4,6) and [6,8) both
  EXPECT_EQ(t.spoken_agree, 2);
  EXPECT_EQ(t.cycles, 5);
  EXPECT_EQ(t.agree, 4);         // the old figure counts the two silent cycles as agreement
  const FunctionScore& o = function_score(r, "object");
  EXPECT_EQ(o.hits, 2);
  EXPECT_DOUBLE_EQ(o.precision().rate(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(o.recall().rate(), 2.0 / 3.0);
  // walkable: nobody spoke, so no spoken cycle and no rate (n = 0), never "100%"
  const FunctionScore& w = function_score(r, "walkable");
  EXPECT_EQ(w.spoken, 0);
  EXPECT_EQ(w.spoken_agreement().n, 0);
  EXPECT_DOUBLE_EQ(w.agreement(), 1.0);
  // pooled
  EXPECT_EQ(r.overall.hits, 2 + 2);
  EXPECT_EQ(r.overall.system_messages, 3 + 3);
  EXPECT_EQ(r.overall.spoken, 3 + 3);
  const auto j = r.to_json();
  EXPECT_EQ(j["overall"]["precision"]["n"].get<int>(), 6);
  EXPECT_EQ(j["functions"][1]["function"], "transparency");
  EXPECT_EQ(j["functions"][1]["agreement_spoken"]["k"].get<int>(), 2);
  EXPECT_NEAR(j["functions"][1]["agreement_spoken"]["ci95"][0].get<double>(), (Proportion{2, 3}.lower()), 1e-12);
  EXPECT_NE(r.table().find("agreement over spoken cycles"), std::string::npos);
  EXPECT_NE(r.table().find("(n=3)"), std::string::npos);
}

TEST(SimBenchScore, ResultsMergeAndRender) {
  const auto truth = hand_made_truth();
  auto system = truth;
  system.insert(system.begin() + 1, cyc(2.0, AssistFunction::transparency, "glass window"));
  const SimBenchResult merged =
      merge_results({score_walk("a", truth, truth, hand_made_walk()), score_walk("b", system, truth, hand_made_walk())});
  EXPECT_EQ(merged.walks.size(), 2u);
  EXPECT_EQ(merged.glass_obstacles, 2);
  EXPECT_EQ(merged.false_glass_warnings, 1);
  EXPECT_NEAR(merged.false_warnings_per_minute(), 3.0, 1e-9);
  const auto j = merged.to_json();
  EXPECT_EQ(j["glass"]["obstacles"], 2);
  EXPECT_DOUBLE_EQ(j["glass"]["recall"].get<double>(), 1.0);
  EXPECT_EQ(j["per_walk"].size(), 2u);
  const std::string table = merged.table();
  EXPECT_NE(table.find("| transparency |"), std::string::npos);
  EXPECT_NE(table.find("| **overall** |"), std::string::npos);
  EXPECT_NE(table.find("| b |"), std::string::npos);
}

TEST(SimBenchScore, BadWalkJsonNamesTheWalk) {
  try {
    score_walk("walk_bad", {}, {}, nlohmann::json::object());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("walk_bad"), std::string::npos) << e.what();
  }
}

// An injected rumble failure (nohaptic) is judged from the first pattern the device failed to play
// in its interval (the failure shows only then), and not at all when no pattern was to be played.
TEST(SimBenchScore, InjectedRumbleFailureIsJudgedFromItsFirstFailedPattern) {
  AssistSummary s;
  s.first_t = 10.0;
  Delivery failed;
  failed.t = 12.2, failed.what = "failed", failed.key = "obstacle";
  failed.output = {{"haptic", "haptic log"}, {"error", "no device (injected nohaptic)"}};
  Delivery spoken;  // a failed sound is not the rumble device
  spoken.t = 11.1, spoken.what = "failed", spoken.key = "walkable", spoken.output = {{"error", "x"}};
  s.deliveries = {spoken, failed};
  s.faults = {{12.2, FaultKind::vibration_lost, FaultState::start, 12.2, ""},
              {13.6, FaultKind::vibration_lost, FaultState::end, 12.2, ""}};
  const auto f = score_faults(s, parse_fault_plan("nohaptic:1-3"), 10.0);
  EXPECT_EQ(f.injected, 1);
  EXPECT_EQ(f.said_within_1s, 1);
  EXPECT_EQ(f.ends_said, 1);
  EXPECT_NEAR(f.max_delay_s, 0.0, 1e-9) << "said at the failure itself";
  s.faults.clear();  // never said: a miss
  const auto g = score_faults(s, parse_fault_plan("nohaptic:1-3"), 10.0);
  EXPECT_EQ(g.injected, 1);
  EXPECT_EQ(g.said_within_1s, 0);
  s.deliveries = {spoken};  // nothing to vibrate in the interval: nothing to judge
  EXPECT_EQ(score_faults(s, parse_fault_plan("nohaptic:1-3"), 10.0).injected, 0);
}

TEST(SimBenchMessages, JsonlRoundTripAndBadLine) {
  TempDir tmp;
  const auto truth = hand_made_truth();
  write_messages_jsonl(tmp.path() / "m.jsonl", truth);
  const auto back = read_messages_jsonl(tmp.path() / "m.jsonl");
  ASSERT_EQ(back.size(), truth.size());
  for (size_t i = 0; i < truth.size(); ++i) {
    EXPECT_DOUBLE_EQ(back[i].t, truth[i].t);
    EXPECT_EQ(back[i].function, truth[i].function);
    EXPECT_EQ(back[i].channel, truth[i].channel);
    EXPECT_EQ(back[i].text, truth[i].text);
    EXPECT_EQ(back[i].detail, truth[i].detail);
    EXPECT_EQ(back[i].class_name, truth[i].class_name);
    EXPECT_EQ(back[i].third, truth[i].third);
    EXPECT_EQ(back[i].distance_m, truth[i].distance_m);
    EXPECT_EQ(back[i].cycle, truth[i].cycle);
    EXPECT_TRUE(messages_agree(back[i], truth[i], 0, true)) << truth[i].text;
  }
  // a blocked path and a count survive the round trip too
  Message blocked = cyc(4.0, AssistFunction::walkable, "glass door, right");
  Message count = cyc(4.0, AssistFunction::count, "2 chairs, 1 table");
  count.counts = {{"chair", 2}, {"table", 1}};
  write_messages_jsonl(tmp.path() / "m2.jsonl", {blocked, count});
  const auto back2 = read_messages_jsonl(tmp.path() / "m2.jsonl");
  ASSERT_EQ(back2.size(), 2u);
  EXPECT_EQ(back2[0].blocked_by, "glass door");
  EXPECT_EQ(back2[0].third, kRight);
  EXPECT_EQ(back2[1].counts, count.counts);
  write_file_atomically(tmp.path() / "bad.jsonl", "{\"t\": 1, \"function\": \"object\", \"channel\": \"speech\", \"text\": \"x\"}\n"
                                                  "{\"t\": 2, \"function\": \"flying\", \"channel\": \"speech\", \"text\": \"x\"}\n");
  try {
    read_messages_jsonl(tmp.path() / "bad.jsonl");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.jsonl:2"), std::string::npos) << e.what();
  }
}

TEST(SimBenchMessages, WriteWalkWritesTheGroundTruthMessages) {
  TempDir tmp;
  const Walk walk = generate_walk(3, 0, 45, 10, 48, 64);
  const fs::path dir = tmp.path() / "walk";
  write_walk(walk, dir, 1);
  ASSERT_TRUE(fs::exists(dir / "gt" / "messages.jsonl"));
  const auto written = read_messages_jsonl(dir / "gt" / "messages.jsonl");
  ASSERT_FALSE(written.empty());  // 4.4 s: at least the 2 s cycles close twice with something to say
  const auto again = ground_truth_messages(dir, AssistSettings{});
  ASSERT_EQ(written.size(), again.size());
  for (size_t i = 0; i < written.size(); ++i) {
    EXPECT_DOUBLE_EQ(written[i].t, again[i].t);
    EXPECT_EQ(written[i].text, again[i].text);
    EXPECT_FALSE(written[i].detail.contains("output"));
  }
  // every line is an event-log message line
  std::istringstream in(read_file(dir / "gt" / "messages.jsonl"));
  std::string line;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    for (const char* key : {"t", "function", "channel", "text", "detail"}) EXPECT_TRUE(j.contains(key)) << line;
  }
}

SimBenchOptions small_bench(int walks, int frames) {
  SimBenchOptions o;
  o.walks = walks;
  o.frames = frames;
  o.height = 48;
  o.width = 64;
  o.threads = 1;
  o.progress = false;
  return o;
}

TEST(SimBenchRun, GroundTruthModeAgreesAndWarnsOfEveryGlassEnd) {
  TempDir tmp;
  SimBenchOptions o = small_bench(6, 80);  // seed 0: walks 3 and 5 end in a glass door
  o.out = tmp.path() / "bench";
  // The paper's 1.0 m obstacle threshold warns of a glass door only at the last moment, if at all
  // (a glass door fills half the view only within about 1.5 m); 1.5 m warns in time on exact depth.
  o.score.settings.obstacle_m = 1.5;
  const SimBenchResult r = run_sim_bench(o, nullptr);
  EXPECT_EQ(r.mode, "ground-truth");
  ASSERT_EQ(r.walks.size(), 6u);
  EXPECT_DOUBLE_EQ(r.overall_agreement(), 1.0);
  EXPECT_DOUBLE_EQ(r.exact_agreement(), 1.0);
  EXPECT_DOUBLE_EQ(r.all_functions_agreement(), 1.0);
  for (const auto& f : r.functions) EXPECT_DOUBLE_EQ(f.agreement(), 1.0) << f.function;
  ASSERT_GE(r.glass_obstacles, 2);
  EXPECT_EQ(r.glass_warned, r.glass_obstacles);
  EXPECT_DOUBLE_EQ(r.glass_recall(), 1.0);
  EXPECT_EQ(r.false_glass_warnings, 0);
  for (double d : r.delays_cycles) EXPECT_DOUBLE_EQ(d, 0.0);
  EXPECT_TRUE(fs::exists(o.out / "sim_bench.json"));
  EXPECT_TRUE(fs::exists(o.out / "sim_bench.md"));
  EXPECT_TRUE(fs::exists(o.out / "walk_100000" / "gt" / "messages.jsonl"));
  EXPECT_TRUE(fs::exists(o.out / "walk_100000" / "system_messages.jsonl"));
  EXPECT_TRUE(fs::exists(o.out / "walk_100000" / "rgb.txt"));
}

TEST(SimBenchRun, DeterministicForASeed) {
  TempDir tmp;
  SimBenchOptions o = small_bench(2, 40);
  o.seed = 5;
  o.oracle_masks = true;  // exact masks over the TUM sequence (sensor depth)
  o.out = tmp.path() / "a";
  const SimBenchResult a = run_sim_bench(o, nullptr);
  o.out = tmp.path() / "b";
  const SimBenchResult b = run_sim_bench(o, nullptr);
  EXPECT_EQ(a.mode, "oracle-masks");
  EXPECT_GT(a.cycles, 0);
  EXPECT_EQ(a.to_json(), b.to_json());
  for (const char* file : {"walk_100001/system_messages.jsonl", "walk_100001/gt/messages.jsonl", "walk_100001/walk.json"})
    EXPECT_EQ(read_file(tmp.path() / "a" / file), read_file(tmp.path() / "b" / file)) << file;
  o.seed = 6;
  o.out = tmp.path() / "c";
  run_sim_bench(o, nullptr);
  EXPECT_NE(read_file(tmp.path() / "a" / "walk_100001/walk.json"), read_file(tmp.path() / "c" / "walk_100001/walk.json"));
}

TEST(SimBenchRun, ReusedWalksAreNotRenderedAgain) {
  TempDir tmp;
  SimBenchOptions o = small_bench(2, 30);
  o.seed = 9;
  o.out = tmp.path() / "w";
  const SimBenchResult first = run_sim_bench(o, nullptr);
  const fs::path json = o.out / "walk_100000" / "walk.json";
  // a marker in the stored walk: kept when the walk is reused, gone when it is rendered again
  auto j = nlohmann::json::parse(read_file(json));
  j["marker"] = 1;
  write_file_atomically(json, j.dump());
  o.reuse_walks = true;
  const SimBenchResult again = run_sim_bench(o, nullptr);
  EXPECT_TRUE(nlohmann::json::parse(read_file(json)).contains("marker"));
  EXPECT_EQ(again.cycles, first.cycles);
  EXPECT_EQ(again.agree, first.agree);
  // another frame count does not match the stored walk: rendered again
  o.frames = 31;
  run_sim_bench(o, nullptr);
  EXPECT_FALSE(nlohmann::json::parse(read_file(json)).contains("marker"));
  EXPECT_EQ(nlohmann::json::parse(read_file(json))["frames"].get<int>(), 31);
}

TEST(SimBenchRun, SeedNoteSaysWhetherTheWalksAreHeldOut) {
  EXPECT_NE(walk_seed_note(0).find("tuned"), std::string::npos);
  EXPECT_NE(walk_seed_note(1).find("not held out"), std::string::npos);
  EXPECT_NE(walk_seed_note(7001).find("held out"), std::string::npos);
  EXPECT_EQ(walk_seed_note(7001).find("not held out"), std::string::npos);
}

TEST(SimBenchRun, TemporaryFolderIsRemoved) {
  SimBenchOptions o = small_bench(1, 12);
  const SimBenchResult r = run_sim_bench(o, nullptr);
  EXPECT_EQ(r.walks.size(), 1u);
  const std::string prefix = "t4t_sim_bench_" + std::to_string(::getpid()) + "_";
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
    EXPECT_NE(e.path().filename().string().rfind(prefix, 0), 0u) << e.path();
}

TEST(SimBenchRun, RejectsBadOptions) {
  SimBenchOptions o = small_bench(0, 40);
  EXPECT_THROW(run_sim_bench(o, nullptr), Error);
  o = small_bench(1, 1);
  EXPECT_THROW(run_sim_bench(o, nullptr), Error);
}

}  // namespace
}  // namespace t4t::sim
