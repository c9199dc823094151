// The wearer in control: the command grammar, press detection, the key maps of configs/assist.yaml,
// an input device replayed from recorded input_event records (short, long and double presses,
// unplug and replug), and commands driving the real pipeline, acknowledged at once.
#include <algorithm>
#include <chrono>
#include <fstream>
#include <linux/input.h>
#include <random>
#include <thread>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "replay_util.h"
#include "test_util.h"
#include "t4t/assist/control.h"
#include "t4t/assist/feedback.h"
#include "t4t/assist/pipeline.h"
#include "t4t/assist/voice.h"
#include "t4t/core/error.h"

namespace t4t {
namespace {

using ::testing::HasSubstr;

// Each configuration is refused with an error naming its origin ("cfg.yaml") and `names` (the key).
struct BadConfig {
  const char* yaml;
  const char* names;
};
void expect_each_refused(std::initializer_list<BadConfig> configs) {
  for (const BadConfig& b : configs) {
    try {
      parse_assist_settings(b.yaml, "cfg.yaml");
      ADD_FAILURE() << b.yaml;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(b.names)) << b.yaml;
      EXPECT_THAT(e.what(), HasSubstr("cfg.yaml")) << b.yaml;
    }
  }
}

TEST(Control, CommandGrammar) {
  for (const char* ok : {"mute", "unmute", "on obstacle", "off transparency", "toggle walkable", "toggle mute",
                         "search chair", "search off", "search next", "count", "count chair", "repeat", "status",
                         "louder", "quieter", "faster", "slower"})
    EXPECT_EQ(check_command(ok), "") << ok;
  EXPECT_THAT(check_command("search chiar"), HasSubstr("unknown class 'chiar'"));
  EXPECT_THAT(check_command("off glass"), HasSubstr("unknown function 'glass'"));
  EXPECT_THAT(check_command("dance"), HasSubstr("unknown command 'dance'"));
  EXPECT_THAT(check_command("repeat twice"), HasSubstr("takes nothing"));
  EXPECT_EQ(evdev_key_code("BTN_SOUTH"), BTN_SOUTH);
  EXPECT_EQ(evdev_key_code("KEY_PAGEDOWN"), KEY_PAGEDOWN);
  EXPECT_EQ(evdev_key_code("CODE_300"), 300);
  EXPECT_EQ(evdev_key_code("BTN_NOPE"), -1);
  EXPECT_EQ(evdev_key_name(BTN_EAST), "BTN_EAST");
}

TEST(Control, ShortLongAndDoublePresses) {
  PressDetector d(0.6, 0.35, [](int code) { return code == 2; });
  std::vector<PressDetector::Press> all;
  auto add = [&](std::vector<PressDetector::Press> v) { all.insert(all.end(), v.begin(), v.end()); };
  add(d.key(0.0, 1, 1));
  add(d.key(0.1, 1, 0));  // short, at once (key 1 has no double command)
  add(d.key(1.0, 1, 1));
  add(d.key(1.2, 1, 2));  // autorepeat: ignored
  add(d.poll(1.7));       // held 0.7 s: long, while still held
  add(d.key(2.0, 1, 0));  // its release gives nothing more
  add(d.key(3.0, 2, 1));
  add(d.key(3.05, 2, 0));
  add(d.key(3.2, 2, 1));
  add(d.key(3.25, 2, 0));  // double
  add(d.key(4.0, 2, 1));
  add(d.key(4.05, 2, 0));
  add(d.poll(4.3));        // not yet: a second press may come
  add(d.poll(4.5));        // single
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[0].kind, "short");
  EXPECT_NEAR(all[0].t, 0.1, 1e-9);
  EXPECT_EQ(all[1].kind, "long");
  EXPECT_NEAR(all[1].t, 1.6, 1e-9);
  EXPECT_EQ(all[2].kind, "double");
  EXPECT_EQ(all[2].code, 2);
  EXPECT_EQ(all[3].kind, "short");
  EXPECT_NEAR(all[3].t, 4.4, 1e-9);
}

