#include "t4t/train/trainer.h"

#include <ATen/core/Generator.h>
#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <csignal>
#include <fstream>

#include <fmt/format.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "t4t/checkpoint/checkpoint.h"
#include "t4t/core/error.h"
#include "t4t/core/fs.h"
#include "t4t/core/progress.h"
#include "t4t/data/dataset.h"
#include "t4t/data/from_config.h"
#include "t4t/data/loader.h"
#include "t4t/eval/evaluate.h"
#include "t4t/eval/plot.h"
#include "t4t/runtime/inference.h"
#include "t4t/runtime/predict.h"
#include "t4t/train/loss.h"

namespace t4t {

using pickle::Value;
using pickle::ValuePtr;

double poly_learning_rate(double base, int64_t iteration, int64_t max_iterations, double power) {
  if (max_iterations <= 0) return base;
  const double progress = std::min(1.0, static_cast<double>(iteration) / static_cast<double>(max_iterations));
  return base * std::pow(1.0 - progress, power);
}

double warmup_poly_factor(int64_t iteration, int64_t max_iterations, int64_t warmup_iterations, double warmup_factor,
                          const std::string& warmup_method, double power) {
  if (warmup_iterations > 0 && iteration < warmup_iterations) {
    if (warmup_method == "constant") return warmup_factor;
    const double alpha = static_cast<double>(iteration) / static_cast<double>(warmup_iterations);
    return warmup_factor * (1.0 - alpha) + alpha;
  }
  // after the warm-up, the poly decay runs over the iterations that remain (SegmenTron's WarmupPolyLR)
  const int64_t w = std::max<int64_t>(0, std::min(warmup_iterations, max_iterations));
  return poly_learning_rate(1.0, iteration - w, max_iterations - w, power);
}

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) { g_interrupted = true; }

struct SignalGuard {
  using Handler = void (*)(int);
  Handler old_int, old_term;
  SignalGuard() {
    g_interrupted = false;
    old_int = std::signal(SIGINT, on_interrupt);
    old_term = std::signal(SIGTERM, on_interrupt);
  }
  ~SignalGuard() {
    std::signal(SIGINT, old_int);
    std::signal(SIGTERM, old_term);
  }
};

// One head's data: its training loader and validation set.
struct HeadData {
  std::shared_ptr<const SegmentationDataset> train, val;
  std::unique_ptr<DataLoader> loader;
};

HeadData make_head_data(const DatasetConfig& d, const Config& cfg, const TrainOptions& o, bool validate) {
  check(!d.name.empty(), "no dataset given (--dataset or DATASET.NAME)");
  check(!d.root.empty(), "no data root given for dataset '" + d.name + "' (--data-root or DATASET.ROOT)");
  HeadData h;
  h.train = std::shared_ptr<const SegmentationDataset>(make_dataset(d, "train"));
  if (validate) h.val = std::shared_ptr<const SegmentationDataset>(make_dataset(d, "val"));
  LoaderOptions lo = train_loader_options(cfg, o.distributed.rank, o.distributed.world_size, o.loader_workers);
  lo.num_workers = o.loader_workers;
  lo.normalization = normalization(d);  // each dataset its own mean/std
  if (d.batch_size > 0) lo.batch_size = d.batch_size;  // DATASET2.BATCH_SIZE
  try {
    h.loader = std::make_unique<DataLoader>(h.train, make_train_transform(train_transform_options(cfg)), lo);
  } catch (const Error& e) {  // the loader knows the reader's name, not which folder it read
    throw Error("dataset '" + d.name + "' at '" + d.root + "': " + e.what());
  }
  return h;
}

torch::Tensor batch_input(const Batch& b) {
  check(!b.pixels.empty() && !b.targets.empty(), "training batches need images and labels of one size");
  return torch::from_blob(const_cast<float*>(b.pixels.data()), {b.size(), 3, b.height, b.width}, torch::kFloat32).clone();
}
torch::Tensor batch_targets(const Batch& b) {
  return torch::from_blob(const_cast<int64_t*>(b.targets.data()), {b.size(), b.height, b.width}, torch::kInt64).clone();
}

