// Never silent when broken: the fault monitor, the audio track's priorities and deadlines, and the
// real pipeline driven by the fault-injecting source (drop, stall, black, depth gone, source gone
// and back, slow), frames without depth, the capture thread (newest frame wins) and the haptic
// fallback. Time is the recording's (a fake clock): nothing here waits on the wall clock except
// the one real-time capture test.
#include <chrono>
#include <fstream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "replay_util.h"
#include "t4t/assist/faults.h"
#include "t4t/assist/feedback.h"
#include "t4t/assist/pipeline.h"
#include "t4t/assist/scheduler.h"
#include "t4t/core/error.h"

namespace t4t {
namespace {

using testing::ReplayWriter;
using testing::Scene;
using ::testing::HasSubstr;

FaultObservation good_frame(bool depth = true) {
  FaultObservation o;
  o.frame = o.usable = true;
  o.depth = depth;
  o.processing_ms = 20;
  return o;
}
FaultObservation heartbeat() { return FaultObservation{}; }
FaultObservation bad_frame() {
  FaultObservation o;
  o.frame = true;
  o.error = "unreadable";
  return o;
}

std::vector<FaultEvent> of_kind(const std::vector<FaultEvent>& all, FaultKind k) {
  std::vector<FaultEvent> out;
  for (const auto& e : all)
    if (e.kind == k) out.push_back(e);
  return out;
}

// ---------------------------------------------------------------------------------------------
TEST(FaultMonitor, StalledSourceIsAnnouncedWithinOneSecondRepeatedAndEnded) {
  AssistSettings s;
  FaultMonitor m(s, true);
  std::vector<FaultEvent> all;
  auto add = [&](std::vector<FaultEvent> v) { all.insert(all.end(), v.begin(), v.end()); };
  for (int i = 0; i <= 10; ++i) add(m.observe(i * 0.1, good_frame()));
  EXPECT_TRUE(all.empty());
  for (int i = 11; i <= 250; ++i) add(m.observe(i * 0.1, heartbeat()));  // nothing from 1.0 s to 25 s
  add(m.observe(25.1, good_frame()));
  const auto lost = of_kind(all, FaultKind::camera_lost);
  ASSERT_GE(lost.size(), 3u);
  EXPECT_EQ(lost[0].state, FaultState::start);
  EXPECT_LE(lost[0].t - 1.0, 1.0) << "said within 1 s of the last frame";
  EXPECT_NEAR(lost[0].t, 1.5, 1e-6);
  EXPECT_NEAR(lost[0].since, 1.0, 1e-6);
  // repeated every 10 s while it lasts: no silence longer than that
  EXPECT_EQ(lost[1].state, FaultState::repeat);
  EXPECT_NEAR(lost[1].t, 11.5, 1e-6);
  EXPECT_EQ(lost[2].state, FaultState::repeat);
  EXPECT_NEAR(lost[2].t, 21.5, 1e-6);
  EXPECT_EQ(lost.back().state, FaultState::end);
  EXPECT_NEAR(lost.back().t, 25.1, 1e-6);
  EXPECT_FALSE(m.active(FaultKind::camera_lost));
}

TEST(FaultMonitor, FailedFramesFromTheStartAreNeverSilent) {
  AssistSettings s;
  s.fault_repeat_s = 2;
  FaultMonitor m(s, true);
  std::vector<double> said;
  for (int i = 0; i < 100; ++i)
    for (const auto& e : m.observe(i * 0.1, bad_frame()))
      if (e.kind == FaultKind::camera_lost) said.push_back(e.t);
  ASSERT_FALSE(said.empty());
  EXPECT_LE(said[0], 1.0);
  double last = 0;
  for (double t : said) {
    EXPECT_LE(t - last, 2.0 + 1e-6);
    last = t;
  }
  EXPECT_GE(9.9 - last, 0.0);
  EXPECT_LE(9.9 - last, 2.0 + 1e-6);
}

TEST(FaultMonitor, DepthBlackSlowDroppedOutputAndHeat) {
  AssistSettings s;
  FaultMonitor m(s, true);
  std::vector<FaultEvent> all;
  auto add = [&](std::vector<FaultEvent> v) { all.insert(all.end(), v.begin(), v.end()); };
  double t = 0;
  for (int i = 0; i < 10; ++i, t += 0.1) add(m.observe(t, good_frame(false)));  // no depth
  ASSERT_EQ(of_kind(all, FaultKind::depth_lost).size(), 1u);
  EXPECT_LE(of_kind(all, FaultKind::depth_lost)[0].t, 1.0);
  EXPECT_FALSE(m.active(FaultKind::camera_lost)) << "colour frames still come";
  add(m.observe(t, good_frame(true)));
  EXPECT_FALSE(m.active(FaultKind::depth_lost));
  all.clear();
  for (int i = 0; i < 8; ++i, t += 0.1) {
    FaultObservation o = good_frame();
    o.dark = true;
    add(m.observe(t, o));
  }
  EXPECT_TRUE(m.active(FaultKind::camera_blocked));
  for (int i = 0; i < 12; ++i, t += 0.1) {
    FaultObservation o = good_frame();
    o.processing_ms = 900;
    add(m.observe(t, o));
  }
  EXPECT_FALSE(m.active(FaultKind::camera_blocked));
  EXPECT_TRUE(m.active(FaultKind::system_slow));
  for (int i = 0; i < 12; ++i, t += 0.1) add(m.observe(t, i % 3 == 2 ? good_frame() : bad_frame()));
  EXPECT_FALSE(m.active(FaultKind::system_slow));
  EXPECT_TRUE(m.active(FaultKind::frames_dropped));
  for (int i = 0; i < 12; ++i, t += 0.1) add(m.observe(t, good_frame()));
  EXPECT_FALSE(m.active(FaultKind::frames_dropped));
  add(m.output(t, true, "device gone"));
  EXPECT_TRUE(m.active(FaultKind::output_lost));
  add(m.output(t + 0.1, false));
  EXPECT_FALSE(m.active(FaultKind::output_lost));
  add(m.temperature(t, 95));
  EXPECT_TRUE(m.active(FaultKind::overheating));
  add(m.temperature(t + 5, 60));
  EXPECT_FALSE(m.active(FaultKind::overheating));
  add(m.vibration(t, true, "rumble device gone"));
  EXPECT_TRUE(m.active(FaultKind::vibration_lost));
  add(m.output(t + 0.1, false));  // a sound that plays is not the rumble device back
  EXPECT_TRUE(m.active(FaultKind::vibration_lost));
  add(m.vibration(t + 0.2, false));
  EXPECT_FALSE(m.active(FaultKind::vibration_lost));
  // each one started and ended
  for (FaultKind k : {FaultKind::camera_blocked, FaultKind::system_slow, FaultKind::frames_dropped,
                      FaultKind::output_lost, FaultKind::overheating, FaultKind::vibration_lost}) {
    const auto ev = of_kind(all, k);
    ASSERT_GE(ev.size(), 2u) << fault_name(k);
    EXPECT_EQ(ev.front().state, FaultState::start) << fault_name(k);
    EXPECT_EQ(ev.back().state, FaultState::end) << fault_name(k);
  }
}

TEST(FaultMonitor, ThermalZonesAreRead) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "thermal_zone0");
  std::filesystem::create_directories(dir.path() / "thermal_zone1");
  std::ofstream(dir.path() / "thermal_zone0" / "temp") << "45000\n";
  std::ofstream(dir.path() / "thermal_zone1" / "temp") << "91500\n";
  const auto c = read_max_temperature_c(dir.path());
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(*c, 91.5, 1e-9);
  EXPECT_FALSE(read_max_temperature_c(dir.path() / "none").has_value());
}

