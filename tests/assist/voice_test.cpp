// Voice commands: espeak-ng speaks, pocketsphinx listens. Commands after the wake word are
// recognised; talk, and commands without the wake word, give none; safety-off commands wait for
// "yes"; audio while the system speaks is ignored; the WAV input runs against the clock.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "t4t/assist/feedback.h"
#include "t4t/assist/voice.h"
#include "t4t/core/error.h"
#include "t4t/core/fs.h"
#include "test_util.h"

namespace t4t {
namespace {

class VoiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!voice_available()) GTEST_SKIP() << "built without pocketsphinx";
    ASSERT_EQ(run_command("command -v espeak-ng && command -v sox"), 0) << "the tests need espeak-ng and sox";
  }
  // `text` spoken by espeak-ng's Klatt voice, 16 kHz mono. sox in its repeatable mode (-R: its dither
  // seeded), so that a test decodes the same audio every run (without it a sentence near a
  // threshold flipped between runs).
  std::vector<int16_t> speak(const std::string& text, int rate = 150) {
    const auto raw = dir_.path() / "raw.wav", out = dir_.path() / "out.wav";
    std::string output;
    const int rc = run_command("espeak-ng -v en-us+klatt -s " + std::to_string(rate) + " -w '" + raw.string() + "' '" +
                                   text + "' && sox -R '" + raw.string() + "' -r 16000 -c 1 -b 16 '" + out.string() +
                                   "' norm -3",
                               &output);
    EXPECT_EQ(rc, 0) << output;
    return read_wav(out).samples;
  }
  // `audio` as a 16 kHz WAV file in the test's folder.
  std::filesystem::path write_recording(const std::vector<int16_t>& audio, const std::string& name) {
    Pcm pcm;
    pcm.sample_rate = 16000;
    pcm.samples = audio;
    const auto wav = dir_.path() / name;
    write_wav(wav, pcm);
    return wav;
  }
  static std::vector<int16_t> silence(double s) { return std::vector<int16_t>(static_cast<size_t>(s * 16000), 0); }
  // Utterances with 1.5 s of silence around each.
  std::vector<int16_t> stream(const std::vector<std::string>& texts) {
    std::vector<int16_t> out = silence(1.0);
    for (const auto& t : texts) {
      const auto s = speak(t);
      out.insert(out.end(), s.begin(), s.end());
      const auto gap = silence(1.5);
      out.insert(out.end(), gap.begin(), gap.end());
    }
    return out;
  }
  // The recogniser's decisions over `audio`, but for "addressed" (the wake word heard in an
  // utterance under way: TheWakeWordMarksTheUtteranceAsAddressedUntilItIsDecoded).
  static std::vector<VoiceEvent> run(VoiceRecognizer& rec, const std::vector<int16_t>& audio,
                                     const std::function<bool(double)>& ignore = nullptr) {
    std::vector<VoiceEvent> out;
    auto keep = [&out](const std::vector<VoiceEvent>& events) {
      for (const auto& e : events)
        if (e.decision != "addressed") out.push_back(e);
    };
    for (size_t i = 0; i < audio.size(); i += 1600)
      keep(rec.feed(audio.data() + i, std::min<size_t>(1600, audio.size() - i), i / 16000.0, ignore));
    keep(rec.finish(audio.size() / 16000.0));
    return out;
  }
  static std::vector<std::string> commands(const std::vector<VoiceEvent>& events) {
    std::vector<std::string> out;
    for (const auto& e : events)
      if (!e.command.empty()) out.push_back(e.command);
    return out;
  }
  static std::vector<std::string> prompts(const std::vector<VoiceEvent>& events) {
    std::vector<std::string> out;
    for (const auto& e : events)
      if (!e.say.empty()) out.push_back(e.say);
    return out;
  }
  TempDir dir_;
};

TEST_F(VoiceTest, GrammarHasTheEngineClassesAndWords) {
  VoiceRecognizer rec{VoiceSettings{}};
  const std::string g = rec.grammar();
  for (const char* w : {"navigator", "unmute", "walkable", "water bottle", "chair", "bookcase", "search off"})
    EXPECT_NE(g.find(w), std::string::npos) << w << "\n" << g;
  EXPECT_EQ(g.find("glass door"), std::string::npos) << "glass door is no object class (search would be refused)";
}

// The voice input's own pronunciations are one file, configs/voice_pronunciations.dict, compiled in
// and read by scripts/voice_enroll.sh: the decoder's dictionary has each of its lines, in place of
// the model dictionary's entries of those words; control.voice.pronunciations comes on top.
TEST_F(VoiceTest, OwnPronunciationsComeFromTheirFile) {
  std::ifstream in(std::filesystem::path(T4T_SOURCE_DIR) / "configs" / "voice_pronunciations.dict");
  ASSERT_TRUE(in.good());
  std::vector<std::string> lines;
  std::set<std::string> words;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(";;;", 0) == 0 || line.empty()) continue;
    lines.push_back(line);
    words.insert(line.substr(0, std::min(line.find('('), line.find(' '))));
  }
  ASSERT_GE(lines.size(), 3u);
  VoiceRecognizer rec{VoiceSettings{}};
  const std::string dict = "\n" + rec.dictionary();
  for (const auto& line : lines) EXPECT_NE(dict.find("\n" + line + "\n"), std::string::npos) << line;
  std::istringstream got(rec.dictionary());
  for (std::string line; std::getline(got, line);) {
    const std::string w = line.substr(0, std::min(line.find('('), line.find(' ')));
    if (words.count(w)) EXPECT_NE(std::find(lines.begin(), lines.end(), line), lines.end()) << "the model's own: " << line;
  }
  VoiceSettings mine;
  mine.pronunciations["navigator"] = "N AE V IY G EY T ER";
  VoiceRecognizer rec2{mine};
  EXPECT_NE(rec2.dictionary().find("navigator N AE V IY G EY T ER\n"), std::string::npos);
  EXPECT_EQ(rec2.dictionary().find("navigator(2)"), std::string::npos) << "the setting replaces the file's forms";
}

TEST_F(VoiceTest, RecognisesCommandsAfterTheWakeWord) {
  VoiceRecognizer rec{VoiceSettings{}};
  const auto events =
      run(rec, stream({"navigator search chair", "navigator on obstacles", "navigator count water bottle", "navigator louder"}));
  EXPECT_EQ(commands(events), (std::vector<std::string>{"search chair", "on obstacle", "count water bottle", "louder"}));
}

