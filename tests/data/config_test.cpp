// The YAML settings (include/t4t/core/config.h): the reference project's files as they are.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include "t4t/core/config.h"
#include "t4t/core/error.h"
#include "t4t/core/fs.h"
#include "t4t/core/paths.h"
#include "test_util.h"

using ::testing::Contains;
using ::testing::HasSubstr;
using ::testing::Not;

namespace t4t {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// configs/trans10kv2/pvt_tiny_FPT.yaml of the reference project, verbatim.
const char* kReferenceTrans10k = R"(DATASET:
    NAME: "transparent11"
    MEAN: [0.485, 0.456, 0.406]
    STD: [0.229, 0.224, 0.225]
    WORKERS: 8
TRAIN:
    EPOCHS: 100
    BATCH_SIZE: 4
    CROP_SIZE: (512, 512)
    BASE_SIZE: 512
    BACKBONE_PRETRAINED_PATH: "pretrained/pvt_tiny.pth"
    MODEL_SAVE_DIR: 'workdirs/trans10kv2/pvt_tiny_FPT'
    APEX: True
TEST:
    BATCH_SIZE: 4
    CROP_SIZE: (512, 512)
    TEST_MODEL_PATH: "workdirs/trans10kv2/pvt_tiny_FPT/best_model.pth"

SOLVER:
    OPTIMIZER: "adamw"
    LR: 0.0001
MODEL:
    MODEL_NAME: "PVT_FPT"
    BACKBONE: "pvt_tiny"


AUG:
    CROP: False
)";

TEST(ConfigTest, ReadsTheReferenceFileAsItIs) {
  TempDir tmp;
  const fs::path file = tmp.path() / "pvt_tiny_FPT.yaml";
  write_file_atomically(file, kReferenceTrans10k);
  const Config c = load_config(file);
  EXPECT_EQ(c.dataset.name, "transparent11");
  EXPECT_FLOAT_EQ(c.dataset.mean[1], 0.456f);
  EXPECT_FLOAT_EQ(c.dataset.std[2], 0.225f);
  EXPECT_EQ(c.dataset.workers, 8);
  EXPECT_EQ(c.train.epochs, 100);
  EXPECT_EQ(c.train.batch_size, 4);
  EXPECT_EQ(c.train.crop_size, (ImageSize{512, 512}));
  EXPECT_EQ(c.train.base_size, 512);
  EXPECT_EQ(c.train.backbone_pretrained_path, "pretrained/pvt_tiny.pth");
  EXPECT_EQ(c.train.model_save_dir, "workdirs/trans10kv2/pvt_tiny_FPT");
  EXPECT_EQ(c.test.batch_size, 4);
  EXPECT_EQ(c.test.crop_size, (ImageSize{512, 512}));
  EXPECT_EQ(c.test.test_model_path, "workdirs/trans10kv2/pvt_tiny_FPT/best_model.pth");
  EXPECT_EQ(c.solver.optimizer, "adamw");
  EXPECT_DOUBLE_EQ(c.solver.lr, 1e-4);
  EXPECT_DOUBLE_EQ(decoder_learning_rate(c), 1e-3);
  EXPECT_DOUBLE_EQ(c.solver.poly_power, 0.9);
  EXPECT_EQ(c.model.model_name, "PVT_FPT");
  EXPECT_EQ(model_architecture(c), "pvt_tiny");
  EXPECT_FALSE(is_dual_head(c));
  ASSERT_TRUE(c.aug.crop.has_value());
  EXPECT_FALSE(*c.aug.crop);
  EXPECT_FALSE(uses_scale_crop(c));
  EXPECT_THAT(c.keys_without_effect, Contains("TRAIN.APEX"));
  EXPECT_EQ(c.sources.back(), file.string());
}

TEST(ConfigTest, EveryShippedConfigLoads) {
  int n = 0;
  for (const auto& dir : fs::directory_iterator(source_dir() / "configs")) {
    if (!dir.is_directory()) continue;
    for (const auto& f : list_files(dir.path(), {".yaml"})) {
      SCOPED_TRACE(f.string());
      const Config c = load_config(f);
      EXPECT_FALSE(c.dataset.name.empty());
      EXPECT_NO_THROW(model_architecture(c));
      ++n;
    }
  }
  EXPECT_GE(n, 18);
  const Config city = load_config(source_dir() / "configs" / "cityscapes" / "pvt_v2_mit_small_FPT.yaml");
  EXPECT_EQ(model_architecture(city), "pvtv2_b2");
  EXPECT_EQ(city.model.emb_channels, 128);
  EXPECT_DOUBLE_EQ(city.solver.lr, 5e-5);
  EXPECT_TRUE(uses_scale_crop(city));
  const Config joint = load_config(source_dir() / "configs" / "joint_stan_trans" / "pvt_tiny_FPT.yaml");
  EXPECT_TRUE(is_dual_head(joint));
  EXPECT_EQ(joint.dataset2.name, "stanford2d3d");
}

