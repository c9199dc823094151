#pragma once
// Appearance randomisation of generated views (issue 42: a model that survives a real camera). The
// standard appearance is what every generated dataset had so far; the wide one re-draws, after the
// world is built, everything a real building and camera vary that the labels do not depend on:
//
//   materials  colours over the whole hue circle and from near black to near white, patterns swapped
//              (flat, checker, stripes, noise, tiles), pattern scales and highlights; glass tints
//              (clear, green, blue, grey, amber) and reflectivity
//   lights     one colour temperature per view from 2200 K (sodium-warm) to 8000 K (overcast-cool),
//              strength x0.3..2 (log-uniform), a coloured lamp now and then, extra lamps near the
//              camera, the ambient light x0.3..2 with its own tint
//   camera     exposure x0.6..1.8, white balance off by up to 25%, colour noise up to 10 grey levels,
//              defocus and horizontal motion blur
//
// Geometry, camera pose and labels stay exactly those of the standard view (a test checks it), so a
// dataset of seed S in both appearances has the same masks. The draws come from a stream of their
// own (Rng::for_scene(seed, index, 4)): a standard view is unchanged by this option's existence.
#include <string>

#include "t4t/sim/builder.h"
#include "t4t/sim/render.h"

namespace t4t::sim {

enum class Appearance { standard, wide };

// "standard" or "wide"; anything else is an Error naming the value and the choices.
Appearance parse_appearance(const std::string& name);
const char* appearance_name(Appearance a);

// The wide appearance's re-draw of a built scene's materials, lights and ambient light and of the
// camera effects in `render` (noise and glass seeds kept). `camera_position` places the extra lamps.
void widen_appearance(Scene& scene, RenderOptions& render, const Vec3& camera_position, Rng& rng);

}  // namespace t4t::sim
