// Feedback: speech really produced by espeak-ng, tones whose meaning is not in the pitch, vibration
// patterns, haptic sinks and their errors.
#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "t4t/assist/control.h"
#include "t4t/assist/feedback.h"
#include "t4t/core/error.h"
#include "test_util.h"

namespace t4t {
namespace {

using ::testing::HasSubstr;

// A decision as the event log writes it (the typed fields from detail's keys: distance_m,
// direction, counts, blocked_by, ...), read back by the real reader.
Message message(AssistFunction f, nlohmann::json detail, std::string text = "x") {
  return message_from_json(nlohmann::ordered_json{
      {"t", 0}, {"function", function_name(f)}, {"channel", "speech"}, {"text", std::move(text)}, {"detail", detail}});
}

double fraction_loud(const Pcm& p, int level = 500) {
  if (p.samples.empty()) return 0;
  size_t n = 0;
  for (int16_t v : p.samples) n += std::abs(v) > level;
  return static_cast<double>(n) / p.samples.size();
}

TEST(AssistSpeech, EspeakRendersAudibleSpeechToWav) {
  TempDir dir;
  SpeechSynth synth("en", 175);
  const Pcm pcm = synth.synthesize("glass door");
  EXPECT_GT(pcm.sample_rate, 8000);
  EXPECT_GT(pcm.duration_s(), 0.3) << SpeechSynth::backend();
  EXPECT_LT(pcm.duration_s(), 5.0);
  EXPECT_GT(fraction_loud(pcm), 0.1);  // sound, not silence
  // A longer message takes longer to say.
  EXPECT_GT(synth.synthesize("chair, left, 1.5 metres").duration_s(), pcm.duration_s());

  auto out = make_audio_out("wav:" + (dir.path() / "speech").string());
  ASSERT_TRUE(out);
  const std::string path = out->play(pcm, "000000_transparency");
  ASSERT_TRUE(std::filesystem::exists(path));
  const Pcm back = read_wav(path);
  EXPECT_EQ(back.sample_rate, pcm.sample_rate);
  EXPECT_EQ(back.samples, pcm.samples);
}

TEST(AssistSpeech, FeedbackWritesOneWavPerSpokenMessage) {
  TempDir dir;
  AssistSettings s;
  Feedback fb(s, make_audio_out("wav:" + dir.path().string()), nullptr, nullptr);
  Message m = message(AssistFunction::walkable, {{"direction", "left"}}, "left");
  m.channel = FeedbackChannel::speech;
  fb.submit(m, m.t, m.t);
  const auto done = fb.take_deliveries();
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].what, "started");
  ASSERT_TRUE(done[0].output.contains("audio")) << done[0].output.dump();
  const Pcm pcm = read_wav(done[0].output["audio"].get<std::string>());
  EXPECT_GT(pcm.duration_s(), 0.2);
  EXPECT_GT(fraction_loud(pcm), 0.05);
  // speech off: nothing happens, nothing fails
  Feedback silent(s, nullptr, nullptr, nullptr);
  silent.submit(m, m.t, m.t);
  EXPECT_TRUE(silent.take_deliveries().empty());
}

// Onsets of beeps in one channel (sample index where the signal starts after silence).
std::vector<size_t> onsets(const Pcm& p, int channel) {
  std::vector<size_t> out;
  bool on = false;
  size_t quiet = 0;
  for (size_t i = channel; i < p.samples.size(); i += p.channels) {
    const bool loud = std::abs(p.samples[i]) > 200;
    if (loud) {
      if (!on) out.push_back(i / p.channels);
      on = true;
      quiet = 0;
    } else if (++quiet > 40) {
      on = false;
    }
  }
  return out;
}

// Zero crossings per second of the first beep: the pitch.
double pitch_hz(const Pcm& p, int channel) {
  const auto o = onsets(p, channel);
  if (o.empty()) return 0;
  const size_t start = o[0] + 200, len = static_cast<size_t>(0.05 * p.sample_rate);
  int crossings = 0;
  for (size_t i = start + 1; i < start + len; ++i) {
    const int16_t a = p.samples[(i - 1) * p.channels + channel], b = p.samples[i * p.channels + channel];
    crossings += (a < 0) != (b < 0);
  }
  return crossings / 2.0 / (static_cast<double>(len) / p.sample_rate);
}