TEST(ConfigTest, OverridesInTheReferenceStyle) {
  Config c;
  apply_overrides(c, std::vector<std::string>{"SOLVER.LR=0.0002", "TRAIN.CROP_SIZE=(768, 768)", "TEST.SCALES=[0.75, 1.0, 1.25]",
                                              "TEST.FLIP=True", "TEST.CROP_SIZE=None", "MODEL.BACKBONE=mit_b3",
                                              "DATASET.ROOT=/data/city", "TRAIN.EPOCHS=3", "SOLVER.LOSS_NAME=Lovasz"});
  EXPECT_DOUBLE_EQ(c.solver.lr, 2e-4);
  EXPECT_EQ(c.train.crop_size, (ImageSize{768, 768}));
  EXPECT_EQ(c.test.scales, (std::vector<double>{0.75, 1.0, 1.25}));
  EXPECT_TRUE(c.test.flip);
  EXPECT_TRUE(c.test.crop_size.empty());
  EXPECT_EQ(model_architecture(c), "pvtv2_b3");
  EXPECT_EQ(c.dataset.root, "/data/city");
  EXPECT_EQ(c.train.epochs, 3);
  EXPECT_EQ(c.solver.loss_name, "lovasz");
  apply_overrides(c, std::map<std::string, std::string>{{"TRAIN.BATCH_SIZE", "2"}, {"AUG.CROP", "None"}});
  EXPECT_EQ(c.train.batch_size, 2);
  EXPECT_FALSE(c.aug.crop.has_value());
  c.dataset.name = "cityscape";
  EXPECT_TRUE(uses_scale_crop(c));  // unset: the driving dataset's protocol
  set_config_value(c, "TRAIN.CROP_SIZE", "[256, 320]");
  EXPECT_EQ(c.train.crop_size, (ImageSize{256, 320}));
}

TEST(ConfigTest, UnknownKeysAndWrongTypesNameTheFileAndKey) {
  TempDir tmp;
  const fs::path file = tmp.path() / "bad.yaml";
  write_file_atomically(file, "TRAIN:\n  EPOCHS: 10\nSOLVER:\n  LRR: 0.1\n");
  std::string e = error_of([&] { load_config(file); });
  EXPECT_THAT(e, HasSubstr(file.string()));
  EXPECT_THAT(e, HasSubstr("SOLVER.LRR"));
  EXPECT_THAT(e, HasSubstr("SOLVER.LR"));  // the suggestion
  write_file_atomically(file, "TRAIN:\n  EPOCHS: ten\n");
  e = error_of([&] { load_config(file); });
  EXPECT_THAT(e, HasSubstr(file.string()));
  EXPECT_THAT(e, HasSubstr("TRAIN.EPOCHS"));
  EXPECT_THAT(e, HasSubstr("integer"));
  write_file_atomically(file, "TRAIN:\n  CROP_SIZE: (512, abc)\n");
  EXPECT_THAT(error_of([&] { load_config(file); }), HasSubstr("TRAIN.CROP_SIZE"));
  write_file_atomically(file, "DATASET:\n  MEAN: [0.5, 0.5]\n");
  EXPECT_THAT(error_of([&] { load_config(file); }), HasSubstr("DATASET.MEAN"));
  write_file_atomically(file, "AUG:\n  MIRROR: maybe\n");
  EXPECT_THAT(error_of([&] { load_config(file); }), HasSubstr("AUG.MIRROR"));
  write_file_atomically(file, "TRAIN: [1, 2\n");
  EXPECT_THAT(error_of([&] { load_config(file); }), HasSubstr(file.string()));
  write_file_atomically(file, "BOGUS: 1\n");
  EXPECT_THAT(error_of([&] { load_config(file); }), HasSubstr("BOGUS"));
  EXPECT_THAT(error_of([&] { load_config(tmp.path() / "missing.yaml"); }), HasSubstr("missing.yaml"));
  Config c;
  e = error_of([&] { apply_override(c, "SOLVER.LR=fast"); });
  EXPECT_THAT(e, HasSubstr("SOLVER.LR=fast"));
  EXPECT_THAT(e, HasSubstr("number"));
  EXPECT_THAT(error_of([&] { apply_override(c, "SOLVER.LR"); }), HasSubstr("KEY=VALUE"));
  e = error_of([&] { apply_override(c, "SOLVER.LOSS_NAME=focal"); });  // SegmenTron's, not implemented here
  EXPECT_THAT(e, HasSubstr("focal"));
  EXPECT_THAT(e, HasSubstr("lovasz"));
  EXPECT_THAT(error_of([&] { apply_override(c, "MODEL.BACKBONE=resnet50"); model_architecture(c); }), HasSubstr("resnet50"));
}

