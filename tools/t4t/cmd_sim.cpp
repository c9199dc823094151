// t4t sim: the synthetic indoor world with glass.
//   t4t sim dataset --format trans10k|stanford2d3d --out DIR --train N --val N --test N --size HxW --seed S
//   t4t sim walk --out DIR --walks N --frames F --fps 10 --seed S --size HxW
//   t4t sim preview --seed S --out PNG [--size HxW]
#include <cmath>
#include <cstdint>
#include <iostream>
#include <string>

#include <fmt/format.h>

#include "command.h"
#include "t4t/core/error.h"
#include "t4t/core/image_io.h"
#include "t4t/core/progress.h"
#include "t4t/data/classes.h"
#include "t4t/sim/dataset.h"
#include "t4t/sim/walk.h"
#include "t4t/sim/world.h"

namespace t4t::cli {
namespace {

struct SimDatasetArgs {
  std::string format = "trans10k", out, size = "256x256", label_maps, appearance = "standard";
  int train = 100, val = 20, test = 20, threads = 0;
  double room_views = 0.0;
  double walk_views = 0.0;
  uint64_t seed = 0;
  std::string prefer;  // comma-separated Trans10K-v2 class names or ids
  int candidates = 0;
};

// "--prefer eyeglass,cup,shelf" (names as in t4t/data/classes.h, or ids) -> Trans10K-v2 ids
std::vector<int> parse_preferred_classes(const std::string& list) {
  const ClassSet& trans = class_set("trans10k");
  std::vector<int> ids;
  for (std::string item : split(list, ',')) {
    const size_t b = item.find_first_not_of(' '), e = item.find_last_not_of(' ');
    if (b == std::string::npos) continue;
    item = item.substr(b, e - b + 1);
    int id = -1;
    for (size_t c = 0; c < trans.class_names.size(); ++c)
      if (trans.class_names[c] == item) id = static_cast<int>(c);
    if (id < 0 && item.find_first_not_of("0123456789") == std::string::npos && item.size() < 4) id = std::stoi(item);
    if (id < 1 || id > 11) {
      std::string known;
      for (size_t c = 1; c < trans.class_names.size(); ++c) known += (c > 1 ? ", " : "") + trans.class_names[c];
      throw Error("--prefer: '" + item + "' is not a transparent Trans10K-v2 class; expected a name (" + known +
                  ") or an id 1..11");
    }
    ids.push_back(id);
  }
  check(!ids.empty(), "--prefer: no class given in '" + list + "'");
  return ids;
}

struct SimWalkArgs {
  std::string out, size = "240x320";
  int walks = 1, frames = 100, threads = 0;
  double fps = 10;
  uint64_t seed = 0, first = 0;
  bool camera = false;   // --camera: the small-sensor camera's degradation (t4t/sim/camera.h)
  int camera_jpeg = 60;  // --camera-jpeg
};

struct SimPreviewArgs {
  std::string out = "sim_preview.png", size = "240x320";
  uint64_t seed = 0;
  int threads = 0;
};

int run_sim_dataset(const SimDatasetArgs& a) {
  const auto [h, w] = parse_size(a.size);
  sim::DatasetOptions o;
  o.format = a.format;
  o.out = a.out;
  o.train = a.train;
  o.val = a.val;
  o.test = a.test;
  o.height = h;
  o.width = w;
  o.seed = a.seed;
  o.threads = a.threads;
  o.stanford_label_maps_dir = a.label_maps;
  o.room_views = a.room_views;
  o.walk_views = a.walk_views;
  o.appearance = sim::parse_appearance(a.appearance);
  if (!a.prefer.empty()) o.prefer_classes = parse_preferred_classes(a.prefer);
  o.candidates = a.candidates;
  check(a.format == "trans10k" || a.format == "stanford2d3d",
        "--format: '" + a.format + "' is not a generated dataset format; expected trans10k or stanford2d3d");
  check(a.train >= 0 && a.val >= 0 && a.test >= 0, "--train/--val/--test must be >= 0");
  check(a.train + a.val + a.test > 0, "nothing to generate: --train, --val and --test are all 0");
  ProgressBar bar("sim dataset " + a.format, sim::rendered_images(o), "img");
  o.progress = [&bar](int, int) { bar.advance(1); };
  sim::write_dataset(o);
  bar.finish();
  std::cout << fmt::format("wrote {} {} images ({} train, {} val, {} test, {}x{}) to {}\n", a.train + a.val + a.test,
                           a.format, a.train, a.val, a.test, h, w, a.out);
  if (!o.prefer_classes.empty())
    std::cout << fmt::format("the {} train images were chosen from {} rendered scenes, those showing '{}' first\n", a.train,
                             a.candidates, a.prefer);
  return 0;
}

int run_sim_walk(const SimWalkArgs& a) {
  const auto [h, w] = parse_size(a.size);
  sim::WalkOptions o;
  o.out = a.out;
  o.walks = a.walks;
  o.frames = a.frames;
  o.fps = a.fps;
  o.seed = a.seed;
  o.height = h;
  o.width = w;
  o.threads = a.threads;
  o.first_walk = a.first;
  o.camera.enabled = a.camera;
  o.camera.jpeg_quality = a.camera_jpeg;
  check(a.camera_jpeg >= 0 && a.camera_jpeg <= 100, "--camera-jpeg must be in 0..100 (0: no compression), got " + std::to_string(a.camera_jpeg));
  check(a.walks >= 1, "--walks must be >= 1");
  check(a.frames >= 1, "--frames must be >= 1");
  check(a.fps > 0 && std::isfinite(a.fps), "--fps must be a finite number > 0");
  ProgressBar bar("sim walk", static_cast<int64_t>(a.walks) * a.frames, "frame");
  o.progress = [&bar](int, int) { bar.advance(1); };
  sim::write_walks(o);
  bar.finish();
  std::cout << fmt::format("wrote {} walk(s) of {} frames at {} fps ({}x{}) to {} (depth PNGs in millimetres)\n", a.walks,
                           a.frames, a.fps, h, w, a.out);
  return 0;
}

int run_sim_preview(const SimPreviewArgs& a) {
  const auto [h, w] = parse_size(a.size);
  const cv::Mat image = sim::preview_image(a.seed, h, w, a.threads);
  write_image(a.out, image);
  std::cout << fmt::format("wrote {} (rows: room view, close-up view; columns: colour | sensor depth | "
                           "transparency mask | general mask)\n",
                           a.out);
  return 0;
}

}  // namespace

T4T_COMMAND(sim) {
  static SimDatasetArgs dataset_args;
  static SimWalkArgs walk_args;
  static SimPreviewArgs preview_args;
  CLI::App* sim = app.add_subcommand("sim", "synthetic indoor RGB-D world with glass: datasets, walks, previews");
  sim->require_subcommand(1);

  CLI::App* ds = sim->add_subcommand("dataset", "write a generated dataset in the Trans10K-v2 or Stanford2D3D layout");
  ds->add_option("--format", dataset_args.format, "trans10k (close-ups of glass) or stanford2d3d (room views)")
      ->capture_default_str();
  ds->add_option("--out", dataset_args.out, "output root folder")->required();
  ds->add_option("--train", dataset_args.train, "training images")->capture_default_str();
  ds->add_option("--val", dataset_args.val, "validation images")->capture_default_str();
  ds->add_option("--test", dataset_args.test, "test images")->capture_default_str();
  ds->add_option("--size", dataset_args.size, "image size HEIGHTxWIDTH")->capture_default_str();
  ds->add_option("--seed", dataset_args.seed, "world seed")->capture_default_str();
  ds->add_option("--threads", dataset_args.threads, "rendering threads (0 = all cores)")->capture_default_str();
  ds->add_option("--room-views", dataset_args.room_views,
                 "trans10k: fraction 0..1 of images that are whole-room views instead of close-ups")
      ->capture_default_str();
  ds->add_option("--walk-views", dataset_args.walk_views,
                 "fraction 0..1 of images that are frames of corridor walks (a head-mounted camera walking towards "
                 "glass doors and walls; walks of their own, never sim-bench's)")
      ->capture_default_str();
  ds->add_option("--appearance", dataset_args.appearance,
                 "standard, or wide: materials, lights and camera effects re-drawn over a wider range (textures, "
                 "colours, lamp colour and strength, exposure, white balance, noise, blur); the same scenes and labels")
      ->capture_default_str();
  ds->add_option("--prefer", dataset_args.prefer,
                 "trans10k: keep first the train scenes that show any of these classes (names or ids, "
                 "comma-separated, e.g. eyeglass,cup,shelf), chosen from --candidates rendered scenes");
  ds->add_option("--candidates", dataset_args.candidates, "with --prefer: how many train scenes to render and choose from")
      ->capture_default_str();
  ds->add_option("--label-maps", dataset_args.label_maps,
                 "folder with semantic_labels.json and name2label.json (default: shared/data/stanford2d3d)");
  ds->callback([] { exit_code() = run_sim_dataset(dataset_args); });

  CLI::App* wk = sim->add_subcommand("walk", "write walks as TUM RGB-D sequences with ground-truth masks, depth and poses");
  wk->add_option("--out", walk_args.out, "output folder (walk_NNN/ inside)")->required();
  wk->add_option("--walks", walk_args.walks, "number of walks")->capture_default_str();
  wk->add_option("--frames", walk_args.frames, "frames per walk")->capture_default_str();
  wk->add_option("--fps", walk_args.fps, "frames per second")->capture_default_str();
  wk->add_option("--seed", walk_args.seed, "world seed")->capture_default_str();
  wk->add_option("--first", walk_args.first, "index of the first walk (walk_NNN numbering)")->capture_default_str();
  wk->add_option("--size", walk_args.size, "frame size HEIGHTxWIDTH")->capture_default_str();
  wk->add_option("--threads", walk_args.threads, "rendering threads (0 = all cores)")->capture_default_str();
  wk->add_flag("--camera", walk_args.camera,
               "degrade the colour frames as a small-sensor webcam does: auto-exposure lag, noise growing in the dark, "
               "motion blur from the walker's speed, MJPEG compression");
  wk->add_option("--camera-jpeg", walk_args.camera_jpeg, "with --camera: MJPEG quality (0: none)")->capture_default_str();
  wk->callback([] { exit_code() = run_sim_walk(walk_args); });

  CLI::App* pv = sim->add_subcommand("preview", "write colour | depth | masks side by side for one seed");
  pv->add_option("--seed", preview_args.seed, "world seed")->capture_default_str();
  pv->add_option("--out", preview_args.out, "output PNG")->capture_default_str();
  pv->add_option("--size", preview_args.size, "view size HEIGHTxWIDTH")->capture_default_str();
  pv->add_option("--threads", preview_args.threads, "rendering threads (0 = all cores)")->capture_default_str();
  pv->callback([] { exit_code() = run_sim_preview(preview_args); });
}

}  // namespace t4t::cli