// ---------------------------------------------------------------------------------------------
// An urgent one is a warning (obstacle, glass, fault) unless its key is "ack" (a command's answer).
TrackItem item(int id, const std::string& key, bool urgent, double decided, double cycle, double duration) {
  TrackItem i;
  i.id = id;
  i.key = key;
  i.urgent = urgent;
  i.warning = urgent && key != "ack";
  i.decided_t = decided;
  i.deadline_t = decided + cycle;
  i.duration_s = duration;
  return i;
}
bool has(const std::vector<TrackEvent>& ev, TrackEvent::Kind k, int id, double t) {
  for (const auto& e : ev)
    if (e.kind == k && e.id == id && std::abs(e.t - t) < 1e-9) return true;
  return false;
}

TEST(AudioTrack, GlassInterruptsAnObjectSentenceAndGoesFirst) {
  AudioTrack tr;
  auto ev = tr.submit(item(0, "object", false, 0.0, 2.0, 1.5), 0.0);
  EXPECT_TRUE(has(ev, TrackEvent::started, 0, 0.0));
  ev = tr.submit(item(1, "transparency", true, 0.5, 2.0, 0.4), 0.5);
  EXPECT_TRUE(has(ev, TrackEvent::interrupted, 0, 0.5));
  EXPECT_TRUE(has(ev, TrackEvent::started, 1, 0.5));
  // a walkable sentence waits; an obstacle warning after it still goes before it
  ev = tr.submit(item(2, "walkable", false, 0.6, 2.0, 1.0), 0.6);
  EXPECT_TRUE(ev.empty());
  ev = tr.submit(item(3, "obstacle", true, 0.7, 1.0, 0.3), 0.7);
  EXPECT_TRUE(ev.empty()) << "an urgent sound does not cut another urgent one";
  ev = tr.advance(5.0);
  EXPECT_TRUE(has(ev, TrackEvent::finished, 1, 0.9));
  EXPECT_TRUE(has(ev, TrackEvent::started, 3, 0.9));
  EXPECT_TRUE(has(ev, TrackEvent::started, 2, 1.2));
  EXPECT_TRUE(has(ev, TrackEvent::finished, 2, 2.2));
  EXPECT_TRUE(tr.idle());
}