TEST(ConfigTest, BaseFilesComeFirstAndTheFileStatesWhatDiffers) {
  TempDir tmp;
  fs::create_directories(tmp.path() / "sub");
  write_file_atomically(tmp.path() / "base.yaml",
                        "TRAIN:\n  EPOCHS: 10\n  BATCH_SIZE: 8\nSOLVER:\n  LR: 0.0003\nMODEL:\n  BACKBONE: pvtv2_b1\n");
  write_file_atomically(tmp.path() / "sub" / "lr.yaml", "_BASE_: ../base.yaml\nSOLVER:\n  LR: 0.0002\n");
  // a list, applied in order; names are relative to the file that gives them
  write_file_atomically(tmp.path() / "sub" / "stage.yaml",
                        "_BASE_: [lr.yaml, ../epochs.yaml]\nTRAIN:\n  MODEL_SAVE_DIR: runs/x\n");
  write_file_atomically(tmp.path() / "epochs.yaml", "TRAIN:\n  EPOCHS: 2\n");
  const Config c = load_config(tmp.path() / "sub" / "stage.yaml", {"TRAIN.BATCH_SIZE=4"});
  EXPECT_EQ(c.train.epochs, 2);               // the later base wins
  EXPECT_EQ(c.train.batch_size, 4);           // overrides come last
  EXPECT_DOUBLE_EQ(c.solver.lr, 0.0002);      // the file over its base
  EXPECT_EQ(c.model.backbone, "pvtv2_b1");    // kept from the first base
  EXPECT_EQ(c.train.model_save_dir, "runs/x");
  ASSERT_GE(c.sources.size(), 4u);
  EXPECT_THAT(c.sources[0], HasSubstr("base.yaml"));
  EXPECT_THAT(c.sources[3], HasSubstr("stage.yaml"));
  // the resolved settings have no _BASE_ and load the same
  const std::string yaml = config_to_yaml(c);
  EXPECT_EQ(yaml.find("_BASE_"), std::string::npos);
  Config again;
  apply_config_text(again, yaml, "resolved.yaml");
  EXPECT_EQ(config_to_yaml(again), yaml);

  // errors name the file, the base and what was expected
  write_file_atomically(tmp.path() / "missing.yaml", "_BASE_: nowhere.yaml\n");
  std::string e = error_of([&] { load_config(tmp.path() / "missing.yaml"); });
  EXPECT_THAT(e, HasSubstr("missing.yaml"));
  EXPECT_THAT(e, HasSubstr("nowhere.yaml"));
  EXPECT_THAT(e, HasSubstr("does not exist"));
  write_file_atomically(tmp.path() / "a.yaml", "_BASE_: b.yaml\n");
  write_file_atomically(tmp.path() / "b.yaml", "_BASE_: a.yaml\nTRAIN:\n  EPOCHS: 3\n");
  e = error_of([&] { load_config(tmp.path() / "a.yaml"); });
  EXPECT_THAT(e, HasSubstr("include each other"));
  EXPECT_THAT(e, HasSubstr("b.yaml"));
  write_file_atomically(tmp.path() / "bad.yaml", "_BASE_: {TRAIN: 1}\n");
  EXPECT_THAT(error_of([&] { load_config(tmp.path() / "bad.yaml"); }), HasSubstr("_BASE_ must be a file name"));
}