// Cross-entropy summed over this process's labelled pixels, divided by the labelled pixels of all
// processes: summing the gradients over processes then gives exactly the single-process mean.
// With OHEM each process picks its own hard pixels (as SegmenTron does per GPU). The Lovász loss is
// each process's own batch's, averaged over the processes (also per GPU in SegmenTron).
torch::Tensor head_loss(Trans4Trans& model, size_t head, const std::vector<torch::Tensor>& features,
                        const torch::Tensor& targets, DistributedContext& dist, int64_t H, int64_t W,
                        const OhemOptions& ohem, bool lovasz) {
  torch::Tensor logits = model->decode(head, features, H, W);
  if (lovasz) return lovasz_softmax_loss(logits, targets) / static_cast<double>(dist.world_size());
  PixelLossSum l = cross_entropy_sum(logits, targets, ohem);
  dist.all_reduce_sum(l.count);
  const double n = l.count.item<double>();
  return n > 0 ? l.sum / n : l.sum * 0.0;
}

// ---- snapshots: weights, optimiser, schedule position, RNG, history --------------------------

ValuePtr optimizer_state(torch::optim::AdamW& opt) {
  StateDict tensors;  // "<index>.exp_avg" / "<index>.exp_avg_sq", read back with state_dict_from
  auto steps = Value::dictionary(true);
  int64_t index = 0;
  for (auto& group : opt.param_groups())
    for (auto& p : group.params()) {
      auto it = opt.state().find(c10::guts::to_string(p.unsafeGetTensorImpl()));
      if (it != opt.state().end()) {
        auto& s = static_cast<torch::optim::AdamWParamState&>(*it->second);
        tensors.entries.emplace_back(std::to_string(index) + ".exp_avg", s.exp_avg());
        tensors.entries.emplace_back(std::to_string(index) + ".exp_avg_sq", s.exp_avg_sq());
        steps->set(std::to_string(index), Value::integer(s.step()));
      }
      ++index;
    }
  auto o = Value::dictionary(false);
  o->set("tensors", state_dict_value(tensors));
  o->set("steps", steps);
  return o;
}

void restore_optimizer_state(torch::optim::AdamW& opt, const ValuePtr& o, const std::string& source) {
  check(o && o->kind == pickle::Kind::Dict && o->get("tensors") && o->get("steps"),
        "'" + source + "' has no optimiser state: is it a snapshot written by t4t train?");
  const StateDict tensors = state_dict_from(o->get("tensors"), source);
  const ValuePtr steps = o->get("steps");
  int64_t index = 0;
  for (auto& group : opt.param_groups())
    for (auto& p : group.params()) {
      const std::string k = std::to_string(index++);
      const at::Tensor* m = tensors.find(k + ".exp_avg");
      const at::Tensor* v = tensors.find(k + ".exp_avg_sq");
      const ValuePtr step = steps->get(k);
      if (!m || !v || !step) continue;
      check(m->sizes() == p.sizes() && v->sizes() == p.sizes(),
            "'" + source + "': optimiser state " + k + " does not fit the model's parameter");
      auto state = std::make_unique<torch::optim::AdamWParamState>();
      state->step(step->i);
      state->exp_avg(m->clone());
      state->exp_avg_sq(v->clone());
      opt.state()[c10::guts::to_string(p.unsafeGetTensorImpl())] = std::move(state);
    }
}

struct Progress {
  int64_t iteration = 0;       // iterations done
  int64_t epoch = 0;           // current epoch
  int64_t batch_in_epoch = 0;  // batches of the current epoch already done
  double best_miou = -1;
  std::vector<EpochRecord> history;
  std::vector<double> loss_x, loss_y;  // for the plot
};

void save_snapshot(const std::string& path, Trans4Trans& model, torch::optim::AdamW& opt, const Progress& p,
                   const Config& cfg) {
  auto root = Value::dictionary(false);
  root->set("state_dict", state_dict_value(module_state_dict(*model)));
  root->set("optimizer", optimizer_state(opt));
  root->set("iteration", Value::integer(p.iteration));
  root->set("epoch", Value::integer(p.epoch));
  root->set("batch_in_epoch", Value::integer(p.batch_in_epoch));
  root->set("best_miou", Value::floating(p.best_miou));
  root->set("rng_state", Value::from_tensor(at::detail::getDefaultCPUGenerator().get_state()));
  auto arch = Value::dictionary(false);
  arch->set("encoder", Value::string(model->config.encoder));
  std::vector<ValuePtr> classes;
  for (int c : model->config.classes) classes.push_back(Value::integer(c));
  arch->set("classes", Value::list(classes));
  arch->set("emb", Value::integer(model->config.emb));
  root->set("architecture", arch);
  root->set("config_yaml", Value::string(config_to_yaml(cfg)));
  std::vector<ValuePtr> hist;
  for (const auto& e : p.history) {
    auto h = Value::dictionary(false);
    h->set("epoch", Value::integer(e.epoch));
    h->set("loss", Value::floating(e.loss));
    std::vector<ValuePtr> m;
    for (double x : e.miou) m.push_back(Value::floating(x));
    h->set("miou", Value::list(m));
    hist.push_back(h);
  }
  root->set("history", Value::list(hist));
  write_torch_file(path, *root);
}