TEST_F(VoiceTest, TalkAndCommandsWithoutTheWakeWordGiveNothing) {
  VoiceRecognizer rec{VoiceSettings{}};
  const auto events = run(rec, stream({"the weather was nice so we walked to the market", "search chair",
                                       "turn off the light please", "the navigator on the ship checked the map"}));
  EXPECT_TRUE(commands(events).empty()) << commands(events).front();
  for (const auto& e : events) EXPECT_TRUE(e.asked.empty()) << e.heard;
}

// Talk with the wake word and command words inside it: the grammar can only take the rest of the
// sentence as silence or noise, which free phones fit far better: stray speech, ignored, whatever
// the confidence thresholds. A command said on its own has none, and a command that runs on into
// more talk is talk too.
TEST_F(VoiceTest, SpeechAroundTheWordsIsTalkNotACommand) {
  VoiceSettings open;  // every other measure open: the stray speech alone decides here
  open.wake_threshold = open.command_threshold = open.noisy_wake_threshold = open.noisy_command_threshold = -50;
  open.margin_threshold = open.noisy_margin_threshold = 0;
  VoiceRecognizer rec{open};
  const auto events = run(rec, stream({"the navigator on the ship checked the map twice", "navigator search chair",
                                       "navigator count chair and then tell me what the weather is like today"}),
                          nullptr);
  std::vector<VoiceEvent> heard;
  for (const auto& e : events)
    if (!e.heard.empty()) heard.push_back(e);
  ASSERT_EQ(heard.size(), 3u) << ::testing::PrintToString(commands(events));
  EXPECT_GE(heard[0].stray_speech_s, open.stray_speech_s) << heard[0].heard;
  EXPECT_EQ(heard[0].decision, "ignored") << heard[0].heard;
  EXPECT_LT(heard[1].stray_speech_s, 0.1) << heard[1].heard;
  EXPECT_EQ(heard[1].command, "search chair");
  EXPECT_GE(heard[2].stray_speech_s, open.stray_speech_s) << heard[2].heard;
  EXPECT_EQ(heard[2].decision, "ignored") << heard[2].heard;
  EXPECT_EQ(commands(events), std::vector<std::string>{"search chair"});
  // with the limit raised past it, the first sentence is taken for what it resembles
  VoiceSettings loose = open;
  loose.stray_speech_s = 10;
  VoiceRecognizer rec2{loose};
  EXPECT_GE(commands(run(rec2, stream({"the navigator on the ship checked the map twice"}))).size(), 1u);
}

TEST_F(VoiceTest, SafetyOffWaitsForYes) {
  VoiceRecognizer rec{VoiceSettings{}};
  const auto events = run(rec, stream({"navigator off glass", "yes"}));
  EXPECT_EQ(prompts(events), (std::vector<std::string>{"glass warnings off? say yes"}));
  EXPECT_EQ(commands(events), (std::vector<std::string>{"off transparency"}));
}

TEST_F(VoiceTest, SafetyOffCancelledByNoOrTimeout) {
  VoiceSettings s;
  s.confirm_timeout_s = 2.0;
  s.command_threshold = -8.0;  // the flow is tested here, not the confidence
  VoiceRecognizer rec{s};
  auto audio = stream({"navigator off obstacles", "no", "navigator mute"});
  const auto gap = silence(3.0);  // the second question times out
  audio.insert(audio.end(), gap.begin(), gap.end());
  const auto events = run(rec, audio);
  EXPECT_TRUE(commands(events).empty()) << commands(events).front();  // nothing runs without "yes"
  const auto p = prompts(events);
  ASSERT_GE(p.size(), 3u);
  EXPECT_EQ(p[0], "obstacle warnings off? say yes");
  EXPECT_EQ(p[1], "cancelled");
  // "navigator mute": asked back and cancelled by the timeout, or (under a loaded machine the score
  // of this utterance sits at the threshold) "say again" — either way nothing is executed
  const std::vector<std::string> rest(p.begin() + 2, p.end());
  EXPECT_TRUE(rest == (std::vector<std::string>{"mute? say yes", "cancelled"}) ||
              rest == (std::vector<std::string>{"say again"}))
      << ::testing::PrintToString(rest);
}

TEST_F(VoiceTest, AudioWhileTheSystemSpeaksIsIgnored) {
  VoiceRecognizer rec{VoiceSettings{}};
  const auto audio = stream({"navigator search chair"});
  const auto events = run(rec, audio, [](double t) { return t > 0.5 && t < 3.5; });
  EXPECT_TRUE(commands(events).empty()) << commands(events).front();
  EXPECT_TRUE(prompts(events).empty()) << prompts(events).front();
}

// Wake-word mode, the system starting to speak in the middle of an utterance (its frames are not
// listened to): one that began with the wake word is asked again, never executed (what came
// before the cut may be half of a command); talk cut the same way gives nothing, also talk with the
// wake word in it.
TEST_F(VoiceTest, AnUtteranceTheSystemSpeaksOverIsAskedAgainWhenItWasAddressed) {
  VoiceSettings settings;
  // the system speaks for a second from `fraction` of the speech's length, or (fraction > 1) that
  // many seconds after its last sound less one
  auto cut_at = [&](const std::string& text, double fraction) {
    VoiceRecognizer rec{settings};
    const auto said = speak(text);
    const auto last = std::find_if(said.rbegin(), said.rend(), [](int16_t v) { return std::abs(v) > 300; });
    const double spoken = (said.rend() - last) / 16000.0;
    const double from = 1.0 + (fraction <= 1 ? fraction * spoken : spoken + fraction - 1);  // speech from 1.0 s
    return run(rec, stream({text}), [from](double t) { return t >= from && t < from + 1.0; });
  };
  for (const char* command : {"navigator search chair", "navigator count water bottle", "navigator mute"}) {
    // in the command, and in the pause after it, before its end is heard (0.4 s of pause)
    for (double fraction : {0.7, 1.15}) {
      const auto events = cut_at(command, fraction);
      EXPECT_TRUE(commands(events).empty()) << command << " at " << fraction << ": " << commands(events).front();
      EXPECT_EQ(prompts(events), std::vector<std::string>{"say again"}) << command << " at " << fraction;
      const auto it = std::find_if(events.begin(), events.end(), [](const VoiceEvent& e) { return !e.say.empty(); });
      if (it == events.end()) continue;
      EXPECT_EQ(it->decision, "interrupted");
      EXPECT_GE(it->wake_confidence, settings.wake_threshold);
      EXPECT_THAT(it->heard, ::testing::StartsWith("navigator"));
    }
  }
  for (const char* talk : {"please pass me the salt and the pepper", "the navigator on the ship checked the map"}) {
    const auto events = cut_at(talk, 0.6);
    EXPECT_TRUE(prompts(events).empty()) << talk << ": " << prompts(events).front();
    EXPECT_TRUE(commands(events).empty()) << talk;
  }
}

