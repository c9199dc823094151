#pragma once
// Walks: a head-mounted camera carried along a corridor, past obstacles and glass walls, towards a
// glass door / glass wall / door at its end, then round the corner into a side corridor.
//
// Each walk is written as a TUM RGB-D sequence plus the ground truth the assistance system and
// sim-bench read:
//   WALK/rgb.txt, WALK/depth.txt             TUM lists ("TIMESTAMP rgb/TIMESTAMP.png")
//   WALK/rgb/TIMESTAMP.png                   colour (camera noise, blur)
//   WALK/depth/TIMESTAMP.png                 16-bit sensor depth, scale 1000 = millimetres (not TUM's 5000),
//                                            0 = no measurement (glass, < 0.5 m, occlusion shadows)
//   WALK/associations.txt                    "T rgb/T.png T depth/T.png"
//   WALK/groundtruth.txt                     TUM trajectory "T tx ty tz qx qy qz qw" (camera x right,
//                                            y down, z forward; world y up, metres)
//   WALK/gt/t/NNNNNN.png                     transparency ids (Trans10K-v2, palette PNG)
//   WALK/gt/g/NNNNNN.png                     general ids (Stanford2D3D 0..12, palette PNG)
//   WALK/gt/depth/NNNNNN.png                 exact depth in millimetres (glass surfaces included)
//   WALK/gt/frames.txt                       "NNNNNN SECONDS" per frame
//   WALK/walk.json                           intrinsics, per-frame pose and the ground-truth distance to
//                                            the nearest glass obstacle along the walking direction
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "t4t/core/fs.h"
#include "t4t/sim/camera.h"
#include "t4t/sim/render.h"

namespace t4t::sim {

struct WalkFrame {
  int index = 0;
  double seconds = 0;  // since the start of the walk
  Camera camera;
  Vec3 direction;      // walking direction (unit, horizontal)
  // Nearest transparent object hit first by the walker's body rays (heights 0.3-1.7 m, +-0.25 m to the
  // sides) along the walking direction within 10 m; -1 = none.
  double glass_distance = -1;
  int glass_object = -1;
  int glass_class = 0;  // Trans10K-v2 id of that object
  // Nearest anything along the same rays (walls, furniture, glass); -1 = none within 10 m.
  double obstacle_distance = -1;
};

struct Walk {
  uint64_t seed = 0, index = 0;
  Scene scene;
  std::vector<WalkFrame> frames;
  RenderOptions render;      // per-walk camera/sensor settings (noise_seed varies per frame)
  // A small-sensor camera's degradation of the colour frames (off by default; t4t/sim/camera.h),
  // applied frame by frame in write_walk with the walker's speed and turning (its seed mixed with the walk's).
  CameraSensorOptions camera;
  std::string end_kind;      // what closes the corridor: glass_door, glass_wall, door
  int end_object = -1;       // its scene object
  double fps = 10;
};

// Walk `walk_index` of a run with `seed` (scene index kWalkIndexBase + walk_index), with `frames`
// frames at `fps`.
Walk generate_walk(uint64_t seed, uint64_t walk_index, int frames, double fps, int height, int width);

// Renders frame `i` of the walk (noise seeded per frame).
RenderedFrame render_walk_frame(const Walk& walk, int i, int threads = 0);

// Writes one walk into `dir` (layout above); `progress(done, total)` after each frame.
void write_walk(const Walk& walk, const fs::path& dir, int threads = 0,
                const std::function<void(int, int)>& progress = {});

struct WalkOptions {
  fs::path out;
  int walks = 1;
  int frames = 100;
  double fps = 10;
  uint64_t seed = 0;
  int height = 240, width = 320;
  int threads = 0;
  uint64_t first_walk = 0;  // walk indices first_walk .. first_walk + walks - 1
  CameraSensorOptions camera;  // --camera: every walk's Walk::camera
  std::function<void(int, int)> progress;  // frames done, frames total
};

// OUT/walk_NNN/ for each walk, and OUT/README.md describing the layout.
void write_walks(const WalkOptions& options);

// The TUM timestamp text of frame i ("12.300000").
std::string walk_timestamp(double seconds);

}  // namespace t4t::sim