void load_snapshot(const std::string& path, Trans4Trans& model, torch::optim::AdamW& opt, Progress& p) {
  const ValuePtr root = read_torch_file(path);
  load_into(*model, state_dict_from(root, path), /*strict=*/true, path);
  restore_optimizer_state(opt, root->get("optimizer"), path);
  auto int_of = [&](const char* key) {
    const ValuePtr v = root->get(key);
    check(v && v->kind == pickle::Kind::Int, "'" + path + "' has no '" + key + "': is it a snapshot written by t4t train?");
    return v->i;
  };
  p.iteration = int_of("iteration");
  p.epoch = int_of("epoch");
  p.batch_in_epoch = int_of("batch_in_epoch");
  if (const ValuePtr b = root->get("best_miou"); b && b->kind == pickle::Kind::Float) p.best_miou = b->f;
  if (const ValuePtr r = root->get("rng_state"); r && r->kind == pickle::Kind::Tensor)
  {
    at::Generator generator = at::detail::getDefaultCPUGenerator();  // a handle: shares the default generator
    generator.set_state(r->tensor);
  }
  if (const ValuePtr h = root->get("history"); h && h->kind == pickle::Kind::List)
    for (const auto& e : h->items) {
      EpochRecord rec;
      if (auto v = e->get("epoch")) rec.epoch = v->i;
      if (auto v = e->get("loss")) rec.loss = v->f;
      if (auto v = e->get("miou"))
        for (const auto& m : v->items) rec.miou.push_back(m->f);
      p.history.push_back(rec);
    }
}

std::shared_ptr<spdlog::logger> make_logger(const std::string& out_dir, bool main) {
  std::vector<spdlog::sink_ptr> sinks;
  auto console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  console->set_level(spdlog::level::warn);  // the progress bar shows the rest
  sinks.push_back(console);
  if (main) sinks.push_back(std::make_shared<spdlog::sinks::basic_file_sink_mt>(out_dir + "/train.log", false));
  auto logger = std::make_shared<spdlog::logger>("train", sinks.begin(), sinks.end());
  logger->set_level(spdlog::level::info);
  logger->flush_on(spdlog::level::info);
  return logger;
}

}  // namespace