// A question waits ("glass warnings off? say yes"): the answer needs no wake word, so any utterance
// in its time holds the sentences from its start; one the system speaks over is asked again, and
// the question waits on (it is cancelled when its time is up, never taken as a yes).
TEST_F(VoiceTest, AnAnswerTheSystemSpeaksOverIsAskedAgain) {
  const double question = speak("navigator off glass").size() / 16000.0;
  const double answer_at = 1.0 + question + 1.5;  // stream(): 1 s, the command, 1.5 s, the answer
  {
    VoiceRecognizer rec{VoiceSettings{}};
    const auto events = run(rec, stream({"navigator off glass", "yes"}),
                            [answer_at](double t) { return t >= answer_at + 0.2 && t < answer_at + 1.2; });
    EXPECT_TRUE(commands(events).empty()) << commands(events).front();
    EXPECT_EQ(prompts(events), (std::vector<std::string>{"glass warnings off? say yes", "say again", "cancelled"}));
  }
  VoiceRecognizer rec{VoiceSettings{}};
  std::vector<int16_t> audio = stream({"navigator off glass", "yes"});
  bool held = false;
  for (size_t i = 0; i < audio.size(); i += 1600) {
    rec.feed(audio.data() + i, std::min<size_t>(1600, audio.size() - i), i / 16000.0);
    const double t = (i + 1600) / 16000.0;
    if (t > answer_at && t < answer_at + 0.3) held = held || rec.addressed();
  }
  EXPECT_TRUE(held) << "the answer is addressed to us from its start";
}

// Wake-word mode: while an utterance goes on, once the wake word is heard in it, addressed() says
// so until the utterance is decoded (the feedback's sentences wait meanwhile). Talk never is, nor
// talk with the wake word after other words.
TEST_F(VoiceTest, TheWakeWordMarksTheUtteranceAsAddressedUntilItIsDecoded) {
  auto addressed_spans = [&](const std::vector<int16_t>& audio, std::vector<VoiceEvent>* events) {
    VoiceRecognizer rec{VoiceSettings{}};
    std::vector<std::pair<double, double>> spans;  // [first, last] times addressed() was true after a feed
    for (size_t i = 0; i < audio.size(); i += 1600) {
      auto e = rec.feed(audio.data() + i, std::min<size_t>(1600, audio.size() - i), i / 16000.0);
      events->insert(events->end(), e.begin(), e.end());
      const double t = (i + 1600) / 16000.0;
      if (rec.addressed()) {
        if (spans.empty() || spans.back().second < t - 0.15) spans.emplace_back(t, t);
        spans.back().second = t;
      }
    }
    auto e = rec.finish(audio.size() / 16000.0);
    events->insert(events->end(), e.begin(), e.end());
    EXPECT_FALSE(rec.addressed());
    return spans;
  };
  const double spoken = speak("navigator search chair").size() / 16000.0;
  std::vector<VoiceEvent> events;
  const auto spans = addressed_spans(stream({"navigator search chair", "please pass me the salt and the pepper",
                                             "the navigator on the ship checked the map"}),
                                     &events);
  ASSERT_EQ(spans.size(), 1u) << "only the command is addressed to us";
  EXPECT_GE(spans[0].first, 1.0 + 0.6) << "not before the wake word is said";
  EXPECT_LE(spans[0].first, 1.0 + 1.5) << "from the wake word on (the speech starts at 1.0 s)";
  EXPECT_GE(spans[0].second, 1.0 + spoken) << "to the end of the command";
  EXPECT_EQ(commands(events), std::vector<std::string>{"search chair"});
  const auto addressed = std::find_if(events.begin(), events.end(), [](const VoiceEvent& e) { return e.decision == "addressed"; });
  const auto command = std::find_if(events.begin(), events.end(), [](const VoiceEvent& e) { return !e.command.empty(); });
  ASSERT_NE(addressed, events.end());
  EXPECT_LT(addressed, command);
  EXPECT_TRUE(addressed->say.empty() && addressed->command.empty()) << "nothing said, nothing done";
  EXPECT_NEAR(addressed->t, spans[0].first, 0.11);
  EXPECT_LE(spans[0].second, command->t + 0.11) << "let go once the command is decoded";
  EXPECT_EQ(std::count_if(events.begin(), events.end(), [](const VoiceEvent& e) { return e.decision == "addressed"; }), 1);
}

// A decision is the utterance's alone: the same command, cut the same way, gives the very same
// confidences and margin after other utterances (talk and commands, with the wake-word searches
// they bring) as first thing. pocketsphinx's dither and noise statistics otherwise carry over from
// one decode to the next (a search more changed 1-3% of the decisions in voice_accuracy.sh).
TEST_F(VoiceTest, ADecisionDoesNotHangOnWhatWasDecodedBefore) {
  // each piece padded to whole 10 ms frames, so that the command's frames are the same in both
  auto frames = [](std::vector<int16_t> v) {
    v.resize((v.size() + 159) / 160 * 160, 0);
    return v;
  };
  const auto command = frames(speak("navigator search chair"));
  auto append = [](std::vector<int16_t>& to, const std::vector<int16_t>& v) { to.insert(to.end(), v.begin(), v.end()); };
  std::vector<int16_t> alone = silence(1.0), after = silence(1.0);
  append(alone, command);
  append(alone, silence(1.5));
  for (const char* before : {"navigator status", "please pass me the salt and the pepper", "navigator louder"}) {
    append(after, frames(speak(before)));
    append(after, silence(1.5));
  }
  append(after, command);
  append(after, silence(1.5));
  VoiceRecognizer first{VoiceSettings{}}, later{VoiceSettings{}};
  const auto a = run(first, alone), b = run(later, after);
  ASSERT_EQ(commands(a), std::vector<std::string>{"search chair"});
  ASSERT_EQ(commands(b), (std::vector<std::string>{"status", "louder", "search chair"}));
  const VoiceEvent& x = a.back();
  const VoiceEvent& y = b.back();
  EXPECT_EQ(x.heard, y.heard);
  EXPECT_NEAR(y.t - y.start, x.t - x.start, 1e-9) << "cut the same way";
  EXPECT_EQ(x.wake_confidence, y.wake_confidence);
  EXPECT_EQ(x.command_confidence, y.command_confidence);
  EXPECT_EQ(x.margin, y.margin);
}

