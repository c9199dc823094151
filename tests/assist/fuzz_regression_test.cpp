// Inputs that crashed a reader of the assistance system, kept as tests (issue 38; docs/fuzz.md).
// Each must end in a clear t4t::Error naming the file and the place, never another exception.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace t4t
