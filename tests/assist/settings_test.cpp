#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "t4t/assist/settings.h"
#include "t4t/core/error.h"
#include "t4t/core/paths.h"

namespace t4t {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::string& yaml) {
  try {
    parse_assist_settings(yaml, "test.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(AssistSettings, ShippedConfigHoldsThePaperDefaults) {
  const AssistSettings shipped = load_assist_settings(source_dir() / "configs" / "assist.yaml");
  EXPECT_EQ(assist_settings_to_yaml(shipped), assist_settings_to_yaml(AssistSettings{}));
  EXPECT_DOUBLE_EQ(shipped.obstacle_m, 1.0);
  EXPECT_DOUBLE_EQ(shipped.transparency, 0.5);
  EXPECT_DOUBLE_EQ(shipped.walkable, 0.4);
  EXPECT_DOUBLE_EQ(shipped.cycle_obstacle_s, 1.0);
  EXPECT_DOUBLE_EQ(shipped.cycle_object_s, 2.0);
  EXPECT_EQ(shipped.channel(AssistFunction::obstacle), FeedbackChannel::vibration);
  EXPECT_EQ(shipped.channel(AssistFunction::walkable), FeedbackChannel::speech);
}

TEST(AssistSettings, RoundTripsThroughYaml) {
  AssistSettings s;
  s.obstacle_m = 0.8;
  s.cycle_transparency_s = 1.5;
  s.walkable_on = false;
  s.channels[static_cast<int>(AssistFunction::object)] = FeedbackChannel::tone;
  s.object_ignore = {"ceiling", "wall"};
  s.search_target = "chair";
  s.transparency_early_ratio = 0.35;
  const AssistSettings back = parse_assist_settings(assist_settings_to_yaml(s));
  EXPECT_EQ(assist_settings_to_yaml(back), assist_settings_to_yaml(s));
  EXPECT_EQ(back.object_ignore.size(), 2u);
  EXPECT_EQ(back.channel(AssistFunction::object), FeedbackChannel::tone);
  EXPECT_DOUBLE_EQ(back.transparency_early_ratio, 0.35);
}

TEST(AssistSettings, TheConditionSectionIsReadAndRoundTrips) {
  const AssistSettings shipped = load_assist_settings(source_dir() / "configs" / "assist.yaml");
  EXPECT_TRUE(shipped.condition);  // the walker's pipeline restores degraded frames by default
  EXPECT_EQ(shipped.condition_options.denoise_method, "gaussian");
  const AssistSettings s = parse_assist_settings(
      "condition:\n  enabled: false\n  denoise_method: nlm\n  min_range: 40\n  white_balance: true\n");
  EXPECT_FALSE(s.condition);
  EXPECT_EQ(s.condition_options.denoise_method, "nlm");
  EXPECT_DOUBLE_EQ(s.condition_options.min_range, 40);
  EXPECT_TRUE(s.condition_options.white_balance);
  EXPECT_DOUBLE_EQ(s.condition_options.noise_threshold, ConditionOptions{}.noise_threshold);
  const AssistSettings back = parse_assist_settings(assist_settings_to_yaml(s));
  EXPECT_EQ(assist_settings_to_yaml(back), assist_settings_to_yaml(s));
  EXPECT_FALSE(back.condition);
  EXPECT_EQ(back.condition_options.denoise_method, "nlm");
  EXPECT_THAT(error_of("condition:\n  denoise_method: wavelet\n"), HasSubstr("condition.denoise_method"));
  EXPECT_THAT(error_of("condition:\n  max_blurr: 2\n"), HasSubstr("unknown key 'condition.max_blurr'"));
}

TEST(AssistSettings, PartialFileKeepsDefaults) {
  const AssistSettings s = parse_assist_settings("thresholds:\n  obstacle_m: 1.5\n");
  EXPECT_DOUBLE_EQ(s.obstacle_m, 1.5);
  EXPECT_DOUBLE_EQ(s.walkable, 0.4);
  EXPECT_NO_THROW(parse_assist_settings(""));
}

TEST(AssistSettings, UnknownKeysNameTheKey) {
  EXPECT_THAT(error_of("treshold: 1\n"), HasSubstr("unknown key 'treshold'"));
  const std::string nested = error_of("thresholds:\n  obstacle: 1.0\n");
  EXPECT_THAT(nested, HasSubstr("unknown key 'thresholds.obstacle'"));
  EXPECT_THAT(nested, HasSubstr("obstacle_m"));  // the known keys are listed
  EXPECT_THAT(nested, HasSubstr("test.yaml"));
}

TEST(AssistSettings, WrongTypesAndRangesAreClear) {
  EXPECT_THAT(error_of("thresholds:\n  walkable: lots\n"), HasSubstr("thresholds.walkable"));
  EXPECT_THAT(error_of("mute: perhaps\n"), HasSubstr("'mute'"));
  EXPECT_THAT(error_of("channels:\n  obstacle: smell\n"), HasSubstr("vibration, speech or tone"));
  EXPECT_THAT(error_of("cycles:\n  obstacle: 0\n"), HasSubstr("cycles.obstacle"));
  EXPECT_THAT(error_of("thresholds:\n  transparency: 1.5\n"), HasSubstr("0..1"));
  EXPECT_THAT(error_of("transparency:\n  early_warning_ratio: 1.2\n"), HasSubstr("transparency.early_warning_ratio"));
  EXPECT_THAT(error_of("cycles: 2\n"), HasSubstr("expected a mapping"));
  EXPECT_THAT(error_of("object:\n  ignore: wall\n"), HasSubstr("expected a list"));
  EXPECT_THAT(error_of("a: [\n"), HasSubstr("not valid YAML"));
}

TEST(AssistSettings, VoiceKeysAreReadAndChecked) {
  const AssistSettings s = parse_assist_settings(
      "control:\n  voice:\n    wake_word: computer\n    wake_threshold: -2.5\n    margin_threshold: 0.4\n"
      "    stray_speech_s: 0.8\n    confirm_timeout_s: 8\n    push_to_talk: true\n    extra_classes: [bus stop]\n"
      "    pronunciations: {unmute: AH N M Y UW T|AH N M UW T}\n");
  EXPECT_EQ(s.voice.wake_word, "computer");
  EXPECT_DOUBLE_EQ(s.voice.wake_threshold, -2.5);
  EXPECT_DOUBLE_EQ(s.voice.margin_threshold, 0.4);
  EXPECT_DOUBLE_EQ(s.voice.stray_speech_s, 0.8);
  EXPECT_DOUBLE_EQ(s.voice.confirm_timeout_s, 8);
  EXPECT_TRUE(s.voice.push_to_talk);
  EXPECT_EQ(s.voice.extra_classes, std::vector<std::string>{"bus stop"});
  EXPECT_EQ(s.voice.pronunciations.at("unmute"), "AH N M Y UW T|AH N M UW T");
  EXPECT_DOUBLE_EQ(s.voice.command_threshold, VoiceSettings{}.command_threshold);  // not given: the default
  const AssistSettings back = parse_assist_settings(assist_settings_to_yaml(s));
  EXPECT_EQ(assist_settings_to_yaml(back), assist_settings_to_yaml(s));
  EXPECT_EQ(back.voice.pronunciations, s.voice.pronunciations);

  EXPECT_THAT(error_of("control:\n  voice:\n    wake_word: hey you\n"), HasSubstr("control.voice.wake_word"));
  EXPECT_THAT(error_of("control:\n  voice:\n    wake_word: Navigator\n"), HasSubstr("'Navigator'"));
  EXPECT_THAT(error_of("control:\n  voice:\n    wake_threshold: 9\n"), HasSubstr("control.voice.wake_threshold"));
  EXPECT_THAT(error_of("control:\n  voice:\n    command_threshold: loud\n"),
              HasSubstr("control.voice.command_threshold"));
  EXPECT_THAT(error_of("control:\n  voice:\n    margin_threshold: -1\n"), HasSubstr("control.voice.margin_threshold"));
  // the margins were over the whole path before they were per frame: such a value is refused, not
  // taken for a margin no command reaches
  EXPECT_THAT(error_of("control:\n  voice:\n    noisy_margin_threshold: 50\n"),
              HasSubstr("control.voice.noisy_margin_threshold"));
  EXPECT_THAT(error_of("control:\n  voice:\n    margin_threshold: 10\n"), HasSubstr("per frame"));
  EXPECT_THAT(error_of("control:\n  voice:\n    stray_speech_s: 0\n"), HasSubstr("control.voice.stray_speech_s"));
  EXPECT_THAT(error_of("control:\n  voice:\n    stray_confidence: 7\n"), HasSubstr("control.voice.stray_confidence"));
  EXPECT_THAT(error_of("control:\n  voice:\n    noisy_wake_threshold: -30\n"),
              HasSubstr("control.voice.noisy_wake_threshold"));
  EXPECT_THAT(error_of("control:\n  voice:\n    noisy_below_snr_db: 300\n"),
              HasSubstr("control.voice.noisy_below_snr_db"));
  EXPECT_THAT(error_of("control:\n  voice:\n    confirm_timeout_s: 0\n"), HasSubstr("control.voice.confirm_timeout_s"));
  EXPECT_THAT(error_of("control:\n  voice:\n    extra_classes: [Bus]\n"), HasSubstr("control.voice.extra_classes"));
  EXPECT_THAT(error_of("control:\n  voice:\n    pronunciations: {bus: b ah s}\n"),
              HasSubstr("control.voice.pronunciations.bus"));
  EXPECT_THAT(error_of("control:\n  voice:\n    wake: navigator\n"), HasSubstr("unknown key 'control.voice.wake'"));
}

}  // namespace
}  // namespace t4t