TEST_F(VoiceTest, WavInputRunsInRealTimeOnTheQueue) {
  const auto audio = stream({"navigator status"});
  const auto wav = write_recording(audio, "status.wav");
  VoiceSettings s;
  s.command_threshold = -8.0;  // the clock is tested here, not the confidence
  auto input = make_voice_input(wav.string(), s);
  CommandQueue queue;
  const auto t0 = std::chrono::steady_clock::now();
  auto clock = [t0] { return 100.0 + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  input->start(queue, clock);
  const double duration = audio.size() / 16000.0;
  std::vector<ControlCommand> got;
  while (clock() < 100.0 + duration + 2.0 && got.empty()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    got = queue.drain();
  }
  input->stop();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].command, "status");
  EXPECT_EQ(got[0].source, "voice");
  // the utterance ends about 1.5 s before the end of the file: it cannot be heard before then
  EXPECT_GE(got[0].t, 100.0 + duration - 1.5);
}

// Push-to-talk: no wake word; only what is said while the talk button is held counts. The button
// reaches the voice input through the queue (an input device's "talk" button sets it there), on
// the pipeline's clock; `t4t listen --presses` gives a recording's presses the same way.
TEST_F(VoiceTest, PushToTalkListensOnlyWhileTheButtonIsHeld) {
  std::vector<int16_t> audio = silence(1.0);
  std::vector<std::pair<double, double>> spans;  // each utterance's start and end, seconds
  for (const char* text : {"search chair", "the weather was nice so we walked to the market", "count", "louder"}) {
    const auto s = speak(text);
    spans.emplace_back(audio.size() / 16000.0, (audio.size() + s.size()) / 16000.0);
    audio.insert(audio.end(), s.begin(), s.end());
    const auto gap = silence(1.5);
    audio.insert(audio.end(), gap.begin(), gap.end());
  }
  const auto wav = write_recording(audio, "ptt.wav");
  VoiceSettings s;
  s.push_to_talk = true;
  // held around "search chair", the talk and "count"; "louder" is said with the button up
  // (given out of order, one twice, overlapping: the same presses)
  const std::vector<std::pair<double, double>> presses = {{spans[2].first - 0.3, spans[2].second + 0.4},
                                                          {spans[0].first - 0.3, spans[0].second + 0.4},
                                                          {spans[1].first - 0.3, spans[1].second + 0.4},
                                                          {spans[0].first, spans[0].second}};
  std::vector<std::string> heard;
  for (const auto& e : listen_wav(wav.string(), s, presses))
    if (!e.command.empty()) heard.push_back(e.command);
  EXPECT_EQ(heard, (std::vector<std::string>{"search chair", "count"}));

  // live: the microphone's stand-in in real time, the button on the queue
  auto input = make_voice_input(wav.string(), s);
  CommandQueue queue;
  const auto t0 = std::chrono::steady_clock::now();
  auto clock = [t0] { return 100.0 + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  queue.set_talk(100.0 + spans[2].first - 0.3, true);  // "count" only
  queue.set_talk(100.0 + spans[2].second + 0.4, false);
  input->start(queue, clock);
  const double duration = audio.size() / 16000.0;
  std::vector<ControlCommand> got;
  while (clock() < 100.0 + duration + 1.0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    for (auto& c : queue.drain()) got.push_back(c);
  }
  input->stop();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].command, "count");
  EXPECT_EQ(got[0].source, "voice");
  EXPECT_GE(got[0].t, 100.0 + spans[2].second + 0.4);  // decoded when the button is let go
  EXPECT_LT(got[0].t, 100.0 + spans[3].first);
}

// The system speaking over a held button: before any speech the press starts again when it is done;
// over speech, the rest of the press is not listened to and its release is answered "say again"
// (the rest alone could be another command: "un|mute" would be "mute").
TEST_F(VoiceTest, PushToTalkSpokenOverIsAskedAgain) {
  VoiceSettings s;
  s.push_to_talk = true;
  std::vector<int16_t> audio = silence(1.0);
  const auto words = speak("search chair");
  const double start = audio.size() / 16000.0, end = start + words.size() / 16000.0;
  audio.insert(audio.end(), words.begin(), words.end());
  const auto gap = silence(1.5);
  audio.insert(audio.end(), gap.begin(), gap.end());
  auto held = [&](double t) { return t >= start - 0.6 && t < end + 0.4; };
  {  // the system speaks in the middle of the words
    VoiceRecognizer rec(s);
    rec.set_talk_source(held);
    const auto events = run(rec, audio, [&](double t) { return t >= start + 0.3 && t < start + 0.5; });
    EXPECT_TRUE(commands(events).empty()) << commands(events).front();
    EXPECT_EQ(prompts(events), std::vector<std::string>{"say again"});
  }
  {  // it speaks just after the press, before the words: heard once it is done
    VoiceRecognizer rec(s);
    rec.set_talk_source(held);
    const auto events = run(rec, audio, [&](double t) { return t >= start - 0.6 && t < start - 0.3; });
    EXPECT_EQ(commands(events), std::vector<std::string>{"search chair"});
    EXPECT_TRUE(prompts(events).empty()) << prompts(events).front();
  }
}