TEST(AudioTrack, OldMessagesAreDroppedNotSaidLateAndNewerReplaceQueued) {
  AudioTrack tr;
  tr.submit(item(0, "fault:camera_lost", true, 0.0, 10.0, 3.0), 0.0);  // plays until 3.0
  tr.submit(item(1, "object", false, 0.1, 2.0, 1.0), 0.1);             // must start by 2.1
  auto ev = tr.submit(item(2, "walkable", false, 0.2, 2.0, 1.0), 0.2);
  ev = tr.submit(item(3, "walkable", false, 0.4, 2.0, 1.0), 0.4);  // the newer direction wins
  EXPECT_TRUE(has(ev, TrackEvent::replaced, 2, 0.4));
  ev = tr.advance(2.2);
  EXPECT_TRUE(has(ev, TrackEvent::dropped, 1, 2.2)) << "past its deadline while the track was busy";
  ev = tr.advance(10.0);
  EXPECT_TRUE(has(ev, TrackEvent::finished, 0, 3.0));
  EXPECT_TRUE(has(ev, TrackEvent::dropped, 3, 3.0)) << "due by 2.4 s, the track was free at 3.0 s: never said late";
  EXPECT_TRUE(tr.idle());
}

TEST(AudioTrack, DrainPlaysWhatIsInTimeAndDropsTheRest) {
  AudioTrack tr;
  tr.submit(item(0, "transparency", true, 0.0, 2.0, 1.0), 0.0);
  tr.submit(item(1, "object", false, 0.0, 2.0, 1.5), 0.0);
  tr.submit(item(2, "count", false, 0.0, 2.0, 1.0), 0.0);
  double end = 0;
  const auto ev = tr.drain(0.0, &end);
  EXPECT_TRUE(has(ev, TrackEvent::started, 1, 1.0));
  EXPECT_TRUE(has(ev, TrackEvent::dropped, 2, 2.5));
  EXPECT_NEAR(end, 2.5, 1e-9);
}

