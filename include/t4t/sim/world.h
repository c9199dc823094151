#pragma once
// Procedural indoor views: a room (with neighbouring rooms behind glass, the outdoors behind
// windows), its furniture and glass things, and a camera. Scene `index` of a run with `seed` is
// always the same world (std::mt19937_64 seeded from (seed, index); no clocks, no random_device).
#include <cstdint>
#include <opencv2/core.hpp>

#include "t4t/sim/appearance.h"
#include "t4t/sim/builder.h"
#include "t4t/sim/render.h"

namespace t4t::sim {

enum class ViewStyle {
  room,     // Stanford2D3D-like: a camera 1.4-1.8 m high somewhere in a room, looking at some class
  closeup,  // Trans10K-v2-like: the camera aimed at one transparent object, which fills much of the view
};

struct SimView {
  Scene scene;
  Camera camera;
  RenderOptions render;   // camera and depth-sensor effects drawn for this view
  int focus_object = -1;  // the object the camera was aimed at, -1 = none
  int focus_class = -1;   // its Trans10K-v2 id (closeup) or Stanford2D3D id (room)
};

// The class a view of `index` is about: views cycle through the classes so that every split of
// 11 (closeup) or 13 (room) views or more contains all of them.
int focus_class_of_index(ViewStyle style, uint64_t index);

// A room world with a camera. `focus_class` < 0 takes focus_class_of_index(style, index). With the wide
// `appearance` its materials, lights and camera effects are re-drawn (t4t/sim/appearance.h); the world,
// the camera pose and so the labels stay those of the standard view.
SimView generate_view(uint64_t seed, uint64_t index, ViewStyle style, int height, int width, int focus_class = -1,
                      Appearance appearance = Appearance::standard);

// render(view.scene, view.camera, view.render) with the given thread count.
RenderedFrame render_view(const SimView& view, int threads = 0);

// colour | sensor depth | transparency mask | general mask, side by side (BGR), of the room view and
// the close-up view of scene `seed` (two rows).
cv::Mat preview_image(uint64_t seed, int height, int width, int threads = 0);

}  // namespace t4t::sim