// A talk button held past push_to_talk_max_s (stuck, or squeezed by the grip) is no command: said
// once, its audio dropped (it would grow without end), nothing listened to until it is let go;
// the next press is heard as ever.
TEST_F(VoiceTest, PushToTalkHeldTooLongIsSaidOnceAndNotDecoded) {
  VoiceSettings s;
  s.push_to_talk = true;
  s.push_to_talk_max_s = 3;
  std::vector<int16_t> audio = silence(1.0);
  for (const char* text : {"search chair", "count"}) {
    const auto w = speak(text);
    audio.insert(audio.end(), w.begin(), w.end());
    const auto gap = silence(4.0);
    audio.insert(audio.end(), gap.begin(), gap.end());
  }
  const double first_end = 1.0 + speak("search chair").size() / 16000.0;
  const double count_start = first_end + 4.0, count_end = count_start + speak("count").size() / 16000.0;
  ASSERT_GT(count_start - 0.5, 0.5 + s.push_to_talk_max_s + 0.5);
  // held from 0.5 s over "search chair" and the pause (past the limit), then a press around "count"
  auto held = [&](double t) { return (t >= 0.5 && t < count_start - 0.5) || (t >= count_start - 0.3 && t < count_end + 0.4); };
  VoiceRecognizer rec(s);
  rec.set_talk_source(held);
  const auto events = run(rec, audio);
  EXPECT_EQ(commands(events), std::vector<std::string>{"count"});
  ASSERT_EQ(prompts(events), std::vector<std::string>{"talk button held too long"});
  for (const auto& e : events) {
    if (e.decision != "too_long") continue;
    EXPECT_NEAR(e.t, 0.5 + s.push_to_talk_max_s, 0.02) << "at the limit, not at the release";
    EXPECT_NEAR(e.start, 0.5, 0.02);
  }
  // the limit is a setting with a range
  EXPECT_EQ(parse_assist_settings("control:\n  voice:\n    push_to_talk_max_s: 6\n").voice.push_to_talk_max_s, 6);
  for (const char* bad : {"1", "61", ".nan"}) {
    try {
      parse_assist_settings(std::string("control:\n  voice:\n    push_to_talk_max_s: ") + bad + "\n", "cfg.yaml");
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("control.voice.push_to_talk_max_s"), std::string::npos) << e.what();
    }
  }
}

// A press over digital silence (a muted or dead microphone) is said, not taken for nothing said; a
// working microphone's own quiet noise, or a tap of the button, gives nothing.
TEST_F(VoiceTest, PushToTalkOverADeadMicrophoneIsSaid) {
  VoiceSettings s;
  s.push_to_talk = true;
  std::vector<int16_t> room(16000 * 3);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> noise(-40, 40);
  for (auto& v : room) v = static_cast<int16_t>(noise(rng));
  struct Case {
    std::vector<int16_t> audio;
    double up;
    std::vector<std::string> said;
  };
  for (const Case& c : {Case{silence(3.0), 1.5, {"microphone silent"}}, Case{room, 1.5, {}},
                        Case{silence(3.0), 0.8, {}}}) {  // a tap: 0.3 s
    VoiceRecognizer rec(s);
    rec.set_talk_source([&c](double t) { return t >= 0.5 && t < c.up; });
    const auto events = run(rec, c.audio);
    EXPECT_TRUE(commands(events).empty());
    EXPECT_EQ(prompts(events), c.said) << "held to " << c.up;
    for (const auto& e : events)
      if (e.decision == "no_sound") EXPECT_NEAR(e.t, 1.5, 0.02) << "at the release";
  }
}

TEST_F(VoiceTest, ACommandNeedsItsMarginOverTheNextOne) {
  const auto audio = stream({"navigator search chair"});
  VoiceRecognizer rec{VoiceSettings{}};
  const auto events = run(rec, audio);
  ASSERT_EQ(commands(events), std::vector<std::string>{"search chair"});
  const double margin = events.front().margin;
  EXPECT_GT(margin, VoiceSettings{}.margin_threshold);
  EXPECT_GT(events.front().snr_db, VoiceSettings{}.noisy_below_snr_db);  // silence around it: not noisy
  // the same utterance, asked for more margin than it has: "say again", nothing executed
  VoiceSettings strict;
  strict.margin_threshold = strict.noisy_margin_threshold = margin + 1;
  VoiceRecognizer rec2{strict};
  const auto again = run(rec2, audio);
  EXPECT_TRUE(commands(again).empty()) << commands(again).front();
  EXPECT_EQ(prompts(again), std::vector<std::string>{"say again"});
  // and an utterance in noise needs noisy_margin_threshold
  VoiceSettings noisy;
  noisy.noisy_below_snr_db = 100;  // everything counts as noisy
  noisy.noisy_margin_threshold = margin + 1;
  VoiceRecognizer rec3{noisy};
  EXPECT_TRUE(commands(run(rec3, audio)).empty());
}

TEST_F(VoiceTest, UtterancesEndInBabble) {
  // three other talkers, looped under two commands 2 s apart at 10 dB SNR: each command is its own
  // utterance (babble never falls to the noise floor, so a floor-only detector ran them together)
  const auto b = dir_.path() / "b";
  std::string output;
  const std::string text = "the train was late because of the snow and we waited on the platform for an hour";
  ASSERT_EQ(run_command("espeak-ng -v en-gb -s 160 -w '" + b.string() + "1.wav' '" + text + "' && espeak-ng -v en-us+f3 "
                        "-s 150 -w '" + b.string() + "2.wav' 'she bought fresh bread and a bottle of milk at the market "
                        "on the corner' && espeak-ng -v en-us+m3 -s 170 -w '" + b.string() + "3.wav' 'have you seen "
                        "the new film at the cinema my brother is coming to visit us next weekend' && sox -R -m '" +
                        b.string() + "1.wav' '" + b.string() + "2.wav' '" + b.string() + "3.wav' -r 16000 -c 1 -b 16 '" +
                        b.string() + ".wav' norm -6 repeat 3",
                        &output), 0) << output;
  const auto babble = read_wav(b.string() + ".wav").samples;
  const auto speech = stream({"navigator search chair", "navigator louder"});
  ASSERT_GE(babble.size(), speech.size());
  double ps = 0, pb = 0;
  for (size_t i = 0; i < speech.size(); ++i) ps += double(speech[i]) * speech[i], pb += double(babble[i]) * babble[i];
  const double speech_share = 0.35;  // of the stream's samples are speech (the rest: silence)
  const double gain = std::sqrt(ps / speech_share / pb) / std::pow(10.0, 10.0 / 20);
  std::vector<int16_t> mixed(speech.size());
  for (size_t i = 0; i < speech.size(); ++i)
    mixed[i] = static_cast<int16_t>(std::clamp(speech[i] + gain * babble[i], -32768.0, 32767.0));
  VoiceRecognizer rec{VoiceSettings{}};
  const auto events = run(rec, mixed);
  // where the second command starts: after the first one and the 1.5 s gap
  const double second = 1.0 + speak("navigator search chair").size() / 16000.0 + 1.5;
  int first_ended = 0, second_heard = 0;
  for (const auto& e : events) {
    if (e.heard.empty()) continue;
    if (e.start < 1.5 && e.t < second + 0.2) ++first_ended;
    if (e.start > second - 1.0 && e.t < second + 3.0) ++second_heard;
  }
  EXPECT_EQ(first_ended, 1) << "the first command's utterance ran into the second";
  EXPECT_EQ(second_heard, 1);
}