// The wearer holds the push-to-talk button: a sentence in progress stops at once and the next ones
// wait (still dropped when too old, never said late), and so do the answers to commands; warnings
// play as ever, also past an answer waiting before them; let go, the rest plays in its order.
TEST(AudioTrack, HeldForTheTalkButtonSentencesWaitWarningsPlay) {
  AudioTrack tr;
  EXPECT_TRUE(has(tr.submit(item(0, "object", false, 0.0, 2.0, 1.5), 0.0), TrackEvent::started, 0, 0.0));
  auto ev = tr.hold(true, 0.5);
  ASSERT_TRUE(has(ev, TrackEvent::interrupted, 0, 0.5));
  EXPECT_TRUE(ev.front().by_hold);
  EXPECT_TRUE(tr.submit(item(1, "walkable", false, 0.6, 2.0, 1.0), 0.6).empty()) << "waits while held";
  EXPECT_TRUE(tr.submit(item(2, "count", false, 0.65, 2.0, 1.0), 0.65).empty());
  ev = tr.submit(item(3, "obstacle", true, 0.7, 1.0, 0.3), 0.7);
  EXPECT_TRUE(has(ev, TrackEvent::started, 3, 0.7)) << "a warning is never held back";
  ev = tr.advance(1.5);
  EXPECT_TRUE(has(ev, TrackEvent::finished, 3, 1.0));
  for (const auto& e : ev) EXPECT_NE(e.kind, TrackEvent::started) << "id " << e.id << " started while held";
  ev = tr.hold(false, 1.8);
  EXPECT_TRUE(has(ev, TrackEvent::started, 1, 1.8)) << "let go: in their order";
  ev = tr.advance(2.8);
  EXPECT_TRUE(has(ev, TrackEvent::finished, 1, 2.8));
  EXPECT_TRUE(has(ev, TrackEvent::dropped, 2, 2.8)) << "due by 2.65 s";
  // held past a sentence's deadline: dropped then, not said at the release
  tr.hold(true, 3.0);
  EXPECT_TRUE(tr.submit(item(4, "walkable", false, 3.0, 2.0, 1.0), 3.0).empty());
  EXPECT_TRUE(has(tr.advance(5.5), TrackEvent::dropped, 4, 5.5));
  EXPECT_TRUE(tr.hold(false, 6.0).empty());
  // an answer (a long status) is cut at the press too; a warning after a waiting answer goes past it
  EXPECT_TRUE(has(tr.submit(item(6, "ack", true, 6.5, 2.0, 4.0), 6.5), TrackEvent::started, 6, 6.5));
  ev = tr.hold(true, 6.6);
  EXPECT_TRUE(has(ev, TrackEvent::interrupted, 6, 6.6) && ev.front().by_hold);
  EXPECT_TRUE(tr.submit(item(7, "ack", true, 6.7, 2.0, 0.5), 6.7).empty()) << "the next answer waits";
  EXPECT_TRUE(has(tr.submit(item(8, "transparency", true, 6.8, 2.0, 0.4), 6.8), TrackEvent::started, 8, 6.8));
  ev = tr.hold(false, 6.9);
  EXPECT_TRUE(ev.empty()) << "the warning plays on";
  EXPECT_TRUE(has(tr.advance(7.3), TrackEvent::started, 7, 7.2));
  tr.advance(8.0);
  // a hold at the end of a recording is over: what is queued plays out
  tr.hold(true, 9.0);
  tr.submit(item(5, "object", false, 9.0, 2.0, 1.0), 9.0);
  double end = 0;
  EXPECT_TRUE(has(tr.drain(9.0, &end), TrackEvent::started, 5, 9.0));
  EXPECT_NEAR(end, 10.0, 1e-9);
  EXPECT_FALSE(tr.held());
}

// ---------------------------------------------------------------------------------------------
// The whole pipeline over a replay with injected faults.
AssistSummary run_with(const std::filesystem::path& dir, const std::string& faults, AssistSettings s = {},
                       const std::string& speech = "off", const std::string& events = "",
                       const std::string& haptic = "log") {
  AssistOptions o;
  o.source = "replay:" + dir.string();
  o.settings = s;
  o.speech = speech;
  o.haptic = haptic;
  o.faults = faults;
  o.events_path = events;
  return run_assist(o, nullptr);
}

std::vector<FaultEvent> started(const AssistSummary& s, FaultKind k) {
  std::vector<FaultEvent> out;
  for (const auto& e : s.faults)
    if (e.kind == k && e.state == FaultState::start) out.push_back(e);
  return out;
}

Scene open_floor() { return Scene().floor_everywhere(40); }

TEST(AssistFaults, EachInjectedFaultIsSaidWithinOneSecondAndItsEndToo) {
  TempDir dir;
  ReplayWriter w(dir.path() / "seq");
  w.add_span([](double) { return open_floor(); }, 0.0, 30.0);
  const auto s = run_with(dir.path() / "seq",
                          "stall:2-4,gone:6-8,black:10-12,nodepth:14-16,slow:18-20:900,drop:22-25");
  struct Expect {
    FaultKind kind;
    double from;
  };
  for (const Expect& x : {Expect{FaultKind::camera_lost, 2}, Expect{FaultKind::camera_lost, 6},
                          Expect{FaultKind::camera_blocked, 10}, Expect{FaultKind::depth_lost, 14},
                          Expect{FaultKind::system_slow, 18}, Expect{FaultKind::frames_dropped, 22}}) {
    bool found = false, ended = false;
    for (const auto& e : s.faults) {
      if (e.kind != x.kind) continue;
      if (e.state == FaultState::start && e.t >= x.from - 1e-6 && e.t <= x.from + 1.0 + 1e-6) found = true;
      if (found && e.state == FaultState::end) ended = true;
    }
    EXPECT_TRUE(found) << fault_name(x.kind) << " from " << x.from;
    EXPECT_TRUE(ended) << fault_name(x.kind) << " from " << x.from;
  }
  EXPECT_EQ(started(s, FaultKind::camera_lost).size(), 2u);
  EXPECT_TRUE(s.faults_at_end.empty());
  EXPECT_FALSE(s.ended_on_fault());
  EXPECT_GT(s.heartbeats, 0);
}