TEST(ConfigTest, SegmentronKeysWithoutEffectAreAcceptedAndReported) {
  Config c;
  apply_config_text(c,
                    "SEED: 7\nPHASE: train\nDATASET:\n  IGNORE_INDEX: 0\nTRAIN:\n  ITERS: 20000\n  SYNC_BATCH_NORM: True\n"
                    "SOLVER:\n  MOMENTUM: 0.9\n  STEP:\n    DECAY_EPOCH: [10, 20]\n  WARMUP:\n    EPOCHS: 1.5\n"
                    "MODEL:\n  BN_TYPE: BN\n  TRANS4TRANS:\n    embed_dim: 256\n  HRNET:\n    STAGE1:\n      NUM_BLOCKS: [1]\n"
                    "AUG:\n  COLOR_JITTER: None\n  BLUR_PROB: 0.0\nVISUAL:\n  OUTPUT_DIR: ../runs\n",
                    "segmentron.yaml");
  EXPECT_EQ(c.seed, 7u);
  EXPECT_DOUBLE_EQ(c.solver.warmup_epochs, 1.5);
  for (const char* k : {"TRAIN.ITERS", "SOLVER.MOMENTUM", "MODEL.BN_TYPE", "MODEL.TRANS4TRANS", "MODEL.HRNET", "VISUAL.OUTPUT_DIR"})
    EXPECT_THAT(c.keys_without_effect, Contains(k));
  // the reference's photometric keys take effect (None / 0: off)
  EXPECT_THAT(c.keys_without_effect, Not(Contains("AUG.COLOR_JITTER")));
  EXPECT_DOUBLE_EQ(c.aug.color_jitter, 0.0);
  EXPECT_DOUBLE_EQ(c.aug.blur_prob, 0.0);
  EXPECT_THAT(config_keys_without_effect(), Contains("TRAIN.APEX"));
  EXPECT_THAT(config_keys(), Contains("SOLVER.POLY.POWER"));
}

TEST(ConfigTest, OhemIsTheReferenceKeyWithItsTwoSettings) {
  Config c;
  EXPECT_FALSE(c.solver.ohem);
  apply_config_text(c, "SOLVER:\n  OHEM: True\n  OHEM_THRESH: 0.6\n  OHEM_MIN_KEPT: 5000\n", "ohem.yaml");
  EXPECT_TRUE(c.solver.ohem);
  EXPECT_DOUBLE_EQ(c.solver.ohem_thresh, 0.6);
  EXPECT_EQ(c.solver.ohem_min_kept, 5000);
  EXPECT_THAT(c.keys_without_effect, Not(Contains("SOLVER.OHEM")));
  EXPECT_THAT(config_keys_without_effect(), Not(Contains("SOLVER.OHEM")));
  const std::string e = error_of([&] { apply_config_text(c, "SOLVER:\n  OHEM_MIN_KEPT: -3\n", "bad.yaml"); });
  EXPECT_THAT(e, HasSubstr("bad.yaml"));
  EXPECT_THAT(e, HasSubstr("SOLVER.OHEM_MIN_KEPT"));
}

TEST(ConfigTest, YamlRoundTrip) {
  TempDir tmp;
  Config c;
  apply_config_text(c, kReferenceTrans10k, "ref.yaml");
  apply_overrides(c, std::vector<std::string>{"DATASET2.NAME=stanford2d3d", "TEST.SCALES=[0.5, 1.0]", "SEED=99", "SOLVER.OHEM=True"});
  const fs::path out = tmp.path() / "effective.yaml";
  write_file_atomically(out, config_to_yaml(c));
  const Config back = load_config(out);
  EXPECT_EQ(config_to_yaml(back), config_to_yaml(c));
  EXPECT_EQ(back.dataset2.name, "stanford2d3d");
  EXPECT_EQ(back.test.scales, c.test.scales);
  EXPECT_EQ(back.seed, 99u);
  EXPECT_EQ(back.train.crop_size, c.train.crop_size);
  EXPECT_EQ(back.aug.crop, c.aug.crop);
  EXPECT_TRUE(back.test.original_resolution == c.test.original_resolution);
  EXPECT_TRUE(back.solver.ohem);
}

}  // namespace
}  // namespace t4t

#include "t4t/data/from_config.h"

namespace t4t {
namespace {

TEST(ConfigTest, DrivesTheDataPipeline) {
  Config c = load_config(source_dir() / "configs" / "cityscapes" / "pvt_v2_mit_tiny_FPT.yaml",
                         {"TRAIN.CROP_SIZE=(96, 128)", "DATASET.WORKERS=1"});
  const TrainTransformOptions t = train_transform_options(c);
  EXPECT_EQ(t.size, cv::Size(128, 96));  // (H, W) in the file, width x height in OpenCV
  EXPECT_TRUE(t.scale_crop);
  EXPECT_TRUE(t.flip);
  const LoaderOptions l = train_loader_options(c, 1, 2);
  EXPECT_EQ(l.batch_size, 4);
  EXPECT_EQ(l.num_workers, 1);
  EXPECT_EQ(l.rank, 1);
  EXPECT_FLOAT_EQ(l.normalization.mean[0], 0.485f);
  EXPECT_THAT(error_of([&] { make_dataset(c.dataset, "train"); }), HasSubstr("DATASET.ROOT"));
  c.dataset.root = "/nonexistent/cityscapes";
  EXPECT_THAT(error_of([&] { make_dataset(c.dataset, "train"); }), HasSubstr("/nonexistent/cityscapes"));
}

}  // namespace
}  // namespace t4t