double energy(const Pcm& p, int channel) {
  double e = 0;
  for (size_t i = channel; i < p.samples.size(); i += p.channels) e += double(p.samples[i]) * p.samples[i];
  return e;
}

TEST(AssistTones, RhythmAndVolumeCarryTheMeaningNotPitch) {
  AssistSettings s;
  const Pcm near = render_tone(message(AssistFunction::obstacle, {{"distance_m", 0.3}}), s);
  const Pcm far = render_tone(message(AssistFunction::obstacle, {{"distance_m", 0.95}}), s);
  const auto on_near = onsets(near, 0), on_far = onsets(far, 0);
  ASSERT_EQ(on_near.size(), 4u);
  ASSERT_EQ(on_far.size(), 4u);
  EXPECT_LT(on_near[1] - on_near[0], on_far[1] - on_far[0]);  // closer = faster
  EXPECT_NEAR(pitch_hz(near, 0), s.tone_frequency_hz, 30);
  EXPECT_NEAR(pitch_hz(far, 0), s.tone_frequency_hz, 30);    // same pitch

  const Pcm left = render_tone(message(AssistFunction::walkable, {{"direction", "left"}}), s);
  const Pcm right = render_tone(message(AssistFunction::walkable, {{"direction", "right"}}), s);
  EXPECT_GT(energy(left, 0), 4 * energy(left, 1));  // left ear louder
  EXPECT_GT(energy(right, 1), 4 * energy(right, 0));
  EXPECT_NEAR(pitch_hz(left, 0), pitch_hz(right, 1), 1e-9);

  const Pcm little = render_tone(message(AssistFunction::transparency, {{"ratio", 0.1}}), s);
  const Pcm lots = render_tone(message(AssistFunction::transparency, {{"ratio", 0.9}}), s);
  EXPECT_GT(energy(lots, 0), 2 * energy(little, 0));  // more glass = louder

  const Pcm three = render_tone(message(AssistFunction::count, {{"counts", {{"chair", 3}}}}), s);
  EXPECT_EQ(onsets(three, 0).size(), 3u);
}

TEST(AssistHaptics, PatternsAndLogSink) {
  AssistSettings s;
  const auto near = vibration_pattern(message(AssistFunction::obstacle, {{"distance_m", 0.3}}), s);
  const auto far = vibration_pattern(message(AssistFunction::obstacle, {{"distance_m", 0.9}}), s);
  ASSERT_FALSE(near.empty());
  EXPECT_LT(near[0].off_ms, far[0].off_ms);
  EXPECT_EQ(vibration_pattern(message(AssistFunction::walkable, {{"direction", "left"}}), s).size(), 1u);
  EXPECT_EQ(vibration_pattern(message(AssistFunction::walkable, {{"direction", "forward"}}), s).size(), 2u);
  EXPECT_EQ(vibration_pattern(message(AssistFunction::walkable, {{"direction", "right"}}), s).size(), 3u);

  auto sink = std::make_unique<LogHapticSink>();
  LogHapticSink* log = sink.get();
  Feedback fb(s, nullptr, nullptr, std::move(sink));
  Message m = message(AssistFunction::obstacle, {{"distance_m", 0.5}}, "obstacle, 0.5 metres");
  m.channel = FeedbackChannel::vibration;
  fb.submit(m, m.t, m.t);
  const auto done = fb.take_deliveries();
  ASSERT_EQ(log->patterns().size(), 1u);
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].what, "vibrated");
  EXPECT_EQ(done[0].output["pattern"].size(), log->patterns()[0].size());
}

TEST(AssistHaptics, EvdevErrorsAreClear) {
  try {
    EvdevRumbleSink sink("/dev/input/event-does-not-exist");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/dev/input/event-does-not-exist"));
  }
  try {
    EvdevRumbleSink sink("/dev/null");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("not an input event device"));
  }
  EXPECT_THROW(make_haptic_sink("buzz"), Error);
  EXPECT_EQ(make_haptic_sink("off"), nullptr);
  EXPECT_THROW(make_audio_out("speakers"), Error);
}

