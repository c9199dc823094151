// Voice commands: espeak-ng speaks, pocketsphinx listens. Commands after the wake word are
// recognised; talk, and commands without the wake word, give none; safety-off commands wait for
// "yes"; audio while the system speaks is ignored; the WAV input runs against the clock.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "t4t/assist/feedback.h"
#include "t4t/assist/voice.h"
#include "t4t/core/error.h"
#include "test_util.h"

namespace t4t {
namespace {

class VoiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!voice_available()) GTEST_SKIP() << "built without pocketsphinx";
    ASSERT_EQ(run_command("command -v espeak-ng && command -v sox"), 0) << "the tests need espeak-ng and sox";
  }
  // `text` spoken by espeak-ng's Klatt voice, 16 kHz mono.
  std::vector<int16_t> speak(const std::string& text, int rate = 150) {
    const auto raw = dir_.path() / "raw.wav", out = dir_.path() / "out.wav";
    std::string output;
    const int rc = run_command("espeak-ng -v en-us+klatt -s " + std::to_string(rate) + " -w '" + raw.string() + "' '" +
                                   text + "' && sox '" + raw.string() + "' -r 16000 -c 1 -b 16 '" + out.string() +
                                   "' norm -3",
                               &output);
    EXPECT_EQ(rc, 0) << output;
    return read_wav(out).samples;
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
  static std::vector<VoiceEvent> run(VoiceRecognizer& rec, const std::vector<int16_t>& audio,
                                     const std::function<bool(double)>& ignore = nullptr) {
    std::vector<VoiceEvent> out;
    for (size_t i = 0; i < audio.size(); i += 1600) {
      auto e = rec.feed(audio.data() + i, std::min<size_t>(1600, audio.size() - i), i / 16000.0, ignore);
      out.insert(out.end(), e.begin(), e.end());
    }
    auto e = rec.finish(audio.size() / 16000.0);
    out.insert(out.end(), e.begin(), e.end());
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

TEST_F(VoiceTest, SafetyOffWaitsForYes) {
  VoiceRecognizer rec{VoiceSettings{}};
  const auto events = run(rec, stream({"navigator off glass", "yes"}));
  EXPECT_EQ(prompts(events), (std::vector<std::string>{"glass warnings off? say yes"}));
  EXPECT_EQ(commands(events), (std::vector<std::string>{"off transparency"}));
}

TEST_F(VoiceTest, SafetyOffCancelledByNoOrTimeout) {
  VoiceSettings s;
  s.confirm_timeout_s = 2.0;
  s.command_threshold = -4.0;  // the flow is tested here, not the confidence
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

TEST_F(VoiceTest, WavInputRunsInRealTimeOnTheQueue) {
  const auto audio = stream({"navigator status"});
  Pcm pcm;
  pcm.sample_rate = 16000;
  pcm.samples = audio;
  const auto wav = dir_.path() / "status.wav";
  write_wav(wav, pcm);
  VoiceSettings s;
  s.command_threshold = -4.0;  // the clock is tested here, not the confidence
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

TEST_F(VoiceTest, BadSpecsSayWhatIsExpected) {
  EXPECT_THROW(make_voice_input("commands.txt", VoiceSettings{}), Error);
  Pcm pcm;
  pcm.sample_rate = 22050;
  pcm.samples.assign(22050, 0);
  const auto wav = dir_.path() / "cd.wav";
  write_wav(wav, pcm);
  try {
    make_voice_input(wav.string(), VoiceSettings{});
    FAIL() << "a 22050 Hz WAV was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("16 kHz mono"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace t4t
