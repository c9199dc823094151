#pragma once
// Room layout helpers shared by the view generator (world.cpp) and the walks (walk.cpp).
#include <vector>

#include "t4t/sim/builder.h"

namespace t4t::sim {

// Objects created while furnishing, by class, so cameras can be aimed at them.
struct Targets {
  std::vector<int> by_trans[12];
  std::vector<int> by_general[13];
  void add(const Scene& s, int object) {
    if (object < 0) return;
    const SceneObject& o = s.objects[object];
    if (o.trans > 0 && o.trans < 12) by_trans[o.trans].push_back(object);
    if (o.general < 13) by_general[o.general].push_back(object);
  }
};

struct FurnishOptions {
  double amount = 1.0;      // scales how much furniture is placed
  int focus_trans = -1;     // make sure at least one of these exists (things only)
  int focus_general = -1;   // make sure at least one of these exists (furniture classes)
  bool keep_center_free = false;  // leave a walking lane along z through the room centre
  double lane_half_width = 0.6;
};

// A room behind wall `side` of `r` (same extent along that wall), sharing the wall (`r` builds it).
RoomSpec neighbour_of(const RoomSpec& r, int side, double depth);

// Ceiling lights in a grid and the ambient term.
void light_room(SceneBuilder& b, const RoomSpec& room, Scene& scene);

// Reserves the floor in front of doors and glass walls (so they stay visible and passable).
void reserve_openings(SceneBuilder& b, const RoomSpec& room);

// Furniture, clutter and transparent things inside `room`.
void furnish_room(SceneBuilder& b, const RoomSpec& room, const FurnishOptions& options);

// The objects of the built scene whose centre lies inside `room` (margin in metres), by class.
Targets collect_targets(const Scene& scene, const RoomSpec& room, double margin = 0.0);

}  // namespace t4t::sim