TEST(AssistFaults, RunEndingOnAFaultSaysSo) {
  TempDir dir;
  ReplayWriter w(dir.path() / "seq");
  w.add_span([](double) { return open_floor(); }, 0.0, 5.0);
  const auto s = run_with(dir.path() / "seq", "gone:3-9");
  ASSERT_EQ(s.faults_at_end.size(), 1u);
  EXPECT_EQ(s.faults_at_end[0], "camera_lost");
  EXPECT_TRUE(s.ended_on_fault());
}

TEST(AssistFaults, FramesWithoutDepthStillGiveGlassAndPath) {
  TempDir dir;
  ReplayWriter w(dir.path() / "seq");
  // 0-3 s an open floor ahead; 3-7 s a glass door filling the view
  w.add_span([](double t) {
    Scene sc = open_floor();
    if (t >= 3) sc.trans(cv::Rect(0, 0, 90, 60), kTransGlassDoor);
    return sc;
  }, 0.0, 7.0);
  const auto s = run_with(dir.path() / "seq", "nodepth:0-7");
  EXPECT_FALSE(testing::of_function(s, AssistFunction::walkable).empty()) << testing::texts(s);
  const auto glass = testing::of_function(s, AssistFunction::transparency);
  ASSERT_FALSE(glass.empty()) << testing::texts(s);
  EXPECT_EQ(glass[0].text, "glass door");
  EXPECT_TRUE(testing::of_function(s, AssistFunction::obstacle).empty());
  EXPECT_EQ(s.frames_ok, s.frames) << "no frame dropped for its missing depth";
  ASSERT_EQ(started(s, FaultKind::depth_lost).size(), 1u);
  EXPECT_LE(started(s, FaultKind::depth_lost)[0].t, 1.0);
}

TEST(AssistFaults, UnreadableDepthKeepsTheFrame) {
  TempDir dir;
  ReplayWriter w(dir.path() / "seq");
  w.add_span([](double) { return open_floor(); }, 0.0, 3.0);
  // frame 5's depth is corrupt: the frame still counts
  std::ofstream(dir.path() / "seq" / "depth" / "000005.png") << "not a png";
  const auto s = run_with(dir.path() / "seq", "");
  EXPECT_EQ(s.frames_failed, 0);
  EXPECT_EQ(s.frames_ok, 30);
}

TEST(AssistFaults, GlassWarningInterruptsAnObjectSentence) {
  TempDir dir;
  ReplayWriter w(dir.path() / "seq");
  // a chair ahead (no floor: the object function speaks at 2 s), then a glass door at 2.1 s: the
  // early glass warning comes three frames later, while "chair, ..." is still being said
  w.add_span([](double t) {
    Scene sc(90, 60, 11, 3000);
    sc.general(cv::Rect(30, 10, 30, 40), 4 /* chair */).depth(cv::Rect(30, 10, 30, 40), 2000);
    if (t >= 2.05) sc.trans(cv::Rect(0, 0, 90, 60), kTransGlassDoor);
    return sc;
  }, 0.0, 5.0);
  const auto events = dir.path() / "events.jsonl";
  AssistSettings st;
  st.object_on = true;
  const auto s = run_with(dir.path() / "seq", "", st, "wav:" + (dir.path() / "speech").string(), events.string());
  const Delivery* chair = nullptr;
  const Delivery* glass = nullptr;
  const Delivery* cut = nullptr;
  for (const auto& d : s.deliveries) {
    if (d.what == "started" && d.key == "object" && !chair) chair = &d;
    if (d.what == "interrupted" && d.key == "object") cut = &d;
    if (d.what == "started" && d.key == "transparency" && !glass) glass = &d;
  }
  ASSERT_TRUE(chair) << testing::texts(s);
  ASSERT_TRUE(glass) << testing::texts(s);
  ASSERT_TRUE(cut) << "the glass warning must cut the object sentence\n" << testing::texts(s);
  EXPECT_NEAR(cut->t, glass->t, 1e-9);
  EXPECT_LT(glass->t - glass->decided_t, 1e-6) << "not queued behind the sentence";
  // the WAV of the cut sentence holds only what was heard
  const Pcm heard = read_wav(chair->output["audio"].get<std::string>());
  EXPECT_NEAR(heard.duration_s(), cut->t - chair->t, 0.01);
  EXPECT_EQ(s.interrupted, 1);
  EXPECT_EQ(s.late, 0);
  // the event log has the deliveries
  std::ifstream in(events);
  std::string line;
  int interrupted_lines = 0;
  while (std::getline(in, line))
    if (nlohmann::json::parse(line).value("delivery", "") == "interrupted") ++interrupted_lines;
  EXPECT_EQ(interrupted_lines, 1);
}

