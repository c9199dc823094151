// Values, not only syntax (issue 38): assistance settings with a negative, zero, NaN or infinite
// number where it makes no sense are refused with the file and the key named, from a settings file
// and from settings changed after parsing (the command line, the phone page: validate()).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

#include "t4t/assist/settings.h"
#include "t4t/core/error.h"

namespace t4t {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::string& yaml) {
  try {
    parse_assist_settings(yaml, "walk.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(AssistSettingsValues, NegativeZeroNanAndInfiniteAreRefusedWithFileAndKey) {
  struct Case {
    std::string section, key;
    std::vector<std::string> bad;
  };
  const std::vector<Case> cases = {
      {"cycles", "obstacle", {"0", "-1", ".nan", ".inf", "-.inf"}},
      {"cycles", "transparency", {"0", "-2", ".nan", ".inf"}},
      {"cycles", "walkable", {"0", ".nan", ".inf"}},
      {"cycles", "object", {"0", ".nan", ".inf"}},
      {"thresholds", "obstacle_m", {"0", "-1", ".nan", ".inf"}},
      {"thresholds", "transparency", {"-0.1", "1.1", ".nan", ".inf"}},
      {"thresholds", "walkable", {"-0.1", ".nan", ".inf"}},
      {"depth", "scale", {"-1", ".nan", ".inf"}},
      {"obstacle", "early_warning_frames", {"-1", ".nan"}},
      {"transparency", "early_warning_ratio", {"-0.5", ".nan", ".inf"}},
      {"walkable", "block_transparent", {"-0.5", ".nan"}},
      {"object", "min_area", {"-0.01", ".nan", ".inf"}},
      {"speech", "rate_wpm", {"0", "-175", ".nan"}},
      {"tone", "frequency_hz", {"0", "-880", ".nan", ".inf"}},
      {"tone", "volume", {"0", "-0.5", "1.5", ".nan", ".inf"}},
      {"audio", "sample_rate", {"0", "-22050", ".nan"}},
      {"source", "fps", {"0", "-10", ".nan", ".inf"}},
      {"source", "tum_max_difference_s", {"0", "-0.02", ".nan", ".inf"}},
      {"faults", "after_s", {"0", "-0.5", "2", ".nan", ".inf"}},
      {"faults", "repeat_s", {"-10", "0.5", ".nan", ".inf"}},
      {"faults", "slow_ms", {"0", "-500", ".nan", ".inf"}},
      {"faults", "dark_level", {"-8", "255", ".nan", ".inf"}},
      {"faults", "dropped_ratio", {"0", "-0.5", ".nan", ".inf"}},
      {"faults", "thermal_c", {"-85", "20", ".nan", ".inf"}},
      {"control", "long_press_s", {"0", "-0.6", ".nan", ".inf"}},
      {"control", "double_press_s", {"0", "-0.35", ".nan", ".inf"}},
      {"condition", "impulse_min_share", {"-0.1", "2", ".nan"}},
      {"condition", "noise_threshold", {"-1", "300", ".nan", ".inf"}},
      {"condition", "denoise_method", {"wavelet", "''"}},
      {"condition", "blur_per_sqrt_noise", {"-0.5", ".nan"}},
      {"condition", "max_blur", {"-1", "50", ".inf"}},
      {"condition", "min_range", {"0", "256", ".nan"}},
      {"condition", "max_gain", {"0.5", ".nan"}},
      {"condition", "max_cast", {"0.9", ".nan"}},
      {"condition", "enabled", {"maybe", "2"}},
  };
  for (const auto& c : cases)
    for (const auto& v : c.bad) {
      const std::string e = error_of(c.section + ":\n  " + c.key + ": " + v + "\n");
      EXPECT_THAT(e, HasSubstr("walk.yaml")) << c.section << "." << c.key << ": " << v;
      EXPECT_THAT(e, HasSubstr(c.section + "." + c.key)) << c.section << "." << c.key << ": " << v << " gave: " << e;
    }
}

TEST(AssistSettingsValues, ValidateRefusesNanAndInfinitySetInCode) {
  // --depth-scale and the phone page set fields, then validate(): NaN must not pass as "not < 0"
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  AssistSettings s;
  s.depth_scale = nan;
  EXPECT_THROW(s.validate(), Error);
  s = AssistSettings{};
  s.depth_scale = inf;
  try {
    s.validate();
    ADD_FAILURE() << "depth.scale = inf was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("depth.scale"));
  }
  s = AssistSettings{};
  s.cycle_walkable_s = inf;
  EXPECT_THROW(s.validate(), Error);
  s = AssistSettings{};
  s.fault_repeat_s = nan;
  EXPECT_THROW(s.validate(), Error);
  EXPECT_NO_THROW(AssistSettings{}.validate());
}

}  // namespace
}  // namespace t4t
