// Values, not only syntax (issue 38): a training config with a negative, zero, NaN or infinite
// number where it makes no sense is refused, naming the file (or override) and the key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "t4t/core/config.h"
#include "t4t/core/error.h"
#include "t4t/core/fs.h"
#include "test_util.h"

using ::testing::HasSubstr;

namespace t4t {
namespace {

std::string load_error(const fs::path& file, const std::string& yaml) {
  write_file_atomically(file, yaml);
  try {
    load_config(file);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// "SOLVER:\n  LR: VALUE\n" for key SOLVER.LR
std::string yaml_of(const std::string& key, const std::string& value) {
  std::string out, indent;
  std::string rest = key;
  for (size_t dot; (dot = rest.find('.')) != std::string::npos; rest = rest.substr(dot + 1)) {
    out += indent + rest.substr(0, dot) + ":\n";
    indent += "  ";
  }
  return out + indent + rest + ": " + value + "\n";
}

TEST(ConfigValues, NegativeZeroNanAndInfiniteAreRefusedWithFileAndKey) {
  TempDir tmp;
  const fs::path file = tmp.path() / "run.yaml";
  struct Case {
    std::string key;
    std::vector<std::string> bad;
  };
  const std::vector<Case> cases = {
      {"SOLVER.LR", {"-0.001", "0", ".nan", "nan", ".inf", "-.inf", "inf", "1e999"}},
      {"SOLVER.EPSILON", {"0", "-1e-8", ".nan", ".inf"}},
      {"SOLVER.WEIGHT_DECAY", {"-0.0001", ".nan", ".inf"}},
      {"SOLVER.DECODER_LR_FACTOR", {"0", "-10", ".nan", ".inf"}},
      {"SOLVER.POLY.POWER", {"-0.9", ".nan", ".inf"}},
      {"SOLVER.WARMUP.EPOCHS", {"-1", ".nan", ".inf"}},
      {"SOLVER.WARMUP.FACTOR", {"0", "-0.3", "1.5", ".nan"}},
      {"SOLVER.OHEM_THRESH", {"0", "-0.7", "2", ".nan"}},
      {"TRAIN.EPOCHS", {"0", "-3", ".nan", ".inf", "1e999"}},
      {"TRAIN.BATCH_SIZE", {"0", "-4", ".nan", ".inf"}},
      {"TRAIN.BASE_SIZE", {"0", "-512", ".nan", ".inf"}},
      {"TRAIN.CROP_SIZE", {"0", "-512", "(512, 0)", "(512, -1)", "(nan, 512)", "(512, inf)", "99999"}},
      {"TRAIN.SNAPSHOT_EPOCH", {"0", "-1"}},
      {"TRAIN.LOG_ITER", {"0", "-10"}},
      {"TEST.BATCH_SIZE", {"0", "-1"}},
      {"TEST.CROP_SIZE", {"0", "(-1, 512)", "(inf, 512)"}},
      {"TEST.SCALES", {"[0, 1]", "[-0.5]", "[.nan]", "[1, inf]", "[]"}},
      {"DATASET.MEAN", {"[nan, 0.4, 0.4]", "[0.4, inf, 0.4]"}},
      {"DATASET.STD", {"[0, 0.2, 0.2]", "[-0.2, 0.2, 0.2]", "[0.2, nan, 0.2]", "[0.2, 0.2, inf]"}},
      {"DATASET.WORKERS", {"-1"}},
      {"MODEL.EMB_CHANNELS", {"0", "-64"}},
  };
  for (const auto& c : cases)
    for (const auto& v : c.bad) {
      const std::string e = load_error(file, yaml_of(c.key, v));
      EXPECT_THAT(e, HasSubstr(file.string())) << c.key << ": " << v;
      EXPECT_THAT(e, HasSubstr("'" + c.key + "'")) << c.key << ": " << v << " gave: " << e;
    }
  // the same through an override names the override
  Config cfg;
  try {
    apply_override(cfg, "SOLVER.LR=.nan");
    ADD_FAILURE() << "SOLVER.LR=.nan was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("SOLVER.LR=.nan"));
    EXPECT_THAT(std::string(e.what()), HasSubstr("finite"));
  }
  EXPECT_THROW(apply_override(cfg, "TRAIN.BATCH_SIZE=0"), Error);
  EXPECT_THROW(apply_override(cfg, "SOLVER.LR=-1"), Error);
}

// A base named over and over (no cycle): 1000 x 1000 names would read a million files for one config.
TEST(ConfigValues, BaseFilesAreBounded) {
  TempDir tmp;
  auto bases = [](int n) {
    std::string list = "_BASE_: [";
    for (int i = 0; i < n; ++i) list += std::string(i ? ", " : "") + "b.yaml";
    return list + "]\nTRAIN:\n  EPOCHS: 3\n";
  };
  write_file_atomically(tmp.path() / "b.yaml", "SOLVER:\n  LR: 0.0002\n");
  write_file_atomically(tmp.path() / "many.yaml", bases(100));
  EXPECT_EQ(load_config(tmp.path() / "many.yaml").train.epochs, 3);
  write_file_atomically(tmp.path() / "too_many.yaml", bases(300));
  const std::string e = load_error(tmp.path() / "too_many.yaml", bases(300));
  EXPECT_THAT(e, HasSubstr("_BASE_"));
  EXPECT_THAT(e, HasSubstr("256"));
}

// A text value with a control character in it (a quoted "\r", as the config fuzz target found: a
// list item ending in a carriage return, which config_to_yaml wrote as a plain scalar that read back
// without it) is refused, naming the key and showing the byte.
TEST(ConfigValues, TextWithControlCharactersIsRefused) {
  TempDir tmp;
  const fs::path file = tmp.path() / "run.yaml";
  for (const std::string& bad : {std::string("\"chairs\\r\""), std::string("\"a\\0b\""),
                                 std::string("[gaussian_noise, \"fog\\r\"]")}) {
    const std::string key = bad[0] == '[' ? "AUG.CORRUPT_NAMES" : "DATASET.NAME";
    const std::string e = load_error(file, yaml_of(key, bad));
    EXPECT_THAT(e, HasSubstr(key.substr(key.find('.') + 1))) << bad;
    EXPECT_THAT(e, HasSubstr("control characters")) << bad;
    EXPECT_THAT(e, HasSubstr("\\x")) << bad;
  }
  // what it was: read, written and read again, the text no longer the same
  write_file_atomically(file, "DATASET:\n  NAME: trans10k_extra\n");
  const Config c = load_config(file);
  Config back;
  apply_config_text(back, config_to_yaml(c), "written");
  EXPECT_EQ(config_to_yaml(back), config_to_yaml(c));
}

TEST(ConfigValues, SensibleValuesStillLoad) {
  TempDir tmp;
  const fs::path file = tmp.path() / "run.yaml";
  write_file_atomically(file,
                        "SOLVER:\n  LR: 0.0001\n  WEIGHT_DECAY: 0\n  WARMUP:\n    EPOCHS: 0\n    FACTOR: 1\n"
                        "  POLY:\n    POWER: 0\nTRAIN:\n  EPOCHS: 1\n  BATCH_SIZE: 1\n  CROP_SIZE: 32\n  BASE_SIZE: 1\n"
                        "TEST:\n  SCALES: [0.5, 1.75]\nDATASET:\n  MEAN: [0, 0, 0]\n");
  const Config c = load_config(file);
  EXPECT_DOUBLE_EQ(c.solver.lr, 1e-4);
  EXPECT_DOUBLE_EQ(c.solver.weight_decay, 0);
  EXPECT_EQ(c.train.crop_size, (ImageSize{32, 32}));
  EXPECT_EQ(c.test.scales, (std::vector<double>{0.5, 1.75}));
}

}  // namespace
}  // namespace t4t