// Events lost in between (SYN_DROPPED): only what was seen gives a press.
TEST(Control, PressesAcrossLostEventsGiveNothingUnseen) {
  PressDetector d(0.6, 0.35, [](int code) { return code == 2; });
  std::vector<PressDetector::Press> all;
  auto add = [&](std::vector<PressDetector::Press> v) { all.insert(all.end(), v.begin(), v.end()); };
  add(d.key(0.0, 1, 1));
  d.lost(std::nullopt);  // its release may have been lost: no long press from it
  add(d.poll(2.0));
  EXPECT_TRUE(all.empty());
  add(d.key(2.5, 1, 0));  // a release of a press not seen: nothing
  EXPECT_TRUE(all.empty());
  add(d.key(3.0, 1, 1));  // the next press is heard as always
  add(d.key(3.1, 1, 0));
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].kind, "short");
  all.clear();

  add(d.key(4.0, 1, 1));
  d.lost(std::set<int>{1});  // the device says it is still held: the same press goes on
  add(d.poll(4.7));
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].kind, "long");
  EXPECT_NEAR(all[0].t, 4.6, 1e-9);
  add(d.key(5.0, 1, 0));
  all.clear();

  add(d.key(6.0, 2, 1));
  add(d.key(6.05, 2, 0));  // waiting for a second press, which may have been lost
  d.lost(std::set<int>{3});  // and key 3 found held, its press unseen
  add(d.poll(7.5));
  add(d.key(7.6, 3, 0));
  EXPECT_TRUE(all.empty());
  add(d.key(8.0, 3, 1));
  add(d.key(8.1, 3, 0));
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].code, 3);
  EXPECT_EQ(all[0].kind, "short");
}

TEST(Control, KeyMapsInTheConfigAreCheckedByName) {
  const auto s = parse_assist_settings(
      "control:\n  keys: {m: toggle mute, x: status}\n  buttons:\n    BTN_SOUTH: {short: repeat, long: status}\n"
      "    KEY_VOLUMEUP: louder\n  long_press_s: 0.8\n");
  EXPECT_EQ(s.control_keys.size(), 2u);
  EXPECT_EQ(s.control_keys.at("x"), "status");
  EXPECT_EQ(s.control_buttons.at("BTN_SOUTH/long"), "status");
  EXPECT_EQ(s.control_buttons.at("KEY_VOLUMEUP/short"), "louder");
  EXPECT_DOUBLE_EQ(s.control_long_press_s, 0.8);
  // written back and read again: the same maps
  const auto again = parse_assist_settings(assist_settings_to_yaml(s));
  EXPECT_EQ(again.control_buttons, s.control_buttons);
  EXPECT_EQ(again.control_keys, s.control_keys);
  expect_each_refused({{"control:\n  buttons:\n    BTN_FOO: repeat\n", "BTN_FOO"},
                       {"control:\n  buttons:\n    BTN_SOUTH: dance\n", "control.buttons.BTN_SOUTH.short"},
                       {"control:\n  buttons:\n    BTN_SOUTH: {triple: repeat}\n", "triple"},
                       {"control:\n  keys: {mm: mute}\n", "control.keys.mm"},
                       {"control:\n  keys: {q: search chiar}\n", "control.keys.q"}});
  // the shipped config is valid, with its default maps
  const auto shipped = load_assist_settings(std::filesystem::path(T4T_SOURCE_DIR) / "configs" / "assist.yaml");
  EXPECT_EQ(shipped.control_buttons, AssistSettings{}.control_buttons);
  EXPECT_EQ(shipped.control_keys, AssistSettings{}.control_keys);
}

// One input_event record at t seconds of a recording.
void write_event(std::ostream& out, double t, int type, int code, int value) {
  input_event ev{};
  ev.input_event_sec = 1000 + static_cast<long>(t);
  ev.input_event_usec = static_cast<long>((t - static_cast<long>(t)) * 1e6 + 0.5);
  ev.type = static_cast<uint16_t>(type);
  ev.code = static_cast<uint16_t>(code);
  ev.value = value;
  out.write(reinterpret_cast<const char*>(&ev), sizeof ev);
}

// A recording of key events, each followed by its SYN_REPORT: (seconds, code, value 1 down / 0 up).
void write_events(const std::filesystem::path& p, const std::vector<std::tuple<double, int, int>>& events) {
  std::ofstream out(p, std::ios::binary);
  for (const auto& [t, code, value] : events) {
    write_event(out, t, EV_KEY, code, value);
    write_event(out, t, EV_SYN, SYN_REPORT, 0);
  }
}

