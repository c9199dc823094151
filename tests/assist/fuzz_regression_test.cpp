// Inputs that crashed a reader of the assistance system, kept as tests (issue 38; docs/fuzz.md).
// Each must end in a clear t4t::Error naming the file and the place, never another exception.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <tuple>

#include "test_util.h"
#include "t4t/assist/feedback.h"
#include "t4t/assist/settings.h"
#include "t4t/core/error.h"

namespace t4t {
namespace {

using ::testing::HasSubstr;

// A list or a mapping as a key ("[a, b]: 1", "? [x] : 1"): yaml-cpp's TypedBadConversion escaped
// parse_assist_settings (std::terminate in settings_fuzz; a 500 instead of a 400 on the phone page).
TEST(FuzzRegression, SettingsKeysThatAreNotNames) {
  for (const std::string yaml : {"[a, b]: 1\n", "{x: 1}: 2\n", "cycles:\n  ? [x]\n  : 1\n", "control:\n  ? {a: b}\n  : 1\n"}) {
    try {
      parse_assist_settings(yaml, "bad.yaml");
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const Error& e) {
      EXPECT_THAT(std::string(e.what()), HasSubstr("bad.yaml")) << yaml;
      EXPECT_THAT(std::string(e.what()), HasSubstr("keys must be names")) << yaml;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not a t4t::Error for " << yaml << ": " << e.what();
    }
  }
  // in a key map the same is a wrong type of that setting
  EXPECT_THROW(parse_assist_settings("control:\n  keys:\n    ? [m]\n    : mute\n", "bad.yaml"), Error);
}

// A WAV header whose fmt chunk says 0 channels or a rate of 0 (or 2^32 - 1, -1 as an int) was read
// as it said (found reading parse_wav for voice_fuzz): durations divided by zero channels, a player
// asked for -1 Hz. And data of 3 bytes in a 16-bit mono file, or 6 in a stereo one, gave a torn
// last frame. Now: 1..32 channels, 1..768000 Hz, whole frames only.
std::string wav(uint16_t channels, uint32_t rate, const std::string& data) {
  auto u32 = [](uint32_t v) { std::string b(4, '\0'); std::memcpy(&b[0], &v, 4); return b; };
  auto u16 = [](uint16_t v) { std::string b(2, '\0'); std::memcpy(&b[0], &v, 2); return b; };
  return "RIFF" + u32(36 + static_cast<uint32_t>(data.size())) + "WAVE" + "fmt " + u32(16) + u16(1) + u16(channels) +
         u32(rate) + u32(rate * 2u * channels) + u16(static_cast<uint16_t>(2 * channels)) + u16(16) + "data" +
         u32(static_cast<uint32_t>(data.size())) + data;
}

TEST(FuzzRegression, WavHeadersWithImpossibleChannelsOrRates) {
  TempDir dir;
  const auto path = dir.path() / "odd.wav";
  auto put = [&](const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; };
  for (const auto& [channels, rate, what] : {std::tuple<uint16_t, uint32_t, std::string>{0, 16000, "0 channels"},
                                             {1, 0, "0 Hz"},
                                             {2, 0xffffffffu, "4294967295 Hz"},
                                             {33, 16000, "33 channels"}}) {
    put(wav(channels, rate, std::string(8, '\1')));
    try {
      (void)read_wav(path);
      ADD_FAILURE() << "accepted " << what;
    } catch (const Error& e) {
      EXPECT_THAT(std::string(e.what()), HasSubstr(what));
      EXPECT_THAT(std::string(e.what()), HasSubstr(path.string()));
    }
  }
  put(wav(1, 16000, std::string(3, '\1')));
  EXPECT_EQ(read_wav(path).samples.size(), 1u);
  put(wav(2, 16000, std::string(6, '\1')));
  const Pcm stereo = read_wav(path);
  EXPECT_EQ(stereo.channels, 2);
  EXPECT_EQ(stereo.samples.size(), 2u);  // one whole frame of two samples
}

}  // namespace
}  // namespace t4t