// `audio` with white noise at `snr_db` under its speech (the speech power taken over its non-silent samples).
std::vector<int16_t> with_white_noise(const std::vector<int16_t>& audio, double snr_db, unsigned seed) {
  double ps = 0;
  size_t n = 0;
  for (int16_t x : audio)
    if (x != 0) ps += double(x) * x, ++n;
  const double rms = std::sqrt(ps / std::max<size_t>(n, 1)) / std::pow(10.0, snr_db / 20);
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, rms);
  std::vector<int16_t> out(audio.size());
  for (size_t i = 0; i < audio.size(); ++i) out[i] = static_cast<int16_t>(std::clamp(audio[i] + g(rng), -32768.0, 32767.0));
  return out;
}

TEST_F(VoiceTest, NoisyUtterancesAreDenoisedAndDecodedTwice) {
  // white noise at 10 dB: each utterance is noisy, decoded after noise suppression twice, and the
  // commands are heard (decoded as they are, about 45% of such commands passed: docs/assist.md)
  const std::vector<std::string> said = {"navigator search chair", "navigator louder", "navigator count water bottle",
                                         "navigator on obstacles", "navigator status", "navigator search door"};
  const auto audio = with_white_noise(stream(said), 10, 7);
  VoiceSettings s;
  VoiceRecognizer rec{s};
  const auto events = run(rec, audio);
  int right = 0, wrong = 0;
  const std::vector<std::string> expected = {"search chair", "louder", "count water bottle", "on obstacle", "status",
                                             "search door"};
  for (const auto& e : events) {
    EXPECT_LT(e.snr_db, s.noisy_below_snr_db) << e.heard;
    EXPECT_FALSE(e.second_heard.empty()) << "not decoded twice: " << e.heard;
    if (e.command.empty()) continue;
    if (std::find(expected.begin(), expected.end(), e.command) != expected.end()) ++right;
    else ++wrong;
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_GE(right, 5) << ::testing::PrintToString(commands(events));
  // without noise suppression: one decode, nothing in second_heard
  s.denoise = false;
  VoiceRecognizer once{s};
  for (const auto& e : run(once, audio)) EXPECT_TRUE(e.second_heard.empty()) << e.second_heard;
}

TEST_F(VoiceTest, BothDenoisedDecodesMustHearTheCommand) {
  // in strong noise the two decodes often disagree: none of those may give a command
  const auto clean = stream({"navigator search chair", "navigator louder", "navigator search door", "navigator count cup",
                             "navigator off walkable", "navigator repeat"});
  VoiceSettings s;
  s.noisy_wake_threshold = s.noisy_command_threshold = -50;  // the agreement is tested here, not the confidence
  s.noisy_margin_threshold = 0;
  int heard = 0, disagreed = 0;
  for (const double snr : {2.0, 4.0, 6.0}) {
    VoiceRecognizer rec{s};
    for (const auto& e : run(rec, with_white_noise(clean, snr, 11))) {
      ++heard;
      const auto a = e.heard, b = e.second_heard;
      if (a == b) continue;
      ++disagreed;
      // "navigator on obstacles" and "navigator on obstacle" are one command; others differ
      if (a.rfind("navigator on obstacle", 0) == 0 && b.rfind("navigator on obstacle", 0) == 0) continue;
      EXPECT_TRUE(e.command.empty()) << snr << " dB: " << a << " / " << b << " gave " << e.command;
      EXPECT_TRUE(e.asked.empty()) << snr << " dB: " << a << " / " << b;
    }
  }
  EXPECT_GT(disagreed, 0) << "no disagreement in " << heard << " utterances: the test shows nothing";
}

TEST_F(VoiceTest, TheConfigsVoiceSettingsReachTheInput) {
  const auto wav = dir_.path() / "quiet.wav";
  Pcm pcm;
  pcm.sample_rate = 16000;
  pcm.samples = silence(0.5);
  write_wav(wav, pcm);
  AssistSettings s = parse_assist_settings("control:\n  voice:\n    wake_word: computer\n");
  const auto input = make_control_input("voice:" + wav.string(), s);
  EXPECT_NE(input->describe().find("wake word 'computer'"), std::string::npos) << input->describe();
  EXPECT_TRUE(s.voice.denoise);
  EXPECT_FALSE(parse_assist_settings("control:\n  voice:\n    denoise: false\n").voice.denoise);
  try {
    parse_assist_settings("control:\n  voice:\n    denoise: sometimes\n");
    FAIL() << "denoise: sometimes was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("control.voice.denoise"), std::string::npos) << e.what();
  }
}

// scripts/voice_enroll.sh adapts the model to one voice from configs/voice_enroll.txt read once;
// with control.voice.enrolled_model_dir quiet utterances are decoded by it (and recognised), noisy
// ones by the stock model; a directory without a model, and recordings of other texts, are refused.
TEST_F(VoiceTest, EnrolledModelDecodesQuietSpeechAndNoisyKeepsTheStockOne) {
  ASSERT_EQ(run_command("command -v sphinx_fe && command -v pocketsphinx_mdef_convert && test -x /usr/lib/sphinxtrain/bw"), 0)
      << "enrollment needs sphinxtrain, pocketsphinx and sphinxbase-utils (scripts/install_deps.sh)";
  const std::string script = std::string(T4T_SOURCE_DIR) + "/scripts/voice_enroll.sh";
  const auto prompts_file = std::filesystem::path(T4T_SOURCE_DIR) / "configs" / "voice_enroll.txt";
  std::vector<std::string> prompts;
  {
    std::ifstream in(prompts_file);
    for (std::string line; std::getline(in, line);)
      if (!line.empty() && line[0] != '#') prompts.push_back(line);
  }
  ASSERT_GE(prompts.size(), 30u);
  const auto wavs = dir_.path() / "wavs", shuffled = dir_.path() / "shuffled";
  std::filesystem::create_directories(wavs);
  std::filesystem::create_directories(shuffled);
  auto name = [](size_t i) { return (i + 1 < 10 ? "0" : "") + std::to_string(i + 1) + ".wav"; };
  for (size_t i = 0; i < prompts.size(); ++i) {
    Pcm pcm;
    pcm.sample_rate = 16000;
    pcm.samples = speak(prompts[i], 160);
    write_wav(wavs / name(i), pcm);
  }
  // every recording under another prompt's number: refused, and nothing written
  for (size_t i = 0; i < prompts.size(); ++i)
    std::filesystem::copy_file(wavs / name((i + prompts.size() / 2) % prompts.size()), shuffled / name(i));
  std::string output;
  const auto bad = dir_.path() / "bad_model";
  EXPECT_NE(run_command(script + " --wavs '" + shuffled.string() + "' '" + bad.string() + "'", &output), 0) << output;
  EXPECT_NE(output.find("do not match their prompts"), std::string::npos) << output;
  EXPECT_FALSE(std::filesystem::exists(bad));
  // a missing recording is named
  std::filesystem::remove(shuffled / name(3));
  EXPECT_NE(run_command(script + " --wavs '" + shuffled.string() + "' '" + bad.string() + "'", &output), 0);
  EXPECT_NE(output.find(name(3)), std::string::npos) << output;

  // a prompt word the dictionary lacks is named before any work
  {
    std::ofstream f(dir_.path() / "prompts.txt");
    for (size_t i = 0; i < prompts.size(); ++i) f << (i == 2 ? "navigator frobnicate" : prompts[i]) << "\n";
  }
  EXPECT_NE(run_command("PROMPTS='" + (dir_.path() / "prompts.txt").string() + "' " + script + " --wavs '" +
                            wavs.string() + "' '" + bad.string() + "'",
                        &output),
            0);
  EXPECT_NE(output.find("frobnicate"), std::string::npos) << output;
  const auto model = dir_.path() / "model";
  ASSERT_EQ(run_command(script + " --wavs '" + wavs.string() + "' '" + model.string() + "'", &output), 0) << output;
  // --record: each prompt spoken, then recorded from ALSA (here an arecord that plays back the
  // recordings in turn, so the same loop runs as with a microphone); the same model comes out
  const auto bin = dir_.path() / "bin";
  std::filesystem::create_directories(bin);
  {
    std::ofstream f(bin / "arecord");
    f << "#!/bin/sh\n# arecord ... -d SECONDS OUT.wav: the next recording\nn=$(cat '" << (dir_.path() / "count").string()
      << "' 2>/dev/null || echo 0); n=$((n + 1)); echo $n > '" << (dir_.path() / "count").string()
      << "'\nfor last; do :; done\ncp \"$(printf '" << wavs.string() << "/%02d.wav' $n)\" \"$last\"\n";
  }
  std::filesystem::permissions(bin / "arecord", std::filesystem::perms::owner_all);
  const auto recorded = dir_.path() / "recorded";
  ASSERT_EQ(run_command("PATH='" + bin.string() + "':$PATH " + script + " --record '" + recorded.string() + "'", &output), 0)
      << output;
  const std::string last = "prompt " + std::to_string(prompts.size()) + " of " + std::to_string(prompts.size());
  EXPECT_NE(output.find(last), std::string::npos) << output;
  const auto stock_means = read_file(std::filesystem::path(VoiceSettings{}.model_dir) / "en-us" / "means");
  EXPECT_EQ(read_file(recorded / "en-us" / "means"), read_file(model / "en-us" / "means"));
  const auto own_means = read_file(model / "en-us" / "means");
  EXPECT_EQ(own_means.size(), stock_means.size());
  EXPECT_NE(own_means, stock_means) << "the means were not adapted";

  VoiceSettings with;
  with.enrolled_model_dir = model.string();
  VoiceRecognizer rec{with};
  const std::vector<std::string> said = {"navigator search chair", "navigator louder", "navigator count cup",
                                         "navigator on walkable"};
  const auto events = run(rec, stream(said));
  EXPECT_EQ(commands(events), (std::vector<std::string>{"search chair", "louder", "count cup", "on walkable"}));
  for (const auto& e : events) EXPECT_TRUE(e.enrolled) << e.heard;
  // the same commands in white noise at 10 dB: the stock model (after noise suppression)
  VoiceRecognizer rec2{with};
  const auto noisy_events = run(rec2, with_white_noise(stream(said), 10, 5));
  ASSERT_FALSE(noisy_events.empty());
  for (const auto& e : noisy_events) {
    EXPECT_FALSE(e.enrolled) << e.heard << " at " << e.snr_db << " dB";
    EXPECT_FALSE(e.second_heard.empty()) << "a noisy utterance is decoded twice, denoised";
  }

  VoiceSettings wrong;
  wrong.enrolled_model_dir = wavs.string();
  try {
    VoiceRecognizer r{wrong};
    FAIL() << "a directory without a model was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(wavs.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("enrolled_model_dir"), std::string::npos) << e.what();
  }
  EXPECT_EQ(parse_assist_settings("control:\n  voice:\n    enrolled_model_dir: /x/y\n").voice.enrolled_model_dir, "/x/y");
  EXPECT_EQ(parse_assist_settings("control:\n  voice:\n    wake_word: navigator\n").voice.enrolled_model_dir, "");
}

TEST_F(VoiceTest, BadSpecsSayWhatIsExpected) {
  EXPECT_THROW(make_voice_input("commands.txt", VoiceSettings{}), Error);
  const auto text = dir_.path() / "notes.wav";
  std::ofstream(text) << "not a recording";
  try {
    make_voice_input(text.string(), VoiceSettings{});
    FAIL() << "a text file was taken for a recording";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(text.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not a WAV file"), std::string::npos) << e.what();
  }
}

// A microphone that gives digital silence (muted by its switch, dead) is said, in either mode, and
// is in the queue's input faults for `status` until sound comes back; a quiet room is not silence.
TEST_F(VoiceTest, ASilentMicrophoneIsSaidAndReportedUntilSoundComesBack) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> hiss(-30, 30);  // a quiet room through a working microphone
  auto room = [&](double seconds) {
    std::vector<int16_t> v(static_cast<size_t>(seconds * 16000));
    for (auto& x : v) x = static_cast<int16_t>(hiss(rng));
    return v;
  };
  auto join = [](std::initializer_list<std::vector<int16_t>> parts) {
    std::vector<int16_t> out;
    for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
    return out;
  };
  const auto quiet = write_recording(room(16.0), "quiet.wav");
  const auto muted = write_recording(join({room(3.0), silence(12.0), room(2.0), silence(9.5), room(0.4)}), "muted.wav");
  for (const bool ptt : {false, true}) {  // push-to-talk: the button never pressed
    VoiceSettings s;
    s.push_to_talk = ptt;
    EXPECT_TRUE(listen_wav(quiet.string(), s, {{100.0, 101.0}}).empty()) << "a quiet room is no fault";
    std::vector<std::pair<std::string, double>> said;
    for (const auto& e : listen_wav(muted.string(), s, {{100.0, 101.0}})) said.emplace_back(e.say, e.t);
    // silent from 3 s: said at 13 s; sound from 15 s: back at 15.5 s; 9.5 s of silence again is
    // not yet 10 s, and 0.4 s of sound is not yet back
    ASSERT_EQ(said.size(), 2u) << ptt;
    EXPECT_EQ(said[0].first, "microphone silent");
    EXPECT_NEAR(said[0].second, 13.0, 0.02);
    EXPECT_EQ(said[1].first, "microphone back");
    EXPECT_NEAR(said[1].second, 15.5, 0.02);
  }
  // through the input: the fault is the queue's while it lasts
  const auto dead = write_recording(join({room(1.0), silence(11.0)}), "dead.wav");
  for (const auto& [wav, faulty] : {std::pair{dead, true}, std::pair{muted, false}}) {
    VoiceSettings s;
    s.real_time = false;
    auto input = make_voice_input(wav.string(), s);
    CommandQueue queue;
    input->start(queue, [] { return 0.0; });
    std::vector<std::string> prompts;
    for (int i = 0; i < 100 && prompts.size() < (faulty ? 1u : 2u); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      for (const auto& c : queue.drain()) prompts.push_back(c.say);
    }
    input->stop();
    EXPECT_EQ(prompts.front(), "microphone silent");
    if (faulty) EXPECT_THAT(queue.input_faults(), ::testing::ElementsAre(InputFault::microphone_silent));
    else EXPECT_TRUE(queue.input_faults().empty());
  }
}

// The microphone unplugged and plugged in again: its stream (arecord, here a stand-in of the same
// name on PATH that gives 1 s of room noise and fails, then fails to open once, then gives a
// spoken command) is said lost once, is opened again, and is back with its commands.
TEST_F(VoiceTest, AMicrophoneLostAndBackIsSaidAndListenedToAgain) {
  const auto bin = dir_.path() / "bin";
  std::filesystem::create_directories(bin);
  auto write_raw = [&](const std::string& name, const std::vector<int16_t>& v) {
    std::ofstream(dir_.path() / name, std::ios::binary)
        .write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * 2));
  };
  std::vector<int16_t> noise(16000);
  std::mt19937 rng(2);
  std::uniform_int_distribution<int> hiss(-30, 30);
  for (auto& x : noise) x = static_cast<int16_t>(hiss(rng));
  write_raw("first.raw", noise);
  write_raw("second.raw", stream({"navigator count"}));
  const std::string d = dir_.path().string();
  {
    std::ofstream script(bin / "arecord");
    script << "#!/bin/sh\n"
           << "n=$(cat '" << d << "/count' 2>/dev/null || echo 0); n=$((n + 1)); echo $n > '" << d << "/count'\n"
           << "echo \"$@\" > '" << d << "/args'\n"
           << "case $n in\n"
           << "  1) cat '" << d << "/first.raw'; echo 'arecord: audio open error: No such device' >&2; exit 1 ;;\n"
           << "  2) echo 'arecord: audio open error: No such device' >&2; exit 1 ;;\n"
           << "  *) cat '" << d << "/second.raw'; exec sleep 20 ;;\n"
           << "esac\n";
  }
  std::filesystem::permissions(bin / "arecord", std::filesystem::perms::owner_all);
  const std::string old_path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", (bin.string() + ":" + old_path).c_str(), 1);
  auto input = make_voice_input("alsa:hw:1", VoiceSettings{});
  CommandQueue queue;
  const auto t0 = std::chrono::steady_clock::now();
  auto clock = [t0] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  input->start(queue, clock);
  std::vector<std::string> got;
  bool lost_fault = false;
  while (clock() < 20 && std::find(got.begin(), got.end(), "count") == got.end()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const auto faults = queue.input_faults();
    lost_fault |= std::find(faults.begin(), faults.end(), InputFault::voice_lost) != faults.end();
    for (const auto& c : queue.drain()) got.push_back(c.say.empty() ? c.command : "say: " + c.say);
  }
  input->stop();
  ::setenv("PATH", old_path.c_str(), 1);
  EXPECT_THAT(got, ::testing::ElementsAre("say: voice control lost", "say: voice control back", "count"));
  EXPECT_TRUE(lost_fault) << "status says it while it lasts";
  EXPECT_TRUE(queue.input_faults().empty());
  std::ifstream args(dir_.path() / "args");
  std::string line;
  std::getline(args, line);
  EXPECT_EQ(line, "-D hw:1 -q -f S16_LE -r 16000 -c 1 -t raw") << "the device asked for, 16 kHz mono";
}

