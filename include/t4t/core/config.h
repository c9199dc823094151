#pragma once
// Run settings from YAML files in the layout of the reference Trans4Trans project (SegmenTron's
// config: top-level DATASET, DATASET2, TRAIN, TEST, SOLVER, MODEL, AUG, ...), which are accepted as
// they are, mapped onto one typed struct, with command-line style overrides ("SOLVER.LR=0.0002").
// An unknown key or a value of the wrong type is a t4t::Error naming the file (or override) and the key.
// A file may start from others with `_BASE_: other.yaml` (or a list; detectron2's key), read relative to
// the file, so that a variant states only the keys it changes.
//
// Defaults follow the paper's protocol (training.md) where SegmenTron's settings.py differs: AdamW
// instead of SGD, 100 epochs, batch 4, 512x512 crops, base size 512, ImageNet mean/std. Every reference
// config file sets these itself, so its meaning does not change.
//
// Reference keys that are accepted but have NO effect here (config_keys_without_effect() lists them):
//   TIME_STAMP, ROOT_PATH, PHASE, VISUAL.OUTPUT_DIR,
//   DATASET.IGNORE_INDEX (labels always use -1 in memory and 255 in files; the reference Stanford2D3D
//     config's 0 only worked around its reader), DATASET.MODE,
//   TRAIN.ITERS (max_iter = epochs x iterations per epoch, as in SegmenTron's trainer),
//   TRAIN.APEX (mixed precision is the runtime's choice), TRAIN.SYNC_BATCH_NORM,
//   SOLVER.MOMENTUM (no SGD), SOLVER.STEP.*, SOLVER.AUX, SOLVER.AUX_WEIGHT, SOLVER.LOSS_NAME
//     (the loss is cross-entropy with the ignore id; SOLVER.OHEM selects its hard-pixel variant),
//   MODEL.BACKBONE_SCALE, MODEL.MULTI_LOSS_WEIGHT, MODEL.DEFAULT_GROUP_NUMBER, MODEL.DEFAULT_EPSILON,
//   MODEL.BN_TYPE, MODEL.BN_EPS_FOR_ENCODER, MODEL.BN_EPS_FOR_DECODER, MODEL.OUTPUT_STRIDE,
//   MODEL.BN_MOMENTUM, and every key under the other models' sections (MODEL.DANET, MODEL.DEEPLABV3_PLUS,
//   MODEL.UNET, MODEL.OCNet, MODEL.ENCNET, MODEL.CCNET, MODEL.CGNET, MODEL.POINTREND, MODEL.HRNET,
//   MODEL.TRANSLAB, MODEL.TRANS4TRANS),
//   DATASET2.MEAN/STD/WORKERS/... (the first dataset's values are used).
// Keys of ours (not in the reference): DATASET.ROOT, DATASET.CONDITION (ACDC), DATASET.LABEL_MAPS_DIR
// (Stanford2D3D JSON maps), DATASET.AREA5_BOTH, DATASET.NUM_CLASSES ("folder"), DATASET2.ROOT,
// TEST.SPLIT, TEST.ORIGINAL_RESOLUTION, TRAIN.LOG_ITER, SOLVER.OHEM_THRESH, SOLVER.OHEM_MIN_KEPT,
// AUG.CORRUPT_PROB, AUG.CORRUPT_MAX_SEVERITY, AUG.CORRUPT_NAMES (SegmenTron's AUG.COLOR_JITTER, AUG.BLUR_PROB
// and AUG.BLUR_RADIUS take effect as there; none of them is part of the paper's protocol).
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace t4t {

// height x width, as SegmenTron's (H, W) tuples; 0 x 0 = not set (TEST.CROP_SIZE: None).
struct ImageSize {
  int height = 0, width = 0;
  bool empty() const { return height <= 0 || width <= 0; }
  bool operator==(const ImageSize& o) const { return height == o.height && width == o.width; }
};

struct DatasetConfig {
  std::string name;   // DATASET.NAME: trans10k (reference: transparent11), stanford2d3d, cityscapes
                      // (reference: cityscape), acdc, dadaseg, cityscapes+acdc, folder
  std::string root;   // DATASET.ROOT (ours): the dataset's root folder
  std::array<float, 3> mean{0.485f, 0.456f, 0.406f};  // DATASET.MEAN, RGB on [0, 1]
  std::array<float, 3> std{0.229f, 0.224f, 0.225f};   // DATASET.STD
  int workers = 8;            // DATASET.WORKERS: loader threads (the trainer caps it at the cores)
  std::string condition = "all";  // DATASET.CONDITION (ours): ACDC fog/night/rain/snow/all
  std::string label_maps_dir;     // DATASET.LABEL_MAPS_DIR (ours): Stanford2D3D JSON maps
  bool area5_both = false;        // DATASET.AREA5_BOTH (ours): Stanford2D3D val/test on 5a+5b
  int num_classes = 0;            // DATASET.NUM_CLASSES (ours): for "folder"
  int batch_size = 0;             // DATASET2.BATCH_SIZE (ours): the second head's batch per process;
                                  // 0: TRAIN.BATCH_SIZE (the first dataset always uses TRAIN.BATCH_SIZE)
  bool empty() const { return name.empty(); }
};

struct TrainSection {
  int epochs = 100;                     // TRAIN.EPOCHS
  int batch_size = 4;                   // TRAIN.BATCH_SIZE (per process)
  ImageSize crop_size{512, 512};        // TRAIN.CROP_SIZE: the training size
  int base_size = 512;                  // TRAIN.BASE_SIZE: for the random scale of AUG.CROP
  std::string model_save_dir = "workdirs/";   // TRAIN.MODEL_SAVE_DIR
  std::string log_save_dir;                   // TRAIN.LOG_SAVE_DIR (empty: model_save_dir)
  std::string pretrained_model_path;          // TRAIN.PRETRAINED_MODEL_PATH: whole-model init
  bool backbone_pretrained = true;            // TRAIN.BACKBONE_PRETRAINED
  std::string backbone_pretrained_path;       // TRAIN.BACKBONE_PRETRAINED_PATH: ImageNet PVT checkpoint
  std::string resume_model_path;              // TRAIN.RESUME_MODEL_PATH
  int snapshot_epoch = 1;                     // TRAIN.SNAPSHOT_EPOCH: snapshot every N epochs
  int log_iter = 10;                          // TRAIN.LOG_ITER (ours): log line every N iterations
};

struct SolverSection {
  std::string optimizer = "adamw";  // SOLVER.OPTIMIZER (only adamw/adam here)
  double lr = 1e-4;                 // SOLVER.LR: encoder learning rate
  double epsilon = 1e-8;            // SOLVER.EPSILON
  double weight_decay = 1e-4;       // SOLVER.WEIGHT_DECAY
  double decoder_lr_factor = 10.0;  // SOLVER.DECODER_LR_FACTOR
  std::string lr_scheduler = "poly";  // SOLVER.LR_SCHEDULER (poly)
  double poly_power = 0.9;            // SOLVER.POLY.POWER
  double warmup_epochs = 0.0;         // SOLVER.WARMUP.EPOCHS
  double warmup_factor = 1.0 / 3;     // SOLVER.WARMUP.FACTOR
  std::string warmup_method = "linear";  // SOLVER.WARMUP.METHOD (linear, constant)
  bool ohem = false;                     // SOLVER.OHEM: hard pixels only (t4t/train/loss.h)
  double ohem_thresh = 0.7;              // SOLVER.OHEM_THRESH (ours; SegmenTron's fixed 0.7)
  int64_t ohem_min_kept = 0;             // SOLVER.OHEM_MIN_KEPT (ours): 0 = 1/16 of the labelled pixels
  std::string loss_name;                 // SOLVER.LOSS_NAME: "" cross-entropy, "lovasz" Lovász-softmax
                                         // (SOLVER.OHEM wins over it, as in SegmenTron)
};

struct TestSection {
  std::string test_model_path;   // TEST.TEST_MODEL_PATH
  int batch_size = 1;            // TEST.BATCH_SIZE
  ImageSize crop_size;           // TEST.CROP_SIZE: evaluation size (None: the image's own size)
  std::vector<double> scales{1.0};  // TEST.SCALES: multi-scale testing
  bool flip = false;             // TEST.FLIP: add the mirrored image
  std::string split = "val";     // TEST.SPLIT (ours)
  bool original_resolution = false;  // TEST.ORIGINAL_RESOLUTION (ours): score at the label's size
};

struct ModelSection {
  std::string model_name;  // MODEL.MODEL_NAME: PVT_FPT, PVTV2_MIT_FPT, PVT_FPT_JOINT, PVTV2_FPT_JOINT
  std::string backbone;    // MODEL.BACKBONE: pvt_tiny/small/medium, mit_b1/b2/b3 (= pvtv2_b1..b3)
  int emb_channels = 64;   // MODEL.EMB_CHANNELS: the decoder's embedding width E
};

struct AugSection {
  bool mirror = true;         // AUG.MIRROR: random horizontal flip
  std::optional<bool> crop;   // AUG.CROP: random scale + pad + crop; unset: the dataset decides
                              // (on for the driving datasets, off for Trans10K-v2/Stanford2D3D)
  // Photometric augmentation (t4t/data/corrupt.h), all off by default (None / 0):
  double color_jitter = 0;    // AUG.COLOR_JITTER: brightness, contrast, saturation factors in [1-j, 1+j]
  double blur_prob = 0;       // AUG.BLUR_PROB: Gaussian blur with this probability
  double blur_radius = 0;     // AUG.BLUR_RADIUS: its sigma in pixels (0: U(0, 1) per image)
  double corrupt_prob = 0;    // AUG.CORRUPT_PROB: one corruption of the benchmark suite with this probability
  int corrupt_max_severity = 3;           // AUG.CORRUPT_MAX_SEVERITY: its severity drawn from 1..this (1..5)
  std::vector<std::string> corrupt_names; // AUG.CORRUPT_NAMES: the corruptions drawn from (empty: the whole suite)
  bool condition = false;     // AUG.CONDITION: every training image through the input conditioning
                              // (t4t/data/condition.h) after the augmentation, as t4t assist feeds the model
};

struct Config {
  uint64_t seed = 1024;       // SEED
  DatasetConfig dataset;      // DATASET
  DatasetConfig dataset2;     // DATASET2: the second head's dataset for dual-head joint training
  TrainSection train;         // TRAIN
  SolverSection solver;       // SOLVER
  TestSection test;           // TEST
  ModelSection model;         // MODEL
  AugSection aug;             // AUG
  // Where the settings came from, and the keys that were given but have no effect here (to log).
  std::vector<std::string> sources;
  std::vector<std::string> keys_without_effect;
};
// One struct serves training and evaluation.
using TrainConfig = Config;
using EvalConfig = Config;

// Reads a YAML file onto the defaults (or onto `base`), then applies "KEY=VALUE" overrides.
Config load_config(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});
void apply_config_file(Config& config, const std::filesystem::path& file);
// Parses YAML text (as if it were the file `source_name`; a _BASE_ in it is read relative to that name).
void apply_config_text(Config& config, const std::string& yaml_text, const std::string& source_name);
// "SOLVER.LR=0.0002": the value is YAML ("[0.5, 0.5, 0.5]", "(512, 512)", "True", "None").
void apply_override(Config& config, const std::string& key_equals_value);
void apply_overrides(Config& config, const std::vector<std::string>& key_equals_values);
void apply_overrides(Config& config, const std::map<std::string, std::string>& values);
// Sets one key from a YAML value text; `source` names where it came from in errors.
void set_config_value(Config& config, const std::string& key, const std::string& value_yaml,
                      const std::string& source = "override");

// The full settings as YAML in the reference layout (written beside each run for reproducibility;
// loading it gives the same Config).
std::string config_to_yaml(const Config& config);
// Every key that is accepted ("TRAIN.EPOCHS", ...); keys under a section of other models show as
// "MODEL.DANET.*".
std::vector<std::string> config_keys();
std::vector<std::string> config_keys_without_effect();

// The model architecture the settings ask for: "pvt_tiny", ..., "pvtv2_b1".."pvtv2_b3" (mit_bN and
// pvt_v2_bN are read as pvtv2_bN). Throws t4t::Error naming the value when unknown.
std::string model_architecture(const Config& config);
// Dual-head joint training: MODEL_NAME ends in _JOINT or DATASET2.NAME is set.
bool is_dual_head(const Config& config);
// AUG.CROP, or the dataset's protocol when it is unset (driving datasets: scale-pad-crop).
bool uses_scale_crop(const Config& config);
// The decoder learning rate: SOLVER.LR x SOLVER.DECODER_LR_FACTOR.
double decoder_learning_rate(const Config& config);

}  // namespace t4t
