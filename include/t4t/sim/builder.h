#pragma once
// Building blocks of the synthetic indoor world: random numbers, materials, rooms with openings
// (doors, glass doors, windows, glass walls), furniture of the Stanford2D3D classes and transparent
// things of the Trans10K-v2 classes, all as composites of boxes and vertical frusta.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "t4t/sim/scene.h"

namespace t4t::sim {

// Deterministic random numbers: std::mt19937_64 with our own (portable) distributions, so a seed
// gives the same world on every standard library.
class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  // The generator of scene `index` of a run with `seed` (independent streams per scene).
  static Rng for_scene(uint64_t seed, uint64_t index, uint64_t stream = 0);
  uint64_t next() { return engine_(); }
  double uniform(double lo = 0, double hi = 1) { return lo + (hi - lo) * ((engine_() >> 11) * (1.0 / 9007199254740992.0)); }
  int integer(int lo, int hi) { return lo + static_cast<int>((engine_() >> 11) % static_cast<uint64_t>(hi - lo + 1)); }  // inclusive
  bool chance(double p) { return uniform() < p; }
  double normal(double mean = 0, double stddev = 1);
  template <class T> const T& pick(const std::vector<T>& v) { return v[integer(0, static_cast<int>(v.size()) - 1)]; }

 private:
  std::mt19937_64 engine_;
};

uint64_t mix_seed(uint64_t x);

// The colour of hue h (0..1, wrapping), saturation s and value v (0..1) in linear light, so that the
// renderer's gamma gives back the chosen colour.
Vec3 hsv_linear(double h, double s, double v);

// A placement frame on the floor: origin (x, z) and a yaw; local +z is "forward" (into the room for
// things standing at a wall), local +x is "right".
struct Placement {
  double x = 0, z = 0, yaw = 0;
  Vec3 at(double lx, double ly, double lz) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {x + c * lx - s * lz, ly, z + s * lx + c * lz};
  }
};

enum class WallSide { south = 0, north = 1, west = 2, east = 3 };  // z = z0, z = z1, x = x0, x = x1

enum class OpeningKind { empty, wooden_door, glass_door, window, glass_wall };

// A hole in a wall and what fills it. `center` is measured along the wall (world x for south/north,
// world z for west/east); bottom/top in metres above the floor.
struct Opening {
  OpeningKind kind = OpeningKind::empty;
  double center = 0, width = 1, bottom = 0, top = 2.1;
  int object = -1;  // filled in by SceneBuilder::room
};

struct RoomSpec {
  double x0 = 0, x1 = 4, z0 = 0, z1 = 4, height = 2.8;
  double wall_thickness = 0.15;
  std::vector<Opening> openings[4];  // per WallSide
  bool skip_wall[4] = {false, false, false, false};  // built by a neighbouring room
  int floor_material = -1, wall_material = -1, ceiling_material = -1;  // -1 = random
};

// An axis-aligned rectangle of floor (or of a table top) that something occupies.
struct Footprint {
  double x0, z0, x1, z1;
  bool overlaps(const Footprint& o, double margin = 0) const {
    return x0 < o.x1 + margin && o.x0 < x1 + margin && z0 < o.z1 + margin && o.z0 < z1 + margin;
  }
};

// A horizontal surface things can stand on (table tops, shelves).
struct Surface {
  Placement frame;  // centre of the surface, yaw of its sides
  double half_width = 0.5, half_depth = 0.3, height = 0.75;
};

class SceneBuilder {
 public:
  explicit SceneBuilder(Rng& rng) : rng_(rng) {}
  Scene& scene() { return scene_; }
  Rng& rng() { return rng_; }
  // Builds the acceleration structure and hands the scene over.
  Scene finish();

  // ---- primitives
  int material(const Material& m);
  int object(uint8_t trans, uint8_t general, const std::string& kind);
  int box(int object, int material, const Vec3& center, const Vec3& half, double yaw = 0);
  int frustum(int object, int material, double x, double z, double y0, double y1, double r0, double r1);
  // A box given in a placement frame (center in local coordinates, extra yaw).
  int box_at(int object, int material, const Placement& f, const Vec3& local_center, const Vec3& half, double yaw = 0);