// A sine of `hz` at `rate`, amplitude `amp`, `seconds` long, in every one of `channels`.
Pcm sine(int rate, int channels, double hz, double amp, double seconds) {
  Pcm p;
  p.sample_rate = rate;
  p.channels = channels;
  const size_t n = static_cast<size_t>(rate * seconds);
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < channels; ++c)
      p.samples.push_back(static_cast<int16_t>(std::lround(amp * std::sin(2 * M_PI * hz * i / rate))));
  return p;
}
double rms(const Pcm& p, size_t skip = 0) {
  double sum = 0;
  size_t n = 0;
  for (size_t i = skip; i + skip < p.samples.size(); ++i, ++n) sum += static_cast<double>(p.samples[i]) * p.samples[i];
  return n ? std::sqrt(sum / n) : 0;
}

// The WAVs sox writes in each sample format it has (8-bit unsigned, 24 and 32-bit as
// WAVE_FORMAT_EXTENSIBLE, float of 32 and 64 bits, 3 channels) read as the 16-bit file they came
// from, to within the format's own rounding.
TEST(AssistAudio, WavReaderReadsEverySampleFormatAsSixteenBits) {
  ASSERT_EQ(run_command("command -v sox"), 0) << "the test needs sox";
  TempDir dir;
  const Pcm base = sine(16000, 1, 440, 20000, 0.25);
  write_wav(dir.path() / "base.wav", base);
  for (const auto& [options, tolerance] : std::vector<std::pair<std::string, int>>{
           {"-b 8 -e unsigned", 256}, {"-b 24", 0}, {"-b 32", 0}, {"-e floating-point -b 32", 1},
           {"-e floating-point -b 64", 1}, {"-c 3 -b 16", 0}}) {
    const auto out = dir.path() / "x.wav";
    std::string log;
    ASSERT_EQ(run_command("sox -R -D '" + (dir.path() / "base.wav").string() + "' " + options + " '" + out.string() + "'", &log), 0)
        << log;
    const Pcm p = read_wav(out);
    const int channels = options.find("-c 3") != std::string::npos ? 3 : 1;
    ASSERT_EQ(p.channels, channels) << options;
    ASSERT_EQ(p.sample_rate, 16000) << options;
    ASSERT_EQ(p.samples.size(), base.samples.size() * channels) << options;
    int worst = 0;
    for (size_t i = 0; i < p.samples.size(); ++i) worst = std::max(worst, std::abs(p.samples[i] - base.samples[i / channels]));
    EXPECT_LE(worst, tolerance) << options;
  }
  // A format it has no reader for is named.
  std::string log;
  ASSERT_EQ(run_command("sox -R '" + (dir.path() / "base.wav").string() + "' -e a-law '" + (dir.path() / "alaw.wav").string() + "'", &log), 0) << log;
  try {
    (void)read_wav(dir.path() / "alaw.wav");
    FAIL() << "an A-law WAV was read";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("sample format 6"));
    EXPECT_THAT(e.what(), HasSubstr("alaw.wav"));
  }
}