// Input faults by input: two controllers, one lost, the fault lasts until that one is back.
TEST(Control, InputFaultsLastUntilTheirOwnInputIsBack) {
  CommandQueue q;
  q.set_input_fault("evdev:/dev/input/event3", InputFault::controller_lost, true);
  q.set_input_fault("evdev:/dev/input/event5", InputFault::controller_lost, true);
  q.set_input_fault("voice", InputFault::microphone_silent, true);
  EXPECT_THAT(q.input_faults(), ::testing::ElementsAre(InputFault::controller_lost, InputFault::microphone_silent));
  q.set_input_fault("evdev:/dev/input/event3", InputFault::controller_lost, false);
  EXPECT_THAT(q.input_faults(), ::testing::ElementsAre(InputFault::controller_lost, InputFault::microphone_silent));
  q.set_input_fault("evdev:/dev/input/event5", InputFault::controller_lost, false);
  q.set_input_fault("voice", InputFault::microphone_silent, false);
  q.set_input_fault("voice", InputFault::voice_lost, false);  // never set: nothing
  EXPECT_TRUE(q.input_faults().empty());
}

// A gamepad and a clicker: a short, a long and a double press, and a key with no command.
const std::vector<std::tuple<double, int, int>> kPresses = {
    {0.0, BTN_EAST, 1},     {0.1, BTN_EAST, 0},       // short: toggle mute
    {0.3, BTN_SOUTH, 1},    {1.1, BTN_SOUTH, 0},      // long: status
    {1.3, KEY_PAGEDOWN, 1}, {1.35, KEY_PAGEDOWN, 0},  // double: count
    {1.5, KEY_PAGEDOWN, 1}, {1.55, KEY_PAGEDOWN, 0},
    {1.7, BTN_MODE, 1},     {1.75, BTN_MODE, 0}};     // no command on it

TEST(Control, InputDeviceFromARecordingWithUnplugAndReplug) {
  TempDir dir;
  const auto dev = dir.path() / "event7";
  write_events(dev, kPresses);
  CommandQueue q;
  const auto t0 = std::chrono::steady_clock::now();
  auto clock = [t0] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  auto in = make_control_input("evdev:" + dev.string(), AssistSettings{});
  in->start(q, clock);
  std::this_thread::sleep_for(std::chrono::milliseconds(2300));
  EXPECT_TRUE(q.input_faults().empty());
  std::filesystem::remove(dev);  // unplugged
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  // what `status` says for as long as it lasts
  EXPECT_THAT(q.input_faults(), ::testing::ElementsAre(InputFault::controller_lost));
  write_events(dev, {{0.0, BTN_NORTH, 1}, {0.05, BTN_NORTH, 0}});  // plugged in again: count
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  EXPECT_TRUE(q.input_faults().empty()) << "back";
  in->stop();
  std::vector<std::string> got;
  for (const auto& c : q.drain()) {
    EXPECT_EQ(c.source, "evdev");
    got.push_back(c.say.empty() ? c.command : "say: " + c.say);
  }
  EXPECT_THAT(got, ::testing::ElementsAre("toggle mute", "status", "count", "say: controller lost",
                                          "say: controller back", "count"));
}

// The same reading code on the recording's clock: the presses and their times without waiting.
TEST(Control, RecordingReplayedOnItsOwnClock) {
  TempDir dir;
  const auto dev = dir.path() / "event7";
  auto presses = kPresses;
  presses.push_back({100.0, BTN_NORTH, 1});  // held at the end: a long press
  write_events(dev, presses);
  CommandQueue q;
  const auto t0 = std::chrono::steady_clock::now();
  replay_input_events(dev.string(), AssistSettings{}, q);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);  // no waiting
  std::vector<std::string> got;
  std::vector<double> times;
  for (const auto& c : q.drain()) {
    EXPECT_EQ(c.source, "evdev");
    got.push_back(c.command);
    times.push_back(c.t);
  }
  // BTN_NORTH has only a short command: a long press of it is taken as its short one
  EXPECT_THAT(got, ::testing::ElementsAre("toggle mute", "status", "count", "count"));
  ASSERT_EQ(times.size(), 4u);
  EXPECT_NEAR(times[0], 0.1, 1e-6);         // released: a short press (BTN_EAST has no double)
  EXPECT_NEAR(times[1], 0.3 + 0.6, 1e-6);   // held for long_press_s: a long press
  EXPECT_NEAR(times[2], 1.55, 1e-6);        // the second release within double_press_s
  EXPECT_NEAR(times[3], 100.6, 1e-6);       // still held when the recording ends
  // what is not a recording is refused by name
  try {
    replay_input_events(dir.path().string(), AssistSettings{}, q);
    FAIL() << "a folder was taken as a recording";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr(dir.path().string()));
  }
}