// A recording as it comes (espeak-ng's own 22050 Hz; stereo 48 kHz float from a phone or an editor):
// converted to 16 kHz mono on reading, it is heard as the same command as sox's 16 kHz conversion.
TEST_F(VoiceTest, RecordingsAtOtherRatesAndFormatsAreConverted) {
  const auto raw = dir_.path() / "raw.wav", padded = dir_.path() / "padded.wav", phone = dir_.path() / "phone.wav",
             ref = dir_.path() / "ref.wav";
  std::string output;
  ASSERT_EQ(run_command("espeak-ng -v en-us+klatt -s 150 -w '" + raw.string() +
                            "' 'navigator search water bottle' && sox -R '" + raw.string() + "' '" + padded.string() +
                            "' norm -3 pad 1.5 1.5 && sox -R '" + padded.string() + "' -r 48000 -c 2 -e floating-point -b 32 '" +
                            phone.string() + "' && sox -R '" + padded.string() + "' -r 16000 -c 1 -b 16 '" + ref.string() + "'",
                        &output),
            0)
      << output;
  ASSERT_EQ(read_wav(padded).sample_rate, 22050);
  auto commands = [](const std::filesystem::path& wav) {
    std::vector<std::string> heard;
    for (const auto& e : listen_wav(wav.string(), VoiceSettings{}))
      if (!e.command.empty()) heard.push_back(e.command);
    return heard;
  };
  const std::vector<std::string> expected{"search water bottle"};
  EXPECT_EQ(commands(ref), expected);
  EXPECT_EQ(commands(padded), expected);
  EXPECT_EQ(commands(phone), expected);
  // the live input reads it the same way
  EXPECT_NE(make_voice_input(phone.string(), VoiceSettings{})->describe().find("phone.wav"), std::string::npos);
}

}  // namespace
}  // namespace t4t