// Resampling keeps a tone's level and pitch, removes what the new rate cannot hold (no aliasing),
// averages the channels, and agrees with sox's own converter on speech.
TEST(AssistAudio, ResamplingKeepsTheBandAndRemovesWhatWouldAlias) {
  for (const int rate : {8000, 11025, 22050, 44100, 48000}) {
    const Pcm tone = sine(rate, 2, 1000, 10000, 1.0);
    const Pcm out = resample_mono(tone, 16000);
    ASSERT_EQ(out.channels, 1);
    ASSERT_EQ(out.sample_rate, 16000);
    ASSERT_NEAR(static_cast<double>(out.samples.size()), 16000.0, 1.0) << rate;
    EXPECT_NEAR(rms(out, 400), 10000 / std::sqrt(2.0), 10000 / std::sqrt(2.0) * 0.01) << rate;
    size_t crossings = 0;  // 1 kHz: 2 a millisecond
    for (size_t i = 401; i + 400 < out.samples.size(); ++i) crossings += (out.samples[i - 1] < 0) != (out.samples[i] < 0);
    EXPECT_NEAR(static_cast<double>(crossings), 2000.0 * (out.samples.size() - 801) / 16000, 2.0) << rate;
  }
  // 11 kHz and 14 kHz cannot be held at 16 kHz: without the filter they would fold to 5 and 2 kHz.
  for (const double hz : {11000.0, 14000.0}) {
    const Pcm out = resample_mono(sine(44100, 1, hz, 20000, 1.0), 16000);
    EXPECT_LT(rms(out, 400), 20000 / std::sqrt(2.0) * 1e-3) << hz;  // 60 dB down
  }
  // Channels averaged: left and right in opposite phase cancel.
  Pcm stereo = sine(16000, 2, 500, 8000, 0.1);
  for (size_t i = 1; i < stereo.samples.size(); i += 2) stereo.samples[i] = static_cast<int16_t>(-stereo.samples[i]);
  const Pcm mono = resample_mono(stereo, 16000);
  ASSERT_EQ(mono.samples.size(), stereo.samples.size() / 2);
  for (int16_t v : mono.samples) EXPECT_LE(std::abs(v), 1);
  // Speech by espeak-ng at its own 22050 Hz, converted by us and by sox: the same signal to 40 dB.
  if (run_command("command -v espeak-ng && command -v sox") != 0) GTEST_SKIP() << "no espeak-ng or sox";
  TempDir dir;
  const auto raw = dir.path() / "raw.wav", ref = dir.path() / "ref.wav";
  std::string log;
  ASSERT_EQ(run_command("espeak-ng -v en-us+klatt -w '" + raw.string() + "' 'navigator search water bottle' && sox -R '" +
                            raw.string() + "' -r 16000 '" + ref.string() + "' rate -v",
                        &log),
            0)
      << log;
  const Pcm speech = read_wav(raw);
  ASSERT_EQ(speech.sample_rate, 22050);
  const Pcm ours = resample_mono(speech, 16000), theirs = read_wav(ref);
  ASSERT_NEAR(static_cast<double>(ours.samples.size()), static_cast<double>(theirs.samples.size()), 1.0);
  double signal = 0, diff = 0;
  for (size_t i = 0; i < std::min(ours.samples.size(), theirs.samples.size()); ++i) {
    signal += static_cast<double>(theirs.samples[i]) * theirs.samples[i];
    diff += std::pow(static_cast<double>(ours.samples[i]) - theirs.samples[i], 2);
  }
  EXPECT_GT(10 * std::log10(signal / std::max(diff, 1.0)), 40.0);
}

// `status` says every input fault, in the words the inputs said it with.
TEST(AssistWording, StatusSaysWhatKeepsAnInputFromTakingCommands) {
  StatusReport r;
  EXPECT_EQ(status_text(r), "obstacle on, glass on, path on, objects on, not muted, search off, camera ok, depth ok");
  for (const auto& [fault, words] : std::vector<std::pair<InputFault, std::string>>{
           {InputFault::controller_lost, "controller lost"},
           {InputFault::voice_lost, "voice control lost"},
           {InputFault::microphone_silent, "microphone silent"},
           {InputFault::talk_button_stuck, "talk button held too long"}}) {
    r.input_faults = {input_fault_name(fault)};
    EXPECT_THAT(status_text(r), ::testing::EndsWith("depth ok, " + words));
  }
  r.input_faults = {"controller_lost", "microphone_silent"};
  EXPECT_THAT(status_text(r), ::testing::EndsWith(", controller lost, microphone silent"));
}

TEST(AssistAudio, WavReaderRejectsOtherFiles) {
  TempDir dir;
  std::ofstream(dir.path() / "x.wav") << "not a wav";
  EXPECT_THROW(read_wav(dir.path() / "x.wav"), Error);
  Pcm p;
  p.channels = 2;
  p.sample_rate = 8000;
  p.samples = {1, -1, 300, -300};
  write_wav(dir.path() / "y.wav", p);
  const Pcm q = read_wav(dir.path() / "y.wav");
  EXPECT_EQ(q.samples, p.samples);
  EXPECT_EQ(q.channels, 2);
  EXPECT_NEAR(q.duration_s(), 2.0 / 8000, 1e-12);
}

}  // namespace
}  // namespace t4t