TrainResult train(const TrainOptions& o) {
  const Config& cfg = o.config;
  check(!o.out_dir.empty(), "no output folder given (--out)");
  check(cfg.train.epochs > 0, "TRAIN.EPOCHS must be at least 1, got " + std::to_string(cfg.train.epochs));
  check(cfg.train.batch_size > 0, "TRAIN.BATCH_SIZE must be at least 1, got " + std::to_string(cfg.train.batch_size));
  check_input_size(cfg.train.crop_size.height, cfg.train.crop_size.width);
  check(cfg.solver.warmup_epochs >= 0 && cfg.solver.warmup_epochs <= cfg.train.epochs,
        fmt::format("SOLVER.WARMUP.EPOCHS must be between 0 and TRAIN.EPOCHS ({}), got {}", cfg.train.epochs,
                    cfg.solver.warmup_epochs));
  check(cfg.solver.warmup_factor > 0 && cfg.solver.warmup_factor <= 1,
        fmt::format("SOLVER.WARMUP.FACTOR must be in (0, 1], got {}", cfg.solver.warmup_factor));
  check(cfg.solver.ohem_thresh > 0 && cfg.solver.ohem_thresh <= 1,
        fmt::format("SOLVER.OHEM_THRESH must be a probability in (0, 1], got {}", cfg.solver.ohem_thresh));
  const OhemOptions ohem{cfg.solver.ohem, cfg.solver.ohem_thresh, cfg.solver.ohem_min_kept};
  const bool lovasz = cfg.solver.loss_name == "lovasz" && !ohem.enabled;  // SegmenTron: OHEM comes first
  DistributedContext dist(o.distributed);
  if (o.threads > 0) torch::set_num_threads(o.threads);
  ensure_directory(o.out_dir);
  auto log = make_logger(o.out_dir, dist.is_main());
  SignalGuard signals;

  // data
  std::vector<HeadData> heads;
  heads.push_back(make_head_data(cfg.dataset, cfg, o, o.validate));
  if (!cfg.dataset2.empty()) heads.push_back(make_head_data(cfg.dataset2, cfg, o, o.validate));

  // model
  ModelConfig mc = o.model;
  if (mc.classes.empty())
    for (const auto& h : heads) mc.classes.push_back(h.train->num_classes());
  check(mc.classes.size() == heads.size(), "the model has " + std::to_string(mc.classes.size()) + " head(s) but " +
                                               std::to_string(heads.size()) + " dataset(s) are given");
  for (size_t k = 0; k < heads.size(); ++k)
    check(mc.classes[k] == heads[k].train->num_classes(),
          fmt::format("head {} has {} classes but dataset '{}' has {}", k + 1, mc.classes[k], heads[k].train->name(),
                      heads[k].train->num_classes()));
  Trans4Trans model(mc);
  initialize_weights(model, cfg.seed);
  if (!o.pretrained.empty()) {
    const LoadReport r = load_pretrained_encoder(model, o.pretrained);
    log->info("encoder initialised from '{}': {} tensors; not used: {}", o.pretrained, r.loaded, r.unexpected.size());
  }
  if (!o.init_weights.empty()) {
    // as SegmenTron's PRETRAINED_MODEL_PATH: every tensor of the same name and shape, the rest stays as initialised
    const LoadReport r = load_into(*model, load_state_dict(o.init_weights), false, o.init_weights);
    check(r.loaded > 0, "'" + o.init_weights + "' has no tensor of this model (" + r.summary() +
                            "); expected a checkpoint of a " + mc.encoder + " model");
    log->info("model initialised from '{}': {} tensors; kept fresh: {} missing, {} of another shape; not used: {}",
              o.init_weights, r.loaded, r.missing.size(), r.mismatched.size(), r.unexpected.size());
    for (const auto& m : r.mismatched) log->warn("not loaded (other shape): {}", m);
  }
  model->train();

  // optimiser: the decoders learn at decoder_lr_factor x the encoder's rate
  const double encoder_lr = cfg.solver.lr, decoder_lr = decoder_learning_rate(cfg);
  std::vector<torch::optim::OptimizerParamGroup> groups;
  groups.emplace_back(model->encoder_parameters(), std::make_unique<torch::optim::AdamWOptions>(encoder_lr));
  groups.emplace_back(model->decoder_parameters(), std::make_unique<torch::optim::AdamWOptions>(decoder_lr));
  torch::optim::AdamW opt(std::move(groups), torch::optim::AdamWOptions(encoder_lr)
                                                .eps(cfg.solver.epsilon)
                                                .weight_decay(cfg.solver.weight_decay));
  for (auto& g : opt.param_groups()) {
    auto& go = static_cast<torch::optim::AdamWOptions&>(g.options());
    go.eps(cfg.solver.epsilon).weight_decay(cfg.solver.weight_decay);
  }

  const int64_t per_epoch = heads[0].loader->batches_per_epoch();
  const int64_t max_iter = per_epoch * cfg.train.epochs;
  const auto warmup_iter = static_cast<int64_t>(std::llround(cfg.solver.warmup_epochs * static_cast<double>(per_epoch)));
  Progress p;
  if (!o.resume.empty()) {
    load_snapshot(o.resume, model, opt, p);
    log->info("resumed from '{}' at iteration {} (epoch {}, batch {})", o.resume, p.iteration, p.epoch + 1, p.batch_in_epoch);
  }
  {
    // every process starts from rank 0's weights
    std::vector<torch::Tensor> params;
    for (auto& t : model->parameters()) params.push_back(t);
    torch::NoGradGuard ng;
    dist.broadcast(params);
  }
  if (dist.is_main()) write_file_atomically(o.out_dir + "/config.yaml", config_to_yaml(cfg));
  log->info("training {} on {} ({} samples{}), {} epochs x {} iterations, batch {}{} x {} process(es), lr {} / {}",
            mc.describe(), heads[0].train->name(), heads[0].train->size(),
            heads.size() > 1 ? fmt::format(" + {} with {}", heads[1].train->name(), heads[1].train->size()) : "",
            cfg.train.epochs, per_epoch, cfg.train.batch_size,
            heads.size() > 1 ? fmt::format(" + {}", heads[1].loader->options().batch_size) : "", dist.world_size(),
            encoder_lr, decoder_lr);
  if (cfg.solver.loss_name == "lovasz" && ohem.enabled)
    log->warn("SOLVER.LOSS_NAME 'lovasz' is not used: SOLVER.OHEM is on and comes first, as in SegmenTron");
  if (lovasz) log->info("loss: Lovász-softmax over the classes present in each batch");
  if (ohem.enabled)
    log->info("loss: OHEM cross-entropy, the pixels with p(true class) <= {} and at least {} per batch", ohem.thresh,
              ohem.min_kept > 0 ? std::to_string(ohem.min_kept) + " pixels" : std::string("a sixteenth of the labelled pixels"));

  TrainResult result;
  result.max_iterations = max_iter;
  const std::string best_path = o.out_dir + "/best.pth", snapshot_path = o.out_dir + "/snapshot_last.pth";
  auto write_snapshot = [&] {
    if (dist.is_main()) save_snapshot(snapshot_path, model, opt, p, cfg);
    result.last_snapshot = snapshot_path;
  };
  auto finish = [&](bool finished) {
    result.iterations = p.iteration;
    result.finished = finished;
    result.best_miou = p.best_miou;
    result.history = p.history;
    if (std::ifstream(best_path).good()) result.best_checkpoint = best_path;
    return result;
  };

  ProgressBar bar("train", max_iter - p.iteration, "it");
  for (; p.epoch < cfg.train.epochs; ++p.epoch, p.batch_in_epoch = 0) {
    for (auto& h : heads) h.loader->start_epoch(p.epoch);
    // a snapshot taken mid-epoch continues where it stopped (the order is a function of the epoch)
    for (int64_t skip = 0; skip < p.batch_in_epoch; ++skip)
      for (auto& h : heads) h.loader->next();
    double loss_sum = 0;
    int64_t loss_n = 0;
    while (p.batch_in_epoch < per_epoch) {
      std::vector<std::optional<Batch>> batches;
      for (auto& h : heads) {
        auto b = h.loader->next();
        if (!b && &h != &heads[0]) {  // the second dataset cycles when it is shorter
          h.loader->start_epoch(p.epoch + 1000003);
          b = h.loader->next();
        }
        batches.push_back(std::move(b));
      }
      if (!batches[0]) break;
      const double factor = warmup_poly_factor(p.iteration, max_iter, warmup_iter, cfg.solver.warmup_factor,
                                               cfg.solver.warmup_method, cfg.solver.poly_power);
      opt.param_groups()[0].options().set_lr(encoder_lr * factor);
      opt.param_groups()[1].options().set_lr(decoder_lr * factor);

      // each head learns only from batches of its own dataset; the encoder gets gradients from all
      torch::Tensor loss;
      for (size_t k = 0; k < heads.size(); ++k) {
        const torch::Tensor x = batch_input(*batches[k]);
        const torch::Tensor y = batch_targets(*batches[k]);
        const std::vector<torch::Tensor> features = model->encoder->forward(x);
        torch::Tensor l = head_loss(model, k, features, y, dist, x.size(2), x.size(3), ohem, lovasz);
        loss = loss.defined() ? loss + l : l;
      }
      opt.zero_grad();
      loss.backward();
      if (dist.active()) {
        std::vector<torch::Tensor> grads;
        for (auto& t : model->parameters())
          if (t.grad().defined()) grads.push_back(t.grad());
        dist.all_reduce_sum(grads);
      }
      opt.step();

      double loss_value = loss.item<double>();
      if (dist.active()) {
        torch::Tensor lv = torch::tensor({loss_value}, torch::kFloat64);
        dist.all_reduce_sum(lv);
        loss_value = lv.item<double>();  // per-process parts of the global mean add up to it
      }
      if (!std::isfinite(loss_value)) {
        write_snapshot();
        throw Error(fmt::format("the loss became {} at iteration {}: lower the learning rate (snapshot kept at '{}')",
                                loss_value, p.iteration, snapshot_path));
      }
      loss_sum += loss_value;
      ++loss_n;
      ++p.iteration;
      ++p.batch_in_epoch;
      p.loss_x.push_back(static_cast<double>(p.iteration));
      p.loss_y.push_back(loss_value);
      if (o.progress) bar.advance(1, fmt::format("epoch {}/{} loss {:.4f} lr {:.2e}", p.epoch + 1, cfg.train.epochs,
                                                 loss_value, encoder_lr * factor));
      if (cfg.train.log_iter > 0 && p.iteration % cfg.train.log_iter == 0)
        log->info("epoch {} iteration {}/{} loss {:.5f} lr {:.3e}", p.epoch + 1, p.iteration, max_iter, loss_value,
                  encoder_lr * factor);
      if (g_interrupted || (o.stop_after_iterations >= 0 && p.iteration >= o.stop_after_iterations)) {
        write_snapshot();
        log->warn("{} at iteration {}: snapshot written to '{}'; continue with --resume {}",
                  g_interrupted ? "interrupted" : "stopped", p.iteration, snapshot_path, snapshot_path);
        bar.finish();
        return finish(false);
      }
    }
    EpochRecord rec;
    rec.epoch = p.epoch + 1;
    rec.loss = loss_n ? loss_sum / loss_n : 0;
    if (o.validate) {
      model->eval();
      for (size_t k = 0; k < heads.size(); ++k) {
        EvalOptions eo;
        eo.size = cv::Size(cfg.train.crop_size.width, cfg.train.crop_size.height);
        eo.rank = dist.rank();
        eo.world_size = dist.world_size();
        eo.num_workers = o.loader_workers;
        eo.progress = false;
        ConfusionMatrix m = evaluate(heads[k].val, make_batch_predictor(model, k, PredictOptions{}), eo);
        if (dist.active()) {
          // int64 counts, summed exactly
          torch::Tensor counts = torch::from_blob(m.counts().data(), {static_cast<int64_t>(m.counts().size())}, torch::kInt64).clone();
          dist.all_reduce_sum(counts);
          std::memcpy(m.counts().data(), counts.data_ptr<int64_t>(), m.counts().size() * sizeof(int64_t));
        }
        rec.miou.push_back(m.mean_iou());
        log->info("epoch {} head {} ({}): val mIoU {:.2f}%, pixel accuracy {:.2f}%", rec.epoch, k + 1,
                  heads[k].val->name(), 100 * m.mean_iou(), 100 * m.pixel_accuracy());
      }
      model->train();
      double mean = 0;
      for (double v : rec.miou) mean += v / rec.miou.size();
      if (mean > p.best_miou) {
        p.best_miou = mean;
        if (dist.is_main()) {
          save_state_dict(best_path, module_state_dict(*model), true,
                          {{"epoch", Value::integer(rec.epoch)}, {"miou", Value::floating(mean)}});
        }
        log->info("new best mIoU {:.2f}% at epoch {}: '{}'", 100 * mean, rec.epoch, best_path);
      }
    }
    p.history.push_back(rec);
    const bool last = p.epoch + 1 == cfg.train.epochs;
    p.batch_in_epoch = per_epoch;
    if (last || (cfg.train.snapshot_epoch > 0 && (p.epoch + 1) % cfg.train.snapshot_epoch == 0)) {
      // the snapshot points at the start of the next epoch
      ++p.epoch;
      p.batch_in_epoch = 0;
      write_snapshot();
      --p.epoch;
    }
    if (dist.is_main()) {
      std::vector<double> ex, ey;
      for (const auto& e : p.history)
        if (!e.miou.empty()) {
          double mean = 0;
          for (double v : e.miou) mean += v / e.miou.size();
          ex.push_back(static_cast<double>(e.epoch));
          ey.push_back(mean);
        }
      try {
        write_training_plot(o.out_dir + "/training.png", p.loss_x, p.loss_y, ex, ey);
      } catch (const Error& e) {
        log->warn("plot not written: {}", e.what());
      }
    }
  }
  bar.finish();
  // the weights at the end: final.pth (rank 0), final_rankR.pth for the others on request
  const std::string final_path =
      dist.is_main() ? o.out_dir + "/final.pth" : o.out_dir + "/final_rank" + std::to_string(dist.rank()) + ".pth";
  if (dist.is_main() || o.save_every_rank) {
    save_state_dict(final_path, module_state_dict(*model), true, {{"epoch", Value::integer(cfg.train.epochs)}});
    result.final_weights = final_path;
  }
  log->info("finished {} iterations; best mIoU {:.2f}%", p.iteration, 100 * std::max(0.0, p.best_miou));
  return finish(true);
}

}  // namespace t4t