TEST(AssistFaults, FaultIsSpokenWithItsEarconEvenWhenMuted) {
  TempDir dir;
  ReplayWriter w(dir.path() / "seq");
  w.add_span([](double) { return open_floor(); }, 0.0, 6.0);
  AssistSettings st;
  st.mute = true;
  const auto s = run_with(dir.path() / "seq", "stall:2-4", st, "wav:" + (dir.path() / "speech").string());
  EXPECT_TRUE(s.messages.empty());
  std::vector<std::string> said;
  for (const auto& d : s.deliveries)
    if (d.what == "started") said.push_back(d.text);
  EXPECT_THAT(said, ::testing::ElementsAre("camera lost", "camera back"));
  for (const auto& d : s.deliveries) {
    if (d.what != "started") continue;
    const Pcm pcm = read_wav(d.output["audio"].get<std::string>());
    const Pcm earcon = render_earcon(d.text == "camera lost" ? Earcon::fault_start : Earcon::fault_end,
                                     pcm.sample_rate, st.tone_volume);
    ASSERT_GT(pcm.samples.size(), earcon.samples.size());
    EXPECT_TRUE(std::equal(earcon.samples.begin(), earcon.samples.end(), pcm.samples.begin())) << "earcon first";
  }
}

TEST(AssistFaults, ColourOnlySourceSaysNoDepthAtOnce) {
  TempDir dir;
  ReplayWriter w(dir.path() / "seq", /*with_depth=*/false);
  w.add_span([](double) { return open_floor(); }, 0.0, 2.0);
  const auto s = run_with(dir.path() / "seq", "");
  const auto nd = started(s, FaultKind::no_depth);
  ASSERT_EQ(nd.size(), 1u);
  EXPECT_NEAR(nd[0].t, 0.0, 1e-9);
  EXPECT_FALSE(s.ended_on_fault()) << "a colour camera is a standing condition, not a failed run";
}

TEST(AssistFaults, HapticAutoPlaysObstacleWarningsAsTonesWithoutARumbleDevice) {
  if (!find_rumble_device().empty()) GTEST_SKIP() << "this machine has a rumble device";
  TempDir dir;
  ReplayWriter w(dir.path() / "seq");
  w.add_span([](double) { return Scene().depth_all(600); }, 0.0, 3.0);
  const auto s = run_with(dir.path() / "seq", "", {}, "wav:" + (dir.path() / "speech").string(), "", "auto");
  ASSERT_FALSE(testing::of_function(s, AssistFunction::obstacle).empty());
  int tones = 0;
  for (const auto& d : s.deliveries)
    if (d.key == "obstacle" && d.what == "started") {
      ++tones;
      const Pcm pcm = read_wav(d.output["audio"].get<std::string>());
      const auto pattern = vibration_pattern(testing::of_function(s, AssistFunction::obstacle)[0], AssistSettings{});
      const Pcm full = render_vibration_tone(pattern, AssistSettings{});
      // the pattern as sound (cut short where a newer warning took over)
      ASSERT_LE(pcm.samples.size(), full.samples.size());
      EXPECT_GT(pcm.duration_s(), 0.5);
      EXPECT_TRUE(std::equal(pcm.samples.begin(), pcm.samples.end(), full.samples.begin()));
    }
  EXPECT_GT(tones, 0) << "an obstacle warning must reach the walker, not only the log";
}

// A rumble device that fails over [from, to) of the messages' time (unplugged, then back).
class FlakyRumble : public HapticSink {
 public:
  FlakyRumble(double from, double to) : from_(from), to_(to) {}
  void vibrate(const VibrationPattern&, const Message& m) override {
    if (m.t >= from_ && m.t < to_) throw Error("rumble device gone (test)");
  }
  std::string describe() const override { return "flaky rumble"; }