// A recording where the kernel's queue overflowed (SYN_DROPPED, then events lost up to a SYN_REPORT):
// the press whose release was lost is no long press, the talk button is let go there, and what
// follows is read as always.
TEST(Control, LostEventsInARecordingLetGoOfHeldButtons) {
  TempDir dir;
  const auto dev = dir.path() / "event7";
  std::ofstream out(dev, std::ios::binary);
  auto raw = [&](double t, int type, int code, int value) { write_event(out, t, type, code, value); };
  auto key = [&](double t, int code, int value) { raw(t, EV_KEY, code, value), raw(t, EV_SYN, SYN_REPORT, 0); };
  key(0.0, BTN_EAST, 1), key(0.1, BTN_EAST, 0);  // toggle mute
  key(0.5, BTN_SOUTH, 1);                          // held ...
  key(0.6, BTN_TR2, 1);                            // ... and the talk button too
  raw(0.7, EV_SYN, SYN_DROPPED, 0);
  raw(0.7, EV_KEY, BTN_SOUTH, 0);  // events after the drop, before its SYN_REPORT: not used
  raw(0.8, EV_KEY, BTN_EAST, 1);
  raw(0.9, EV_SYN, SYN_REPORT, 0);
  key(3.0, BTN_SOUTH, 0);          // the release of the unseen press: nothing
  key(3.5, BTN_EAST, 0);
  key(4.0, BTN_NORTH, 1), key(4.05, BTN_NORTH, 0);  // count, as always
  out.close();
  CommandQueue q;
  replay_input_events(dev.string(), AssistSettings{}, q);
  std::vector<std::string> got;
  for (const auto& c : q.drain()) got.push_back(c.command);
  EXPECT_THAT(got, ::testing::ElementsAre("toggle mute", "count"));  // no "status" from BTN_SOUTH
  EXPECT_TRUE(q.talk_held_at(0.65));
  EXPECT_FALSE(q.talk_held_at(1.0));  // let go at the loss
}

// A button mapped to "talk" is held while speaking (push-to-talk): its down and up go to the queue's
// talk state at their own times, never as a command; the device going away with it held lets go.
TEST(Control, TalkButtonIsHeldNotPressed) {
  TempDir dir;
  const auto dev = dir.path() / "event7";
  write_events(dev, {{0.0, BTN_MODE, 1}, {0.05, BTN_MODE, 0},                   // (the recording's time 0)
                     {0.5, BTN_TR2, 1}, {0.9, BTN_TR2, 2}, {2.0, BTN_TR2, 0},  // 2: autorepeat while held
                     {2.2, BTN_EAST, 1}, {2.3, BTN_EAST, 0},                     // toggle mute, as before
                     {3.0, BTN_TR2, 1},                                          // held when the recording ends
                     {4.0, BTN_MODE, 1}, {4.05, BTN_MODE, 0}});                  // (a key without a command)
  CommandQueue q;
  replay_input_events(dev.string(), AssistSettings{}, q);
  std::vector<std::string> got;
  for (const auto& c : q.drain()) got.push_back(c.command);
  EXPECT_THAT(got, ::testing::ElementsAre("toggle mute"));
  for (const auto& [t, held] : std::vector<std::pair<double, bool>>{
           {0.0, false}, {0.49, false}, {0.5, true}, {1.5, true}, {1.99, true}, {2.0, false}, {2.9, false},
           {3.0, true}, {4.0, true}}) {
    EXPECT_EQ(q.talk_held_at(t), held) << t;
  }
  EXPECT_FALSE(q.talk_held_at(4.1));  // the recording ended with it held: released there (unplugged)
  // changes from two inputs in any order are kept in time order
  CommandQueue two;
  two.set_talk(5.0, true);
  two.set_talk(4.0, true);
  two.set_talk(6.0, false);
  EXPECT_FALSE(two.talk_held_at(3.9));
  EXPECT_TRUE(two.talk_held_at(4.5));
  EXPECT_FALSE(two.talk_held_at(6.0));

  // the map: "talk" alone on a key, not a press kind beside others, not a terminal key; push-to-talk
  // needs a talk button
  const auto s = parse_assist_settings("control:\n  buttons:\n    KEY_F5: talk\n  voice:\n    push_to_talk: true\n");
  EXPECT_EQ(s.control_buttons.at("KEY_F5/short"), "talk");
  EXPECT_EQ(parse_assist_settings(assist_settings_to_yaml(s)).control_buttons, s.control_buttons);
  expect_each_refused({{"control:\n  buttons:\n    BTN_TR2: {short: talk, long: status}\n", "control.buttons.BTN_TR2"},
                       {"control:\n  buttons:\n    BTN_TR2: {long: talk}\n", "control.buttons.BTN_TR2"},
                       {"control:\n  keys: {t: talk}\n", "control.keys.t"},
                       {"control:\n  buttons:\n    BTN_SOUTH: repeat\n  voice:\n    push_to_talk: true\n",
                        "control.voice.push_to_talk"}});
}