  // ---- random materials
  Vec3 random_color(double h_lo, double h_hi, double s_lo, double s_hi, double v_lo, double v_hi);
  int wall_material();
  int floor_material();
  int ceiling_material();
  int wood_material();
  int metal_material();
  int fabric_material();
  int plastic_material();
  int paint_material(const Vec3& color, double specular = 0.1);
  int pane_glass_material();    // doors, walls, windows: thin, small offset
  int vessel_glass_material();  // cups, bottles, bowls, jars: curved, bends the view
  int plastic_glass_material(); // storage boxes: milky

  // ---- structure
  // Floor, ceiling and walls (with openings and what fills them) of an axis-aligned room.
  void room(RoomSpec& spec);
  // Outdoor backdrop (ground and buildings; rays that leave the world see the sky) seen through
  // windows; nothing is placed within `clear_radius` of `center`.
  void outdoors(const Vec3& center, double clear_radius);
  void ceiling_light(double x, double z, double ceiling_height, const Vec3& color, double range);
  // Fillers of an opening; `f` sits at the opening's bottom centre in the wall's middle plane, local
  // +z pointing into the room that owns the wall.
  int glass_door(const Placement& f, double width, double height, double depth);
  int wooden_door(const Placement& f, double width, double height, double depth);
  int window(const Placement& f, double width, double bottom, double top, double depth);
  // A glass wall of framed panels. `door_panel`: which panel (from local -x, 0-based) is a glass door,
  // -1 for none, kRandomDoorPanel to let the builder choose (about a third of the walls of three or
  // more panels). A door stands door-high (2.0-2.3 m) under a transom rail and a fixed pane, as glass
  // partitions are built, so that a door differs from the wall beside it by more than its handles.
  static constexpr int kRandomDoorPanel = -2;
  int glass_wall(const Placement& f, double width, double height, double depth, int door_panel = kRandomDoorPanel);

  // ---- furniture (Stanford2D3D classes); `f` at the floor centre, local +z = front
  Surface table(const Placement& f, double width, double depth, double height);
  void chair(const Placement& f);
  void sofa(const Placement& f, double width);
  std::vector<Surface> bookcase(const Placement& f, double width, double height, double depth);
  void board(const Placement& f, double width, double height, double bottom);  // f on the wall face
  void column(double x, double z, double size, double height, bool round);
  void beam(double x0, double z0, double x1, double z1, double ceiling_height, double drop, double width);
  void clutter_on_floor(const Placement& f);  // bin, box, plant, printer ...
  void clutter_on_surface(const Surface& s, double lx, double lz);  // book, laptop, mug ...

  // ---- transparent things (Trans10K-v2 classes); (x, z, y) of the base centre
  int cup(double x, double z, double y);
  int bowl(double x, double z, double y);
  int bottle(double x, double z, double y);
  int jar(double x, double z, double y);
  int eyeglasses(double x, double z, double y, double yaw);
  int storage_box(const Placement& f, double y, double width, double depth, double height);
  int tank(const Placement& f, double y, double width, double depth, double height);
  int freezer(const Placement& f, double width, double height, double depth);
  int glass_shelf(const Placement& f, double width, double height, double depth);
  // A random small transparent thing (cup, bowl, bottle, jar, eyeglasses) on a surface; returns its object.
  int transparent_on_surface(const Surface& s, double lx, double lz, int trans_class = -1);

  // Footprints taken so far on the floor (furniture), for placement without overlaps.
  std::vector<Footprint>& footprints() { return footprints_; }
  bool floor_free(const Footprint& f, double margin = 0.1) const;

 private:
  Rng& rng_;
  Scene scene_;
  std::vector<Footprint> footprints_;
};

// Footprint of a w x d rectangle centred at f (any yaw: its axis-aligned bounds).
Footprint footprint_of(const Placement& f, double width, double depth);

}  // namespace t4t::sim