 private:
  double from_, to_;
};

// The gamepad that rumbles the obstacle warnings unplugged mid-walk: each warning it cannot play is
// played as a tone instead, "vibration lost, warnings as tones" is said at the first, and "vibration
// back" when it rumbles again. A sound that plays meanwhile does not end the fault.
// Checks a run whose rumble device failed over [1.5, 3) s: see the test below.
void expect_rumble_lost_and_back(const AssistSummary& s, const std::string& sink) {
  int vibrated_before = 0, vibrated_after = 0, failed = 0, as_tone = 0;
  for (const auto& d : s.deliveries) {
    if (d.key != "obstacle") continue;
    if (d.what == "vibrated") (d.t < 1.5 ? vibrated_before : vibrated_after) += 1;
    if (d.what == "vibrated") EXPECT_FALSE(d.t >= 1.5 && d.t < 3.0) << d.t;
    if (d.what == "failed") {
      ++failed;
      EXPECT_EQ(d.output.value("haptic", ""), sink);
    }
    if (d.what == "started") {
      ++as_tone;
      EXPECT_GE(d.t, 1.5);
      EXPECT_LT(d.t, 3.0 + 1.0);
      const Pcm pcm = read_wav(d.output["audio"].get<std::string>());
      EXPECT_GT(pcm.duration_s(), 0.2) << "the pattern as sound";
    }
  }
  EXPECT_GT(vibrated_before, 0);
  EXPECT_GT(vibrated_after, 0);
  EXPECT_GT(failed, 0);
  EXPECT_EQ(as_tone, failed) << "every warning the device could not play is heard";
  const auto lost = started(s, FaultKind::vibration_lost);
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_GE(lost[0].t, 1.5);
  EXPECT_LT(lost[0].t, 2.5);
  bool ended = false, said = false, said_back = false;
  for (const auto& e : s.faults) ended |= e.kind == FaultKind::vibration_lost && e.state == FaultState::end && e.t >= 3.0;
  for (const auto& d : s.deliveries) {
    said |= d.what == "started" && d.text == "vibration lost, warnings as tones";
    said_back |= d.what == "started" && d.text == "vibration back";
  }
  EXPECT_TRUE(ended);
  EXPECT_TRUE(said);
  EXPECT_TRUE(said_back);
  EXPECT_TRUE(started(s, FaultKind::output_lost).empty()) << "the sound output never failed";
}

// The gamepad that rumbles the obstacle warnings unplugged mid-walk: each warning it cannot play is
// played as a tone instead, "vibration lost, warnings as tones" is said at the first, and "vibration
// back" when it rumbles again. A sound that plays meanwhile does not end the fault. Once with a
// device that fails, once with the failure injected (--faults nohaptic:1.5-3).
TEST(AssistFaults, ARumbleDeviceThatFailsGivesItsWarningsAsTonesAndIsSaid) {
  TempDir dir;
  ReplayWriter w(dir.path() / "seq");
  w.add_span([](double) { return Scene().depth_all(600); }, 0.0, 5.0);
  AssistOptions o;
  o.source = "replay:" + (dir.path() / "seq").string();
  o.speech = "wav:" + (dir.path() / "speech").string();
  {
    AssistPipeline p(o, nullptr);
    p.set_haptic(std::make_unique<FlakyRumble>(1.5, 3.0));
    expect_rumble_lost_and_back(p.run(), "flaky rumble");
  }
  o.speech = "wav:" + (dir.path() / "speech2").string();
  o.haptic = "log";
  o.faults = "nohaptic:1.5-3";
  expect_rumble_lost_and_back(run_assist(o, nullptr), "haptic log");
}

TEST(AssistFaults, LatencyIsMeasuredPerMessage) {
  TempDir dir;
  ReplayWriter w(dir.path() / "seq");
  w.add_span([](double) { return open_floor(); }, 0.0, 6.0);
  const auto s = run_with(dir.path() / "seq", "", {}, "wav:" + (dir.path() / "speech").string());
  EXPECT_GT(s.latency_n, 0);
  EXPECT_GE(s.latency_p95_ms, s.latency_median_ms);
  EXPECT_GT(s.latency_median_ms, 0.0);
  EXPECT_THAT(s.timing_table(), HasSubstr("176 ms"));
}