TEST(Control, ButtonsDriveTheRealPipeline) {
  TempDir dir;
  testing::ReplayWriter w(dir.path() / "seq");
  w.add_span([](double) { return testing::Scene().floor_in_third(kLeft, 60); }, 0.0, 5.0);
  const auto dev = dir.path() / "event3";
  // gamepad: B (toggle mute) at 0.3 s, A held (status) at 1.0 s, B again (unmute) at 3.2 s
  write_events(dev, {{0.0, BTN_SOUTH, 0}, {0.3, BTN_EAST, 1}, {0.4, BTN_EAST, 0}, {1.0, BTN_SOUTH, 1},
                     {1.8, BTN_SOUTH, 0}, {3.2, BTN_EAST, 1}, {3.3, BTN_EAST, 0}});
  AssistOptions o;
  o.source = "replay:" + (dir.path() / "seq").string();
  o.speech = "off";
  o.haptic = "log";
  o.realtime = true;
  o.settings = testing::cycle_settings();
  o.controls = {"evdev:" + dev.string()};
  o.events_path = (dir.path() / "e.jsonl").string();
  const auto s = run_assist(o, nullptr);
  std::vector<std::string> commands;
  std::ifstream in(o.events_path);
  std::string line;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    if (!j.contains("command")) continue;
    EXPECT_EQ(j["source"], "evdev");
    commands.push_back(j["command"]);
  }
  EXPECT_THAT(commands, ::testing::ElementsAre("mute", "status", "unmute"));
  EXPECT_GT(s.muted, 0) << "the walkable message of 0.3-3.2 s was muted";
  EXPECT_FALSE(s.messages.empty()) << "and the ones after unmute are said";
}

// Push-to-talk in the real pipeline: while the wearer holds the talk button, the sentence in
// progress stops and the next ones wait (so that the words are heard, not the system); a glass
// warning still plays. A button held past push_to_talk_max_s (stuck) stops holding them back and
// is said once.
TEST(Control, HoldingTheTalkButtonHoldsBackSentencesNotWarnings) {
  if (!voice_available()) GTEST_SKIP() << "built without pocketsphinx";
  TempDir dir;
  testing::ReplayWriter w(dir.path() / "seq");
  // a path on the left (a sentence every 2 s), a glass door for a moment at 4.4 s
  w.add_span([](double t) {
    testing::Scene sc;
    sc.floor_in_third(kLeft, 60);
    if (t >= 4.4 && t < 5.0) sc.trans(cv::Rect(0, 0, 90, 36), kTransGlassDoor);
    return sc;
  }, 0.0, 9.0);
  Pcm quiet;  // the microphone's stand-in: a quiet room, nobody speaks
  quiet.sample_rate = 16000;
  quiet.samples.resize(16000 * 9);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> noise(-40, 40);
  for (auto& v : quiet.samples) v = static_cast<int16_t>(noise(rng));
  write_wav(dir.path() / "mic.wav", quiet);
  auto run = [&](const std::vector<std::tuple<double, int, int>>& buttons, double max_s, const std::string& name) {
    const auto dev = dir.path() / (name + ".events");
    write_events(dev, buttons);
    AssistOptions o;
    o.source = "replay:" + (dir.path() / "seq").string();
    o.speech = "wav:" + (dir.path() / name).string();
    o.haptic = "log";
    o.realtime = true;
    o.settings.voice.push_to_talk = true;
    o.settings.voice.push_to_talk_max_s = max_s;
    o.controls = {"evdev:" + dev.string(), "voice:" + (dir.path() / "mic.wav").string()};
    return run_assist(o, nullptr);
  };
  // "left": a normal sentence (a walkable one that names glass is a glass warning)
  auto sentence = [](const Delivery& d) { return d.key == "walkable" && d.text == "left"; };
  {  // held from 4.1 s to 6.5 s
    const auto s = run({{0.0, BTN_SOUTH, 0}, {4.1, BTN_TR2, 1}, {6.5, BTN_TR2, 0}, {8.9, BTN_SOUTH, 0}}, 10, "held");
    int cut = 0, before = 0, after = 0, glass_held = 0;
    for (const Delivery& d : s.deliveries) {
      if (d.what == "interrupted" && d.output.value("by", "") == "talk button") {
        ++cut;
        EXPECT_NEAR(d.t, 4.1, 0.1) << d.text;
      }
      if (d.what != "started") continue;
      if (sentence(d)) {
        EXPECT_FALSE(d.t > 4.15 && d.t < 6.5) << "'" << d.text << "' started at " << d.t << " while held";
        before += d.t < 4.1;
        if (d.t >= 6.5 && d.t < 6.6) ++after;
      }
      glass_held += d.key == "transparency" && d.t > 4.15 && d.t < 6.5;
    }
    EXPECT_EQ(cut, 1) << "the sentence of 4.0 s was playing at the press";
    EXPECT_EQ(s.held_back, 1);
    EXPECT_EQ(before, 2);
    EXPECT_EQ(after, 1) << "let go, the sentence of 6.0 s comes at once";
    EXPECT_GT(glass_held, 0) << "the glass warning is not held back";
  }
  {  // stuck from 4.1 s (the device goes on: A held at 8.0 s asks for the status): held back for 2 s
     // only, said once, and in the status for as long as it lasts
    const auto s = run({{0.0, BTN_SOUTH, 0}, {4.1, BTN_TR2, 1}, {8.0, BTN_SOUTH, 1}, {8.7, BTN_SOUTH, 0}}, 2, "stuck");
    int after = 0, said = 0, status = 0;
    for (const Delivery& d : s.deliveries) {
      if (d.what != "started") continue;
      if (sentence(d)) {
        EXPECT_FALSE(d.t > 4.15 && d.t < 6.1) << "'" << d.text << "' started at " << d.t << " while held";
        after += d.t >= 6.1 && d.t < 8.5;
      }
      if (d.key == "ack" && d.text == "talk button held too long") {
        ++said;
        EXPECT_GE(d.t, 6.1);
        EXPECT_LT(d.t, 7.0);
      }
      if (d.key == "ack" && d.text.rfind("obstacle", 0) == 0) {
        ++status;
        EXPECT_THAT(d.text, ::testing::EndsWith(", talk button held too long"));
      }
    }
    EXPECT_EQ(said, 1);
    EXPECT_EQ(status, 1);
    EXPECT_EQ(after, 2) << "a stuck button does not silence the sentences: 6.0 s (at 6.1 s) and 8.0 s";
    EXPECT_EQ(s.held_back, 1) << "the sentence of 4.0 s, cut at the press";
  }
}

