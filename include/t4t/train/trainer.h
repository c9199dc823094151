#pragma once
// Training by the published protocol (../shared/spec/training.md): cross-entropy with the ignore id
// (or its hard-pixel variant, SOLVER.OHEM: t4t/train/loss.h),
// AdamW with the decoders at 10x the encoder's learning rate, a poly schedule stepped every
// iteration, the best checkpoint by validation mIoU and periodic snapshots to resume from, dual-head
// joint training on two datasets, and data-parallel training over several processes/machines.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "t4t/core/config.h"
#include "t4t/model/config.h"
#include "t4t/train/distributed.h"

namespace t4t {

struct TrainOptions {
  Config config;                 // settings (datasets, TRAIN, SOLVER, TEST, AUG, MODEL, SEED)
  ModelConfig model;             // architecture; classes are set from the dataset(s) when empty
  std::string out_dir;           // checkpoints, log, plot, the settings used
  std::string resume;            // a snapshot to continue from (weights, optimiser, schedule, RNG)
  std::string pretrained;        // an ImageNet PVT checkpoint for the encoder
  std::string init_weights;      // a whole-model checkpoint to start from (fine-tuning; TRAIN.PRETRAINED_MODEL_PATH):
                                 // tensors of another shape (a head with other classes) keep their fresh values
  DistributedOptions distributed;
  int64_t stop_after_iterations = -1;  // stop (with a snapshot) after this many iterations in total; -1: run to the end
  bool validate = true;          // score the validation split after every epoch
  int threads = 0;               // intra-op threads (0: as set; the CLI: one per available core)
  int loader_workers = 2;        // data-loading threads
  bool progress = true;
  bool save_every_rank = false;  // ranks > 0 also write final_rankR.pth (to check they agree)
};

struct EpochRecord {
  int64_t epoch = 0;
  double loss = 0;                 // mean training loss of the epoch
  std::vector<double> miou;        // validation mIoU per head (empty when not validated)
};

struct TrainResult {
  int64_t iterations = 0;          // iterations done in total (also counting those before a resume)
  int64_t max_iterations = 0;
  bool finished = false;           // reached max_iterations (not stopped early or interrupted)
  double best_miou = -1;           // the best validation score (mean over heads)
  std::vector<EpochRecord> history;
  std::string best_checkpoint, last_snapshot, final_weights;
};

// Runs a whole training. Ctrl-C (SIGINT/SIGTERM) ends it after the current iteration with a snapshot.
TrainResult train(const TrainOptions& options);

// The poly schedule: base * (1 - iteration / max_iterations)^power.
double poly_learning_rate(double base, int64_t iteration, int64_t max_iterations, double power);

// The learning-rate factor of SegmenTron's WarmupPolyLR: during the first warmup_iterations it goes
// linearly from warmup_factor to 1 ("linear") or stays at warmup_factor ("constant"); after them the
// poly decay runs over the remaining iterations. warmup_iterations = 0 is the plain poly schedule.
double warmup_poly_factor(int64_t iteration, int64_t max_iterations, int64_t warmup_iterations, double warmup_factor,
                          const std::string& warmup_method, double power);

}  // namespace t4t