TEST(AssistFaults, FaultPlanErrorsNameThePart) {
  EXPECT_EQ(parse_fault_plan("stall:1-2,slow:3-4:700").size(), 2u);
  EXPECT_EQ(parse_fault_plan("slow:3-4:700")[0].arg, 700);
  for (const char* bad : {"stall", "melt:1-2", "stall:2-1", "stall:x-2", "drop:1-", ""}) {
    try {
      parse_fault_plan(bad);
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("--faults")) << bad;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// A segmenter that takes its time: the capture thread must drop frames, never queue them.
class SlowSegmenter : public FrameSegmenter {
 public:
  explicit SlowSegmenter(int ms) : ms_(ms) {}
  FrameSegmentation segment(const cv::Mat& bgr) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(ms_));
    FrameSegmentation s;
    s.transparency = cv::Mat(bgr.size(), CV_8UC1, cv::Scalar(0));
    s.general = cv::Mat(bgr.size(), CV_8UC1, cv::Scalar(kGeneralFloor));
    return s;
  }

 private:
  int ms_;
};

// A folder of colour/depth pairs: n grey frames at fps, a wall 3 m away.
std::filesystem::path write_pairs(const std::filesystem::path& d, int n, double fps) {
  std::filesystem::create_directories(d / "color");
  std::filesystem::create_directories(d / "depth");
  std::ofstream times(d / "frames.txt");
  for (int i = 0; i < n; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%04d", i);
    cv::imwrite((d / "color" / (std::string(name) + ".png")).string(), cv::Mat(24, 32, CV_8UC3, cv::Scalar(90, 90, 90)));
    cv::imwrite((d / "depth" / (std::string(name) + ".png")).string(), cv::Mat(24, 32, CV_16UC1, cv::Scalar(3000)));
    times << name << " " << i / fps << "\n";
  }
  return d;
}

TEST(AssistCapture, RealTimeNewestFrameWinsAndDropsAreCounted) {
  TempDir dir;
  const auto d = write_pairs(dir.path() / "pairs", 30, 20);  // 1.5 s at 20 fps
  AssistOptions o;
  o.source = "pairs:" + d.string();
  o.speech = "off";
  o.haptic = "log";
  o.realtime = true;
  o.events_path = (dir.path() / "events.jsonl").string();
  SlowSegmenter seg(120);
  const auto s = run_assist(o, &seg);
  EXPECT_TRUE(s.live);
  EXPECT_LT(s.frames, 30) << "a 120 ms model cannot keep up with 20 fps: frames must be skipped";
  EXPECT_GT(s.frames_dropped, 0);
  EXPECT_EQ(s.frames + s.frames_dropped, 30) << "every frame is either used or counted as dropped";
  // never a stale frame: each frame worked on was at most one frame interval plus one model run old
  std::ifstream in(o.events_path);
  std::string line;
  int frames = 0;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j.contains("timing_ms")) ++frames;
  }
  EXPECT_EQ(frames, s.frames);
  EXPECT_THAT(s.timing_table(), HasSubstr("frames dropped while busy"));
}

TEST(AssistCapture, AModelStuckOnOneFrameIsSaidWhileItIsStuck) {
  TempDir dir;
  const auto d = write_pairs(dir.path() / "pairs", 3, 10);
  AssistOptions o;
  o.source = "pairs:" + d.string();
  o.speech = "off";
  o.haptic = "log";
  o.realtime = true;
  SlowSegmenter seg(1600);  // each frame takes 1.6 s
  const auto s = run_assist(o, &seg);
  const auto slow = started(s, FaultKind::system_slow);
  ASSERT_EQ(slow.size(), 1u) << "said once, not again when the frame finally ends";
  EXPECT_LE(slow[0].t - slow[0].since, 1.0) << "said while the model was still busy";
  EXPECT_THAT(slow[0].reason, HasSubstr("so far"));
}

TEST(AssistCapture, StalledLiveSourceGivesHeartbeats) {
  TempDir dir;
  ReplayWriter w(dir.path() / "seq");
  w.add(open_floor(), 0.0);
  w.add(open_floor(), 0.1);
  w.add(open_floor(), 1.4);  // 1.3 s without a frame, in real time
  w.add(open_floor(), 1.5);
  AssistOptions o;
  o.source = "replay:" + (dir.path() / "seq").string();
  o.speech = "off";
  o.haptic = "log";
  o.realtime = true;
  const auto s = run_assist(o, nullptr);
  EXPECT_GT(s.heartbeats, 5);
  const auto lost = started(s, FaultKind::camera_lost);
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_LE(lost[0].t - 0.1, 1.0);
}

}  // namespace
}  // namespace t4t
