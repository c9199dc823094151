// t4t train: the published training protocol; single or dual head, one or many processes (flags, or a
// launcher's environment: RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT, LOCAL_RANK; docs/install.md).
#include <algorithm>
#include <iostream>

#include <fmt/format.h>

#include "command.h"
#include "model_args.h"
#include "t4t/core/config.h"
#include "t4t/core/error.h"
#include "t4t/runtime/inference.h"
#include "t4t/train/distributed.h"
#include "t4t/train/trainer.h"

namespace t4t::cli {
namespace {
struct TrainArgs {
  std::string config, dataset, data_root, dataset2, data_root2, model, size, out, resume, pretrained, init, master = "127.0.0.1:29500";
  std::string classes, backend = "auto";
  int epochs = 0, batch = 0, emb = 0, rank = 0, world_size = 1, threads = 0, workers = 2;
  double lr = 0;
  int64_t stop_after = -1;
  bool no_validate = false, save_every_rank = false;
  double drop_path = 0.1;
  std::vector<std::string> overrides;
  const CLI::Option *rank_flag = nullptr, *world_size_flag = nullptr, *master_flag = nullptr, *threads_flag = nullptr;
};

int run_train(const TrainArgs& a) {
  Config cfg = a.config.empty() ? Config{} : load_config(a.config);
  if (!a.dataset.empty()) cfg.dataset.name = a.dataset;
  if (!a.data_root.empty()) cfg.dataset.root = a.data_root;
  if (!a.dataset2.empty()) cfg.dataset2.name = a.dataset2;
  if (!a.data_root2.empty()) cfg.dataset2.root = a.data_root2;
  if (!cfg.dataset2.name.empty() && cfg.dataset2.root.empty()) throw Error("--dataset2 needs --data-root2");
  if (!a.size.empty()) {
    const auto [h, w] = parse_size(a.size);
    cfg.train.crop_size = {static_cast<int>(h), static_cast<int>(w)};
    cfg.train.base_size = static_cast<int>(std::max(h, w));
  }
  // through the config's own checks: a negative, NaN or infinite value is refused naming the flag
  if (a.epochs != 0) set_config_value(cfg, "TRAIN.EPOCHS", std::to_string(a.epochs), "--epochs");
  if (a.batch != 0) set_config_value(cfg, "TRAIN.BATCH_SIZE", std::to_string(a.batch), "--batch");
  if (a.lr != 0) set_config_value(cfg, "SOLVER.LR", fmt::format("{}", a.lr), "--lr");
  apply_overrides(cfg, a.overrides);
  TrainOptions o;
  o.model.encoder = encoder_from(a.model, cfg);
  o.model.classes.clear();
  if (!a.classes.empty()) o.model.classes = parse_int_list(a.classes, "--classes");
  o.model.emb = a.emb > 0 ? a.emb : cfg.model.emb_channels;
  o.model.drop_path = a.drop_path;
  o.config = cfg;
  o.out_dir = !a.out.empty() ? a.out : cfg.train.model_save_dir;
  o.resume = !a.resume.empty() ? a.resume : cfg.train.resume_model_path;
  o.pretrained = !a.pretrained.empty() ? a.pretrained : (cfg.train.backbone_pretrained ? cfg.train.backbone_pretrained_path : "");
  o.init_weights = !a.init.empty() ? a.init : cfg.train.pretrained_model_path;
  o.distributed.rank = a.rank;
  o.distributed.world_size = a.world_size;
  o.distributed.master = a.master;
  o.distributed.backend = a.backend;
  // a launcher's environment (torchrun, SLURM scripts, Kubernetes operators) where the flags are absent
  const LauncherEnvironment env = launcher_environment();
  auto given = [](const CLI::Option* f) { return f != nullptr && f->count() > 0; };
  o.distributed = with_launcher_environment(o.distributed, env, {given(a.rank_flag), given(a.world_size_flag), given(a.master_flag)});
  o.threads = a.threads;
  if (env.any()) {
    // the machine's cores shared out among its workers, unless --threads says otherwise
    if (!given(a.threads_flag) && env.local_world_size && *env.local_world_size > 1)
      o.threads = std::max(1, available_cpus() / *env.local_world_size);
    std::cerr << fmt::format("t4t train: rank {} of {} (local rank {}), rendezvous at {}{}{}, from the launcher's environment "
                             "where no flag was given\n",
                             o.distributed.rank, o.distributed.world_size, o.distributed.local_rank, o.distributed.master,
                             o.distributed.external_store ? " (the launcher's store)" : "",
                             o.threads > 0 ? fmt::format(", {} threads", o.threads) : "");
  }
  o.stop_after_iterations = a.stop_after;
  o.validate = !a.no_validate;
  o.loader_workers = a.workers;
  o.save_every_rank = a.save_every_rank;
  const TrainResult r = train(o);
  std::cout << fmt::format("{} {} of {} iterations; best validation mIoU {}; outputs in '{}'\n",
                           r.finished ? "finished" : "stopped after", r.iterations, r.max_iterations,
                           r.best_miou >= 0 ? fmt::format("{:.2f}%", 100 * r.best_miou) : "n/a", o.out_dir);
  return 0;
}
}  // namespace

T4T_COMMAND(train) {
  static TrainArgs args;
  CLI::App* cmd = app.add_subcommand("train", "train a model by the published protocol (single/dual head, distributed)");
  cmd->add_option("--config", args.config, "YAML settings (the reference project's config files are accepted)");
  cmd->add_option("--dataset", args.dataset, "trans10k, stanford2d3d, cityscapes, acdc[_COND], dadaseg, cityscapes+acdc, folder");
  cmd->add_option("--data-root", args.data_root, "the dataset's root folder");
  cmd->add_option("--dataset2", args.dataset2, "second head's dataset (dual-head joint training)");
  cmd->add_option("--data-root2", args.data_root2, "the second dataset's root folder");
  cmd->add_option("--model", args.model, "encoder (default: the config's MODEL.BACKBONE, else pvt_tiny)");
  cmd->add_option("--classes", args.classes, "classes per head (default: from the datasets)");
  cmd->add_option("--emb", args.emb, "decoder embedding width (default: MODEL.EMB_CHANNELS, 64)");
  cmd->add_option("--size", args.size, "training size HEIGHTxWIDTH (TRAIN.CROP_SIZE)");
  cmd->add_option("--epochs", args.epochs, "TRAIN.EPOCHS");
  cmd->add_option("--batch", args.batch, "batch size per process (TRAIN.BATCH_SIZE)");
  cmd->add_option("--lr", args.lr, "encoder learning rate (SOLVER.LR); decoders use 10x");
  cmd->add_option("--out", args.out, "output folder (checkpoints, train.log, training.png)");
  cmd->add_option("--resume", args.resume, "continue from a snapshot (snapshot_last.pth)");
  cmd->add_option("--pretrained", args.pretrained, "ImageNet-pretrained PVT checkpoint for the encoder");
  cmd->add_option("--init", args.init,
                  "start from this whole-model checkpoint (fine-tuning; TRAIN.PRETRAINED_MODEL_PATH); "
                  "tensors of another shape stay fresh");
  args.rank_flag = cmd->add_option("--rank", args.rank, "this process's rank (distributed; default: $RANK, else 0)")
                       ->capture_default_str();
  args.world_size_flag = cmd->add_option("--world-size", args.world_size, "number of processes (distributed; default: $WORLD_SIZE, else 1)")
                             ->capture_default_str();
  args.master_flag = cmd->add_option("--master", args.master,
                                     "rank 0's ADDRESS:PORT for the rendezvous (default: $MASTER_ADDR:$MASTER_PORT, else this)")
                         ->capture_default_str();
  cmd->add_option("--backend", args.backend, "distributed backend: auto, gloo, nccl (CUDA builds)")->capture_default_str();
  args.threads_flag = cmd->add_option("--threads", args.threads,
                                      "intra-op threads (0: one per available core, shared among $LOCAL_WORLD_SIZE workers)");
  cmd->add_option("--workers", args.workers, "data-loading threads")->capture_default_str();
  cmd->add_option("--set", args.overrides, "override a setting, e.g. --set SOLVER.LR=2e-4 (repeatable)");
  cmd->add_option("--stop-after", args.stop_after, "stop with a snapshot after N iterations in total");
  cmd->add_flag("--no-validate", args.no_validate, "skip the validation after each epoch");
  cmd->add_option("--drop-path", args.drop_path, "encoder stochastic-depth rate (0 for bitwise-reproducible runs)")
      ->capture_default_str();
  cmd->add_flag("--save-every-rank", args.save_every_rank, "every rank writes its final weights (final_rankR.pth)");
  cmd->callback([] { exit_code() = run_train(args); });
}

}  // namespace t4t::cli