// Wake-word mode in the real pipeline: once the wake word is heard in an utterance under way, the
// sentences wait until it is decoded (a sentence would cut the command short: its audio is not
// listened to); then the command runs and the held sentence comes. The microphone's stand-in is a
// quiet room with "navigator search chair" from kSaidAt s.
TEST(Control, TheWakeWordHoldsBackSentencesUntilTheCommandIsHeard) {
  if (!voice_available()) GTEST_SKIP() << "built without pocketsphinx";
  ASSERT_EQ(run_command("command -v espeak-ng && command -v sox"), 0) << "the test needs espeak-ng and sox";
  TempDir dir;
  testing::ReplayWriter w(dir.path() / "seq");
  w.add_span([](double) {  // a path on the left: a sentence every 2 s
    testing::Scene sc;
    sc.floor_in_third(kLeft, 60);
    return sc;
  }, 0.0, 9.0);
  const auto said = dir.path() / "said.wav";
  std::string output;
  ASSERT_EQ(run_command("espeak-ng -v en-us+klatt -s 150 -w '" + (dir.path() / "raw.wav").string() +
                            "' 'navigator search chair' && sox -R '" + (dir.path() / "raw.wav").string() +
                            "' -r 16000 -c 1 -b 16 '" + said.string() + "' norm -3",
                        &output),
            0)
      << output;
  const std::vector<int16_t> speech = read_wav(said).samples;
  constexpr double kSaidAt = 2.9;
  Pcm mic;
  mic.sample_rate = 16000;
  mic.samples.resize(16000 * 9);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> noise(-40, 40);
  for (auto& v : mic.samples) v = static_cast<int16_t>(noise(rng));
  const size_t at = static_cast<size_t>(kSaidAt * 16000);
  for (size_t i = 0; i < speech.size() && at + i < mic.samples.size(); ++i)
    mic.samples[at + i] = static_cast<int16_t>(std::clamp(mic.samples[at + i] + speech[i], -32768, 32767));
  write_wav(dir.path() / "mic.wav", mic);
  AssistOptions o;
  o.source = "replay:" + (dir.path() / "seq").string();
  o.speech = "wav:" + (dir.path() / "out").string();
  o.realtime = true;
  o.controls = {"voice:" + (dir.path() / "mic.wav").string()};
  const AssistSummary s = run_assist(o, nullptr);
  const double said_end = kSaidAt + speech.size() / 16000.0;
  double heard_at = -1;  // the command's acknowledgement
  int during = 0, after = 0, again = 0, cut = 0;
  for (const Delivery& d : s.deliveries) {
    // the hold lasts until the pipeline has the command: its acknowledgement does not cut a
    // sentence that the end of the hold let begin
    cut += d.what == "interrupted" && d.key == "walkable" && d.t > said_end;
    if (d.what != "started") continue;
    if (d.key == "ack" && d.text == "searching chair") heard_at = d.t;
    again += d.key == "ack" && d.text == "say again";
    if (d.key != "walkable") continue;
    // the wake word is heard 0.9 s into the utterance (its lead-in, then "navigator"): from 3.6 s
    if (d.t > kSaidAt + 0.9 && d.t < said_end + 0.4) {
      ++during;
      ADD_FAILURE() << "'" << d.text << "' started at " << d.t << " s, in the command (" << kSaidAt << "-" << said_end << " s)";
    }
    after += d.t >= said_end + 0.4 && d.t < said_end + 1.5;
  }
  EXPECT_EQ(during, 0);
  std::string all;
  for (const Delivery& d : s.deliveries) all += fmt::format("\n  {:.2f} {} {} '{}'", d.t, d.what, d.key, d.text);
  EXPECT_EQ(cut, 0) << "a sentence begun at the end of the hold, cut by the command's acknowledgement:" << all;
  EXPECT_EQ(again, 0) << "the command was not cut short";
  EXPECT_GT(heard_at, said_end) << "the command ran";
  EXPECT_LT(heard_at, said_end + 1.5);
  EXPECT_GE(after, 1) << "the sentence of 4.0 s comes once the command is heard";
}

