#pragma once
// The synthetic world as a list of primitives (yaw-rotated boxes and vertical frusta/cylinders) with
// materials, lights and the labels of both segmentation heads, and a bounding-volume hierarchy for
// ray casting.
//
// Labels. Every primitive belongs to an object; the object carries a transparency-head id
// (Trans10K-v2: 0 background, 1 shelf, 2 jar/tank, 3 freezer, 4 window, 5 glass door, 6 eyeglass,
// 7 cup, 8 glass wall, 9 glass bowl, 10 water bottle, 11 storage box) and a general-head id
// (Stanford2D3D: 0 beam, 1 board, 2 bookcase, 3 ceiling, 4 chair, 5 clutter, 6 column, 7 door,
// 8 floor, 9 sofa, 10 table, 11 wall, 12 window). A pixel gets the labels of the first surface its
// ray hits, glass included: what is seen through a glass door is labelled glass door / door.
// Transparent objects are annotated whole (as Trans10K-v2 does): a glass door's frame and handle,
// a window's frame, a bottle's cap, a jar's lid and a freezer's body carry the object's class.
// General label of transparent objects (chosen once, used everywhere):
//   glass door -> door, window -> window, glass wall -> wall, shelf (glass shelving) -> bookcase,
//   jar/tank, freezer, eyeglass, cup, bowl, bottle, storage box -> clutter.
#include <cstdint>
#include <string>
#include <vector>

#include "t4t/sim/geometry.h"

namespace t4t::sim {

namespace trans_id {
enum : uint8_t { background = 0, shelf, jar, freezer, window, glass_door, eyeglass, cup, glass_wall, bowl, bottle, storage_box };
}
namespace general_id {
enum : uint8_t { beam = 0, board, bookcase, ceiling, chair, clutter, column, door, floor, sofa, table, wall, window };
}
constexpr uint8_t kIgnoreLabel = 255;

// The general-head class a transparent object of Trans10K-v2 class `trans` is labelled with
// (the table above); background -> clutter.
uint8_t general_id_of_transparent(int trans);
// True for window, glass door and glass wall (the assistance system's "transparent stuff").
inline bool is_transparent_stuff(int trans) { return trans == 4 || trans == 5 || trans == 8; }

enum class Pattern : uint8_t { flat, checker, stripes, noise, tiles, wood, sky };

struct Material {
  Vec3 albedo{0.7, 0.7, 0.7};   // linear RGB 0..1
  Vec3 albedo2{0.5, 0.5, 0.5};  // second colour of the pattern
  Pattern pattern = Pattern::flat;
  double scale = 0.5;           // pattern period in metres
  double specular = 0.0;        // strength of highlights (opaque) 0..1
  double shininess = 20;
  Vec3 emission{0, 0, 0};       // light fixtures, the sky
  uint32_t seed = 0;            // pattern noise seed
  // glass
  bool glass = false;
  Vec3 tint{0.9, 0.95, 0.93};   // transmission per pass
  double reflectivity = 0.08;   // base reflection, Fresnel adds at grazing angles
  double refraction_shift = 0;  // lateral shift of the transmitted ray, metres (thin panes)
  double refraction_bend = 0;   // bending of the transmitted ray by the surface normal (thick, curved glass)
  double milky = 0;             // frosted/plastic scattering 0..1 (storage boxes)
};

enum class Shape : uint8_t { box, frustum };

// A box rotated by `yaw` around the vertical axis through `center`, or a vertical frustum (a cylinder
// when radius0 == radius1) from y0 to y1 around (center.x, center.z).
struct Primitive {
  Shape shape = Shape::box;
  Vec3 center;
  Vec3 half{0.5, 0.5, 0.5};  // box half extents in its own frame
  double yaw = 0;            // box only
  double y0 = 0, y1 = 1, radius0 = 0.5, radius1 = 0.5;  // frustum only
  int material = 0;
  int object = 0;
  double cos_yaw = 1, sin_yaw = 0;  // cached by Scene::build
};

struct SceneObject {
  uint8_t trans = 0;    // Trans10K-v2 id
  uint8_t general = 0;  // Stanford2D3D id (kIgnoreLabel for the sky outside)
  std::string kind;     // "glass_door", "table", ... for logs and walk files
  Vec3 center, size;    // axis-aligned bounds (filled in by Scene::build)
};

struct Light {
  Vec3 position;
  Vec3 color{1, 1, 1};  // intensity per channel
  double range = 6;     // distance at which the intensity halves
};

struct Hit {
  double t = 0;
  int primitive = -1;
  Vec3 normal;  // unit, facing against the ray
};

class Scene {
 public:
  std::vector<Material> materials;
  std::vector<Primitive> primitives;
  std::vector<SceneObject> objects;
  std::vector<Light> lights;
  Vec3 ambient{0.25, 0.25, 0.25};

  // Builds the acceleration structure and the objects' bounds; call after adding primitives.
  void build();
  bool built() const { return !nodes_.empty(); }

  // Nearest hit with t in (t_min, t_max). `skip_primitive` is ignored (a ray leaving a glass
  // surface); with `opaque_only` glass is invisible (reflection and shadow rays).
  bool intersect(const Ray& ray, double t_min, double t_max, Hit* hit, int skip_primitive = -1,
                 bool opaque_only = false) const;

  const Primitive& primitive(int i) const { return primitives[i]; }
  const Material& material_of(int primitive_index) const { return materials[primitives[primitive_index].material]; }
  const SceneObject& object_of(int primitive_index) const { return objects[primitives[primitive_index].object]; }
  // True when p lies inside (or within `margin` of) any primitive, for placing cameras in free space.
  bool inside_solid(const Vec3& p, double margin = 0) const;

 private:
  struct Node {
    float lo[3], hi[3];  // float boxes (padded when built): half the memory traffic of doubles
    int left = -1, right = -1;  // children (inner node) or -1
    int first = 0, count = 0;   // primitive range in order_ (leaf)
  };
  int build_node(int first, int count, std::vector<Vec3>& lo, std::vector<Vec3>& hi, std::vector<Vec3>& centroid);
  std::vector<Node> nodes_;
  std::vector<int> order_;
};

// Bounds of one primitive.
void primitive_bounds(const Primitive& p, Vec3* lo, Vec3* hi);
// Ray-primitive intersection (t in (t_min, t_max)); fills t and the outward normal.
bool intersect_primitive(const Primitive& p, const Ray& ray, double t_min, double t_max, double* t, Vec3* normal);

}  // namespace t4t::sim