// ---------------------------------------------------------------------------------------------
TEST(Control, CommandsDriveTheRealEngineAndAreAcknowledgedAtOnce) {
  TempDir dir;
  testing::ReplayWriter w(dir.path() / "seq");
  w.add_span([](double) {
    testing::Scene sc(90, 60, 11, 3000);
    return sc.general(cv::Rect(30, 10, 30, 40), 4 /* chair */).depth(cv::Rect(30, 10, 30, 40), 2000);
  }, 0.0, 9.0);
  CommandQueue extra;  // an embedding program's queue, as a phone page would use it
  AssistOptions o;
  o.source = "replay:" + (dir.path() / "seq").string();
  o.speech = "wav:" + (dir.path() / "speech").string();
  o.haptic = "log";
  o.events_path = (dir.path() / "e.jsonl").string();
  o.extra_commands = &extra;
  o.commands = {{0.5, "search chiar"}, {1.0, "search chair"}, {4.0, "mute"}, {4.5, "status"}, {6.0, "unmute"},
                {6.5, "repeat"}, {7.0, "toggle object"}, {7.2, "louder"}};
  extra.push({0, "count chair", "web", ""});
  const auto s = run_assist(o, nullptr);
  EXPECT_EQ(s.commands, 8);
  EXPECT_EQ(s.commands_refused, 1);
  // search took effect: the chair is announced by the search function
  EXPECT_FALSE(testing::of_function(s, AssistFunction::search).empty()) << testing::texts(s);
  EXPECT_FALSE(testing::of_function(s, AssistFunction::count).empty()) << testing::texts(s);
  // acknowledgements: each at its command's time
  std::map<std::string, const Delivery*> acks;
  for (const auto& d : s.deliveries)
    if (d.key == "ack" && d.what == "started") acks[d.text] = &d;
  ASSERT_TRUE(acks.count("not understood: search chiar"));
  ASSERT_TRUE(acks.count("searching chair"));
  EXPECT_NEAR(acks["searching chair"]->t, 1.0, 1e-6) << "at once";
  ASSERT_TRUE(acks.count("")) << "mute: an earcon only";
  ASSERT_TRUE(acks.count("unmuted"));
  ASSERT_TRUE(acks.count("objects off"));
  ASSERT_TRUE(acks.count("louder"));
  bool status = false, repeated = false;
  for (const auto& [text, d] : acks) {
    status |= text.rfind("obstacle on, glass on, path on, objects on, muted, searching chair", 0) == 0;
    repeated |= text.find("chair") != std::string::npos && text.find("metre") != std::string::npos;
  }
  EXPECT_TRUE(status) << "status is said even when muted";
  EXPECT_TRUE(repeated) << "repeat says the last message again";
  const Pcm mute_ack = read_wav(acks[""]->output["audio"].get<std::string>());
  EXPECT_LT(mute_ack.duration_s(), 0.2);
  // the log: commands with their source
  std::ifstream in(o.events_path);
  std::string line;
  std::map<std::string, int> sources;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j.contains("command")) ++sources[j["source"].get<std::string>()];
  }
  EXPECT_EQ(sources["file"], 8);
  EXPECT_EQ(sources["web"], 1);
}

// A watcher like the phone page: sees every frame and event, changes settings through the queue.
class Watcher : public AssistObserver {
 public:
  void on_frame(const Frame& f, const FrameSegmentation& m, const FrameMeasures&, const std::string& last,
                const nlohmann::json& stats) override {
    ++frames;
    EXPECT_EQ(m.general.size(), f.size());
    last_stats = stats;
    last_message = last;
  }
  void on_event(const nlohmann::ordered_json& line) override { events.push_back(line); }
  void on_settings(const AssistSettings& s) override { cycles.push_back(s.cycle_walkable_s); }
  int frames = 0;
  nlohmann::json last_stats;
  std::string last_message;
  std::vector<nlohmann::ordered_json> events;
  std::vector<double> cycles;
};

TEST(Control, ObserverSeesFramesAndEventsAndSettingsChangeForTheSession) {
  TempDir dir;
  testing::ReplayWriter w(dir.path() / "seq");
  w.add_span([](double) { return testing::Scene().floor_in_third(kLeft, 60); }, 0.0, 10.0);
  CommandQueue extra;
  Watcher watcher;
  AssistOptions o;
  o.source = "replay:" + (dir.path() / "seq").string();
  o.speech = "off";
  o.haptic = "log";
  o.settings = testing::cycle_settings();
  o.extra_commands = &extra;
  o.observer = &watcher;
  o.commands = {{4.0, "repeat"}};
  // settings for the session: a bad value is refused with its reason, a good one applies at once
  AssistSettings faster = o.settings;
  faster.cycle_walkable_s = 1.0;
  extra.push({0, "settings", "web", "cycles: {walkable: -1}\n"});
  extra.push({0, "settings", "web", assist_settings_to_yaml(faster)});
  const auto s = run_assist(o, nullptr);
  EXPECT_EQ(watcher.frames, 100);
  EXPECT_EQ(watcher.last_message, "left");
  EXPECT_GT(watcher.last_stats["fps"].get<double>(), 5.0);
  ASSERT_EQ(watcher.cycles.size(), 3u);  // the start, the change, and after the repeat command
  EXPECT_DOUBLE_EQ(watcher.cycles[1], 1.0);
  // walkable now every second: about ten "left" messages in 10 s instead of five
  EXPECT_GE(testing::of_function(s, AssistFunction::walkable).size(), 8u) << testing::texts(s);
  int refused = 0, messages = 0, session = 0, summary = 0;
  for (const auto& e : watcher.events) {
    if (e.contains("refused")) {
      ++refused;
      EXPECT_THAT(e["refused"].get<std::string>(), HasSubstr("cycles.walkable"));
    }
    messages += e.contains("function");
    session += e.contains("session");
    summary += e.contains("summary");
  }
  EXPECT_EQ(refused, 1);
  EXPECT_EQ(messages, static_cast<int>(s.messages.size()));
  EXPECT_EQ(session, 1);
  EXPECT_EQ(summary, 1);
}

TEST(Control, BadControlSpecIsAClearError) {
  EXPECT_THROW(make_control_input("joystick", AssistSettings{}), Error);
  // through a live pipeline (capture thread, watchdog and feedback worker running): an error, not a crash
  TempDir dir;
  testing::ReplayWriter w(dir.path() / "seq");
  w.add_many(testing::Scene(), 5);
  AssistOptions o;
  o.source = "replay:" + (dir.path() / "seq").string();
  o.speech = "off";
  o.haptic = "log";
  o.realtime = true;
  o.controls = {"stdin", "joystick"};
  EXPECT_THROW(run_assist(o, nullptr), Error);
  // push-to-talk without the talk button's device: the voice would never listen
  o.controls = {"voice:" + (dir.path() / "none.wav").string()};
  o.settings.voice.push_to_talk = true;
  try {
    run_assist(o, nullptr);
    FAIL() << "push-to-talk ran without a talk button";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("push_to_talk"));
    EXPECT_THAT(e.what(), HasSubstr("evdev"));
  }
  try {
    make_control_input("evdev:", AssistSettings{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("--control"));
  }
}

}  // namespace
}  // namespace t4t
