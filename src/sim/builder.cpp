// Composites of boxes and frusta: rooms, furniture and transparent things, with random sizes,
// colours and textures.
#include "t4t/sim/builder.h"

#include <algorithm>
#include <cmath>

namespace t4t::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
namespace gid = general_id;
}  // namespace

uint64_t mix_seed(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

Rng Rng::for_scene(uint64_t seed, uint64_t index, uint64_t stream) {
  return Rng(mix_seed(mix_seed(mix_seed(seed) ^ index) + stream * 0x632be59bd9b4e019ull));
}

double Rng::normal(double mean, double stddev) {
  // Box-Muller on our own uniforms (std::normal_distribution differs between standard libraries)
  const double u1 = std::max(uniform(), 1e-300), u2 = uniform();
  return mean + stddev * std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * kPi * u2);
}

Footprint footprint_of(const Placement& f, double width, double depth) {
  const double c = std::abs(std::cos(f.yaw)), s = std::abs(std::sin(f.yaw));
  const double ex = 0.5 * (c * width + s * depth), ez = 0.5 * (s * width + c * depth);
  return {f.x - ex, f.z - ez, f.x + ex, f.z + ez};
}

Scene SceneBuilder::finish() {
  scene_.build();
  return std::move(scene_);
}

bool SceneBuilder::floor_free(const Footprint& f, double margin) const {
  for (const auto& o : footprints_)
    if (f.overlaps(o, margin)) return false;
  return true;
}

// ---------------------------------------------------------------- primitives
int SceneBuilder::material(const Material& m) {
  scene_.materials.push_back(m);
  scene_.materials.back().seed = static_cast<uint32_t>(rng_.next());
  return static_cast<int>(scene_.materials.size()) - 1;
}

int SceneBuilder::object(uint8_t trans, uint8_t general, const std::string& kind) {
  SceneObject o;
  o.trans = trans;
  o.general = general;
  o.kind = kind;
  scene_.objects.push_back(o);
  return static_cast<int>(scene_.objects.size()) - 1;
}

int SceneBuilder::box(int obj, int mat, const Vec3& center, const Vec3& half, double yaw) {
  Primitive p;
  p.shape = Shape::box;
  p.center = center;
  p.half = half;
  p.yaw = yaw;
  p.cos_yaw = std::cos(yaw);
  p.sin_yaw = std::sin(yaw);
  p.material = mat;
  p.object = obj;
  scene_.primitives.push_back(p);
  return static_cast<int>(scene_.primitives.size()) - 1;
}

int SceneBuilder::frustum(int obj, int mat, double x, double z, double y0, double y1, double r0, double r1) {
  Primitive p;
  p.shape = Shape::frustum;
  p.center = Vec3{x, 0.5 * (y0 + y1), z};
  p.y0 = y0;
  p.y1 = y1;
  p.radius0 = r0;
  p.radius1 = r1;
  p.material = mat;
  p.object = obj;
  scene_.primitives.push_back(p);
  return static_cast<int>(scene_.primitives.size()) - 1;
}

int SceneBuilder::box_at(int obj, int mat, const Placement& f, const Vec3& c, const Vec3& half, double yaw) {
  return box(obj, mat, f.at(c.x, c.y, c.z), half, f.yaw + yaw);
}

// ---------------------------------------------------------------- materials
Vec3 hsv_linear(double h, double s, double v) {
  h -= std::floor(h);
  const double c = v * s, hp = h * 6, x = c * (1 - std::abs(std::fmod(hp, 2.0) - 1)), m = v - c;
  Vec3 rgb;
  if (hp < 1) rgb = {c, x, 0};
  else if (hp < 2) rgb = {x, c, 0};
  else if (hp < 3) rgb = {0, c, x};
  else if (hp < 4) rgb = {0, x, c};
  else if (hp < 5) rgb = {x, 0, c};
  else rgb = {c, 0, x};
  // to linear light, so that the renderer's gamma gives back the chosen colour
  rgb = rgb + Vec3{m, m, m};
  return {std::pow(rgb.x, 2.2), std::pow(rgb.y, 2.2), std::pow(rgb.z, 2.2)};
}

Vec3 SceneBuilder::random_color(double h_lo, double h_hi, double s_lo, double s_hi, double v_lo, double v_hi) {
  const double h = rng_.uniform(h_lo, h_hi);
  const double s = rng_.uniform(s_lo, s_hi), v = rng_.uniform(v_lo, v_hi);
  return hsv_linear(h, s, v);
}

int SceneBuilder::wall_material() {
  Material m;
  const double u = rng_.uniform();
  m.albedo = random_color(0, 1, 0.0, 0.25, 0.6, 0.95);
  if (u < 0.55) {
    m.pattern = Pattern::flat;
  } else if (u < 0.8) {
    m.pattern = Pattern::noise;
    m.albedo2 = m.albedo * rng_.uniform(0.8, 0.95);
    m.scale = rng_.uniform(0.05, 0.4);
  } else if (u < 0.92) {
    m.pattern = Pattern::stripes;
    m.albedo2 = random_color(0, 1, 0.05, 0.35, 0.55, 0.9);
    m.scale = rng_.uniform(0.05, 0.3);
  } else {
    m.pattern = Pattern::tiles;  // brick/tile wall
    m.albedo = random_color(0.0, 0.12, 0.2, 0.6, 0.4, 0.8);
    m.albedo2 = Vec3{0.6, 0.6, 0.6};
    m.scale = rng_.uniform(0.15, 0.3);
  }
  return material(m);
}

int SceneBuilder::floor_material() {
  Material m;
  const double u = rng_.uniform();
  if (u < 0.25) {
    m.pattern = Pattern::checker;
    m.albedo = random_color(0, 1, 0, 0.3, 0.5, 0.9);
    m.albedo2 = random_color(0, 1, 0, 0.4, 0.15, 0.6);
    m.scale = rng_.uniform(0.3, 0.6);
    m.specular = rng_.uniform(0.1, 0.5);
  } else if (u < 0.55) {
    m.pattern = Pattern::tiles;
    m.albedo = random_color(0, 1, 0, 0.25, 0.45, 0.85);
    m.albedo2 = m.albedo * 0.6;
    m.scale = rng_.uniform(0.3, 0.8);
    m.specular = rng_.uniform(0.1, 0.5);
  } else if (u < 0.8) {
    m.pattern = Pattern::wood;
    m.albedo = random_color(0.05, 0.11, 0.4, 0.7, 0.35, 0.75);
    m.albedo2 = m.albedo * 0.65;
    m.scale = rng_.uniform(0.5, 1.2);
    m.specular = rng_.uniform(0.05, 0.3);
  } else {
    m.pattern = Pattern::noise;  // carpet
    m.albedo = random_color(0, 1, 0.1, 0.5, 0.2, 0.6);
    m.albedo2 = m.albedo * 0.7;
    m.scale = rng_.uniform(0.02, 0.1);
  }
  m.shininess = 40;
  return material(m);
}

int SceneBuilder::ceiling_material() {
  Material m;
  m.albedo = random_color(0, 1, 0, 0.08, 0.75, 0.95);
  if (rng_.chance(0.5)) {
    m.pattern = Pattern::tiles;
    m.albedo2 = m.albedo * 0.7;
    m.scale = 0.6;
  }
  return material(m);
}

int SceneBuilder::wood_material() {
  Material m;
  m.pattern = Pattern::wood;
  m.albedo = random_color(0.04, 0.12, 0.35, 0.75, 0.3, 0.85);
  m.albedo2 = m.albedo * rng_.uniform(0.55, 0.8);
  m.scale = rng_.uniform(0.3, 1.0);
  m.specular = rng_.uniform(0.0, 0.25);
  return material(m);
}

int SceneBuilder::metal_material() {
  Material m;
  const double v = rng_.uniform(0.3, 0.85);
  m.albedo = Vec3{v * v, v * v, v * v * 1.05};
  m.specular = rng_.uniform(0.3, 0.8);
  m.shininess = 60;
  return material(m);
}

int SceneBuilder::fabric_material() {
  Material m;
  m.pattern = rng_.chance(0.8) ? Pattern::noise : Pattern::stripes;
  m.albedo = random_color(0, 1, 0.2, 0.8, 0.2, 0.8);
  m.albedo2 = m.albedo * 0.75;
  m.scale = rng_.uniform(0.02, 0.08);
  return material(m);
}

int SceneBuilder::plastic_material() {
  Material m;
  m.albedo = random_color(0, 1, 0.0, 0.9, 0.15, 0.95);
  m.specular = rng_.uniform(0.2, 0.6);
  m.shininess = 40;
  return material(m);
}

int SceneBuilder::paint_material(const Vec3& color, double specular) {
  Material m;
  m.albedo = color;
  m.specular = specular;
  return material(m);
}

int SceneBuilder::pane_glass_material() {
  Material m;
  m.glass = true;
  const double g = rng_.uniform(0.78, 0.95);
  m.tint = Vec3{g * rng_.uniform(0.9, 1.0), g * rng_.uniform(0.97, 1.03), g * rng_.uniform(0.95, 1.03)};
  m.tint = Vec3{std::min(m.tint.x, 0.98), std::min(m.tint.y, 0.98), std::min(m.tint.z, 0.98)};
  m.reflectivity = rng_.uniform(0.06, 0.22);
  m.refraction_shift = rng_.uniform(0.005, 0.04);
  return material(m);
}

int SceneBuilder::vessel_glass_material() {
  Material m;
  m.glass = true;
  const double g = rng_.uniform(0.75, 0.95);
  m.tint = Vec3{g * rng_.uniform(0.85, 1.0), g * rng_.uniform(0.95, 1.05), g * rng_.uniform(0.9, 1.05)};
  m.tint = Vec3{std::min(m.tint.x, 0.98), std::min(m.tint.y, 0.98), std::min(m.tint.z, 0.98)};
  m.reflectivity = rng_.uniform(0.08, 0.2);
  m.refraction_bend = rng_.uniform(0.15, 0.45);
  return material(m);
}

int SceneBuilder::plastic_glass_material() {
  Material m;
  m.glass = true;
  const double g = rng_.uniform(0.75, 0.92);
  m.tint = Vec3{g, g, g * rng_.uniform(0.95, 1.05)};
  m.reflectivity = rng_.uniform(0.05, 0.12);
  m.refraction_bend = 0.05;
  m.milky = rng_.uniform(0.2, 0.5);
  return material(m);
}

// ---------------------------------------------------------------- structure
void SceneBuilder::room(RoomSpec& r) {
  const double T = r.wall_thickness, H = r.height;
  const int floor_mat = r.floor_material >= 0 ? r.floor_material : floor_material();
  const int wall_mat = r.wall_material >= 0 ? r.wall_material : wall_material();
  const int ceil_mat = r.ceiling_material >= 0 ? r.ceiling_material : ceiling_material();
  const int floor_obj = object(trans_id::background, gid::floor, "floor");
  box(floor_obj, floor_mat, {0.5 * (r.x0 + r.x1), -0.05, 0.5 * (r.z0 + r.z1)},
      {0.5 * (r.x1 - r.x0) + T, 0.05, 0.5 * (r.z1 - r.z0) + T});
  const int ceil_obj = object(trans_id::background, gid::ceiling, "ceiling");
  box(ceil_obj, ceil_mat, {0.5 * (r.x0 + r.x1), H + 0.05, 0.5 * (r.z0 + r.z1)},
      {0.5 * (r.x1 - r.x0) + T, 0.05, 0.5 * (r.z1 - r.z0) + T});
  const int wall_obj = object(trans_id::background, gid::wall, "wall");
  for (int side = 0; side < 4; ++side) {
    if (r.skip_wall[side]) continue;
    const bool along_x = side == 0 || side == 1;
    const double lo = along_x ? r.x0 - T : r.z0, hi = along_x ? r.x1 + T : r.z1;
    double plane;  // middle of the wall's thickness
    Placement f;
    switch (side) {
      case 0: plane = r.z0 - 0.5 * T; f.yaw = 0; break;
      case 1: plane = r.z1 + 0.5 * T; f.yaw = kPi; break;
      case 2: plane = r.x0 - 0.5 * T; f.yaw = -0.5 * kPi; break;
      default: plane = r.x1 + 0.5 * T; f.yaw = 0.5 * kPi; break;
    }
    auto wall_box = [&](double a, double b, double y0, double y1) {
      if (b - a < 1e-4 || y1 - y0 < 1e-4) return;
      const double c = 0.5 * (a + b);
      if (along_x) box(wall_obj, wall_mat, {c, 0.5 * (y0 + y1), plane}, {0.5 * (b - a), 0.5 * (y1 - y0), 0.5 * T});
      else box(wall_obj, wall_mat, {plane, 0.5 * (y0 + y1), c}, {0.5 * T, 0.5 * (y1 - y0), 0.5 * (b - a)});
    };
    auto& openings = r.openings[side];
    std::sort(openings.begin(), openings.end(), [](const Opening& a, const Opening& b) { return a.center < b.center; });
    double cursor = lo;
    for (auto& o : openings) {
      const double a = std::max(lo, o.center - 0.5 * o.width), b = std::min(hi, o.center + 0.5 * o.width);
      const double top = std::min(o.top, H);
      wall_box(cursor, a, 0, H);
      wall_box(a, b, top, H);
      wall_box(a, b, 0, o.bottom);
      cursor = b;
      if (along_x) { f.x = 0.5 * (a + b); f.z = plane; }
      else { f.x = plane; f.z = 0.5 * (a + b); }
      const double w = b - a;
      switch (o.kind) {
        case OpeningKind::glass_door: o.object = glass_door(f, w, top, T); break;
        case OpeningKind::wooden_door: o.object = wooden_door(f, w, top, T); break;
        case OpeningKind::window: o.object = window(f, w, o.bottom, top, T); break;
        case OpeningKind::glass_wall: o.object = glass_wall(f, w, top, T); break;
        case OpeningKind::empty: o.object = -1; break;
      }
    }
    wall_box(cursor, hi, 0, H);
  }
}

void SceneBuilder::outdoors(const Vec3& c, double clear_radius) {
  // rays that leave the world see the sky (the renderer's background); the ground and a few
  // buildings stay small enough for the bounding-volume hierarchy to stay tight
  const int sky_obj = object(trans_id::background, kIgnoreLabel, "outdoors");
  Material ground;
  ground.pattern = Pattern::noise;
  ground.albedo = random_color(0.15, 0.35, 0.2, 0.6, 0.25, 0.55);
  ground.albedo2 = ground.albedo * 0.7;
  ground.scale = 2;
  box(sky_obj, material(ground), {c.x, -1.5, c.z}, {clear_radius + 50, 1.0, clear_radius + 50});
  const int n = rng_.integer(4, 9);
  for (int i = 0; i < n; ++i) {
    const double a = rng_.uniform(0, 2 * kPi), d = clear_radius + rng_.uniform(8, 35);
    Material facade;
    facade.pattern = Pattern::tiles;
    facade.albedo = random_color(0, 1, 0, 0.3, 0.35, 0.8);
    facade.albedo2 = facade.albedo * 0.5;
    facade.scale = rng_.uniform(1.5, 3.5);
    const double h = rng_.uniform(6, 35);
    box(sky_obj, material(facade), {c.x + d * std::sin(a), h / 2 - 0.5, c.z + d * std::cos(a)},
        {rng_.uniform(3, 12), h / 2, rng_.uniform(3, 12)}, rng_.uniform(0, kPi));
  }
}

void SceneBuilder::ceiling_light(double x, double z, double H, const Vec3& color, double range) {
  const int obj = object(trans_id::background, gid::ceiling, "light");
  Material m;
  m.albedo = Vec3{0.9, 0.9, 0.9};
  m.emission = color * 0.55;
  const int mat = material(m);
  if (rng_.chance(0.5)) box(obj, mat, {x, H - 0.015, z}, {0.3, 0.015, 0.3});
  else box(obj, mat, {x, H - 0.02, z}, {0.6, 0.02, 0.08}, rng_.chance(0.5) ? 0 : 0.5 * kPi);
  scene_.lights.push_back(Light{{x, H - 0.3, z}, color, range});
}

int SceneBuilder::glass_door(const Placement& f, double w, double h, double depth) {
  const int obj = object(trans_id::glass_door, gid::door, "glass_door");
  const int frame_mat = rng_.chance(0.6) ? metal_material() : wood_material();
  const int glass = pane_glass_material();
  const int handle_mat = metal_material();
  const double ft = rng_.uniform(0.035, 0.07);
  box_at(obj, frame_mat, f, {-0.5 * w + 0.5 * ft, 0.5 * h, 0}, {0.5 * ft, 0.5 * h, 0.5 * depth});
  box_at(obj, frame_mat, f, {0.5 * w - 0.5 * ft, 0.5 * h, 0}, {0.5 * ft, 0.5 * h, 0.5 * depth});
  box_at(obj, frame_mat, f, {0, h - 0.5 * ft, 0}, {0.5 * w, 0.5 * ft, 0.5 * depth});
  const int leaves = w > 1.4 ? 2 : 1;
  const double lw = (w - 2 * ft) / leaves;
  const double bottom_rail = rng_.chance(0.5) ? rng_.uniform(0.06, 0.2) : 0.0;
  const bool band = rng_.chance(0.45);
  const double band_y = rng_.uniform(0.9, 1.5), band_h = rng_.uniform(0.015, 0.05);
  const int band_mat = paint_material(random_color(0, 1, 0, 0.3, 0.6, 0.95), 0.1);
  const double handle_len = rng_.uniform(0.15, 0.8);
  for (int i = 0; i < leaves; ++i) {
    const double cx = -0.5 * w + ft + lw * (i + 0.5);
    const double g0 = bottom_rail, g1 = h - ft;
    if (bottom_rail > 0) box_at(obj, frame_mat, f, {cx, 0.5 * bottom_rail, 0}, {0.5 * lw - 0.004, 0.5 * bottom_rail, 0.02});
    // leaf stiles: a thin frame around each leaf
    const double st = rng_.chance(0.5) ? 0.025 : 0.0;
    if (st > 0) {
      box_at(obj, frame_mat, f, {cx - 0.5 * lw + 0.5 * st, 0.5 * (g0 + g1), 0}, {0.5 * st, 0.5 * (g1 - g0), 0.02});
      box_at(obj, frame_mat, f, {cx + 0.5 * lw - 0.5 * st, 0.5 * (g0 + g1), 0}, {0.5 * st, 0.5 * (g1 - g0), 0.02});
    }
    box_at(obj, glass, f, {cx, 0.5 * (g0 + g1), 0}, {0.5 * lw + 0.001, 0.5 * (g1 - g0), 0.006});
    if (band) box_at(obj, band_mat, f, {cx, band_y, 0.0075}, {0.5 * lw - 0.03, band_h, 0.0015});
    // handle bars on both faces near the closing edge
    const double edge = leaves == 2 ? (i == 0 ? 1.0 : -1.0) : (rng_.chance(0.5) ? 1.0 : -1.0);
    const double hx = cx + edge * (0.5 * lw - 0.09);
    for (double side : {-1.0, 1.0}) {
      box_at(obj, handle_mat, f, {hx, 1.05, side * 0.06}, {0.012, 0.5 * handle_len, 0.012});
      box_at(obj, handle_mat, f, {hx, 1.05 + 0.35 * handle_len, side * 0.03}, {0.008, 0.008, 0.03});
      box_at(obj, handle_mat, f, {hx, 1.05 - 0.35 * handle_len, side * 0.03}, {0.008, 0.008, 0.03});
    }
  }
  return obj;
}

int SceneBuilder::wooden_door(const Placement& f, double w, double h, double depth) {
  const int obj = object(trans_id::background, gid::door, "door");
  const int frame_mat = rng_.chance(0.5) ? wood_material() : paint_material(random_color(0, 1, 0, 0.2, 0.6, 0.95));
  const int panel_mat = rng_.chance(0.6) ? wood_material() : paint_material(random_color(0, 1, 0.1, 0.6, 0.3, 0.9));
  const int handle_mat = metal_material();
  const double ft = rng_.uniform(0.04, 0.08);
  box_at(obj, frame_mat, f, {-0.5 * w + 0.5 * ft, 0.5 * h, 0}, {0.5 * ft, 0.5 * h, 0.5 * depth + 0.01});
  box_at(obj, frame_mat, f, {0.5 * w - 0.5 * ft, 0.5 * h, 0}, {0.5 * ft, 0.5 * h, 0.5 * depth + 0.01});
  box_at(obj, frame_mat, f, {0, h - 0.5 * ft, 0}, {0.5 * w, 0.5 * ft, 0.5 * depth + 0.01});
  const int leaves = w > 1.4 ? 2 : 1;
  const double lw = (w - 2 * ft) / leaves;
  for (int i = 0; i < leaves; ++i) {
    const double cx = -0.5 * w + ft + lw * (i + 0.5);
    box_at(obj, panel_mat, f, {cx, 0.5 * (h - ft), 0}, {0.5 * lw + 0.001, 0.5 * (h - ft), 0.02});  // no gap: nothing may show through a closed door
    const double edge = leaves == 2 ? (i == 0 ? 1.0 : -1.0) : 1.0;
    for (double side : {-1.0, 1.0})
      box_at(obj, handle_mat, f, {cx + edge * (0.5 * lw - 0.08), 1.0, side * 0.04}, {0.06, 0.01, 0.02});
  }
  return obj;
}

int SceneBuilder::window(const Placement& f, double w, double bottom, double top, double depth) {
  const int obj = object(trans_id::window, gid::window, "window");
  const int frame_mat = rng_.chance(0.6) ? paint_material(random_color(0, 1, 0, 0.15, 0.7, 0.98), 0.2)
                                         : (rng_.chance(0.5) ? metal_material() : wood_material());
  const int glass = pane_glass_material();
  const double ft = rng_.uniform(0.04, 0.08), h = top - bottom, cy = 0.5 * (top + bottom);
  box_at(obj, frame_mat, f, {-0.5 * w + 0.5 * ft, cy, 0}, {0.5 * ft, 0.5 * h, 0.5 * depth});
  box_at(obj, frame_mat, f, {0.5 * w - 0.5 * ft, cy, 0}, {0.5 * ft, 0.5 * h, 0.5 * depth});
  box_at(obj, frame_mat, f, {0, top - 0.5 * ft, 0}, {0.5 * w, 0.5 * ft, 0.5 * depth});
  box_at(obj, frame_mat, f, {0, bottom + 0.5 * ft, 0}, {0.5 * w, 0.5 * ft, 0.5 * depth});
  // sill
  box_at(obj, frame_mat, f, {0, bottom - 0.015, 0.5 * depth + 0.04}, {0.5 * w + 0.04, 0.015, 0.06});
  const int verticals = w > 1.2 ? rng_.integer(1, 2) : rng_.integer(0, 1);
  for (int i = 1; i <= verticals; ++i)
    box_at(obj, frame_mat, f, {-0.5 * w + w * i / (verticals + 1.0), cy, 0}, {0.5 * ft * 0.7, 0.5 * h, 0.04});
  if (rng_.chance(0.4)) box_at(obj, frame_mat, f, {0, bottom + h * rng_.uniform(0.55, 0.75), 0}, {0.5 * w, 0.5 * ft * 0.7, 0.04});
  box_at(obj, glass, f, {0, cy, 0}, {0.5 * w - 0.01, 0.5 * h - 0.01, 0.006});
  return obj;
}

int SceneBuilder::glass_wall(const Placement& f, double w, double h, double depth, int door_panel) {
  const int obj = object(trans_id::glass_wall, gid::wall, "glass_wall");
  const int frame_mat = rng_.chance(0.7) ? metal_material() : paint_material(random_color(0, 1, 0, 0.2, 0.1, 0.9), 0.2);
  const int glass = pane_glass_material();
  const double mw = rng_.uniform(0.03, 0.07);
  const double rail_bottom = rng_.uniform(0.03, 0.12), rail_top = rng_.uniform(0.03, 0.1);
  box_at(obj, frame_mat, f, {0, 0.5 * rail_bottom, 0}, {0.5 * w, 0.5 * rail_bottom, 0.04});
  box_at(obj, frame_mat, f, {0, h - 0.5 * rail_top, 0}, {0.5 * w, 0.5 * rail_top, 0.04});
  const int panels = std::max(1, static_cast<int>(std::round(w / rng_.uniform(0.9, 1.6))));
  const double pw = w / panels;
  if (door_panel == kRandomDoorPanel) door_panel = (panels >= 3 && rng_.chance(0.35)) ? rng_.integer(0, panels - 1) : -1;
  const bool band = rng_.chance(0.4);
  const double band_y = rng_.uniform(0.9, 1.5), band_h = rng_.uniform(0.02, 0.06);
  const int band_mat = paint_material(random_color(0, 1, 0, 0.3, 0.6, 0.95), 0.1);
  for (int i = 0; i <= panels; ++i)
    box_at(obj, frame_mat, f, {-0.5 * w + pw * i, 0.5 * h, 0}, {0.5 * mw, 0.5 * h, 0.04});
  for (int i = 0; i < panels; ++i) {
    const double cx = -0.5 * w + pw * (i + 0.5);
    if (i == door_panel) {
      Placement df = f;
      const Vec3 c = f.at(cx, 0, 0);
      df.x = c.x;
      df.z = c.z;
      const double pane_top = h - rail_top, door_h = std::min(pane_top, rng_.uniform(2.0, 2.3));
      glass_door(df, pw - mw, door_h, 0.06);
      const double transom = std::max(mw, 0.05);
      if (pane_top - door_h > transom + 0.05) {  // the transom rail and the fixed pane above the door
        box_at(obj, frame_mat, f, {cx, door_h + 0.5 * transom, 0}, {0.5 * (pw - mw), 0.5 * transom, 0.04});
        const double g0 = door_h + transom;
        box_at(obj, glass, f, {cx, 0.5 * (g0 + pane_top), 0}, {0.5 * (pw - mw) + 0.002, 0.5 * (pane_top - g0), 0.006});
      }
      continue;
    }
    box_at(obj, glass, f, {cx, 0.5 * h, 0}, {0.5 * (pw - mw) + 0.002, 0.5 * h - rail_top, 0.006});
    if (band) box_at(obj, band_mat, f, {cx, band_y, 0.0075}, {0.5 * (pw - mw), band_h, 0.0015});
  }
  return obj;
}

// ---------------------------------------------------------------- furniture
Surface SceneBuilder::table(const Placement& f, double w, double d, double h) {
  const int obj = object(trans_id::background, gid::table, "table");
  const int top_mat = rng_.chance(0.6) ? wood_material() : paint_material(random_color(0, 1, 0, 0.4, 0.3, 0.95), 0.3);
  const int leg_mat = rng_.chance(0.5) ? metal_material() : top_mat;
  const double th = rng_.uniform(0.025, 0.05);
  box_at(obj, top_mat, f, {0, h - 0.5 * th, 0}, {0.5 * w, 0.5 * th, 0.5 * d});
  if (rng_.chance(0.8)) {
    const double ls = rng_.uniform(0.025, 0.05), inset = rng_.uniform(0.03, 0.1);
    for (double sx : {-1.0, 1.0})
      for (double sz : {-1.0, 1.0}) {
        const Vec3 c = f.at(sx * (0.5 * w - inset), 0, sz * (0.5 * d - inset));
        if (rng_.chance(0.5)) box(obj, leg_mat, {c.x, 0.5 * (h - th), c.z}, {0.5 * ls, 0.5 * (h - th), 0.5 * ls}, f.yaw);
        else frustum(obj, leg_mat, c.x, c.z, 0, h - th, 0.5 * ls, 0.5 * ls);
      }
  } else {
    frustum(obj, leg_mat, f.x, f.z, 0, h - th, 0.05, 0.05);
    frustum(obj, leg_mat, f.x, f.z, 0, 0.03, 0.3, 0.3);
  }
  footprints_.push_back(footprint_of(f, w, d));
  Surface s;
  s.frame = f;
  s.half_width = 0.5 * w;
  s.half_depth = 0.5 * d;
  s.height = h;
  return s;
}

void SceneBuilder::chair(const Placement& f) {
  const int obj = object(trans_id::background, gid::chair, "chair");
  const double sw = rng_.uniform(0.4, 0.52), sd = rng_.uniform(0.4, 0.5), sh = rng_.uniform(0.42, 0.5);
  const int seat_mat = rng_.chance(0.5) ? fabric_material() : (rng_.chance(0.5) ? plastic_material() : wood_material());
  const int leg_mat = rng_.chance(0.6) ? metal_material() : seat_mat;
  box_at(obj, seat_mat, f, {0, sh - 0.03, 0}, {0.5 * sw, 0.03, 0.5 * sd});
  const double bh = rng_.uniform(0.35, 0.55);
  box_at(obj, seat_mat, f, {0, sh + 0.5 * bh, -0.5 * sd + 0.03}, {0.5 * sw, 0.5 * bh, 0.025}, rng_.uniform(-0.05, 0.05));
  if (rng_.chance(0.6)) {
    for (double sx : {-1.0, 1.0})
      for (double sz : {-1.0, 1.0})
        box_at(obj, leg_mat, f, {sx * (0.5 * sw - 0.03), 0.5 * (sh - 0.06), sz * (0.5 * sd - 0.03)}, {0.015, 0.5 * (sh - 0.06), 0.015});
  } else {  // office chair
    frustum(obj, leg_mat, f.x, f.z, 0.08, sh - 0.06, 0.025, 0.025);
    box_at(obj, leg_mat, f, {0, 0.05, 0}, {0.3, 0.02, 0.03}, 0.4);
    box_at(obj, leg_mat, f, {0, 0.05, 0}, {0.3, 0.02, 0.03}, 0.4 + kPi / 2);
    if (rng_.chance(0.5))
      for (double sx : {-1.0, 1.0}) box_at(obj, leg_mat, f, {sx * (0.5 * sw + 0.02), sh + 0.18, 0}, {0.02, 0.02, 0.18});
  }
  footprints_.push_back(footprint_of(f, sw + 0.1, sd + 0.1));
}

void SceneBuilder::sofa(const Placement& f, double w) {
  const int obj = object(trans_id::background, gid::sofa, "sofa");
  const int mat = fabric_material();
  const int cushion = rng_.chance(0.5) ? mat : fabric_material();
  const double d = rng_.uniform(0.8, 0.95), base = rng_.uniform(0.25, 0.35), seat = rng_.uniform(0.4, 0.46);
  const double arm = rng_.uniform(0.12, 0.22), back_h = rng_.uniform(0.75, 0.9), back_t = rng_.uniform(0.15, 0.25);
  box_at(obj, mat, f, {0, 0.5 * base, 0}, {0.5 * w, 0.5 * base, 0.5 * d});
  box_at(obj, mat, f, {0, 0.5 * back_h, -0.5 * d + 0.5 * back_t}, {0.5 * w, 0.5 * back_h, 0.5 * back_t});
  for (double sx : {-1.0, 1.0}) box_at(obj, mat, f, {sx * (0.5 * w - 0.5 * arm), 0.3, 0}, {0.5 * arm, 0.3, 0.5 * d});
  const int n = w > 1.5 ? rng_.integer(2, 3) : 1;
  const double cw = (w - 2 * arm) / n;
  for (int i = 0; i < n; ++i)
    box_at(obj, cushion, f, {-0.5 * w + arm + cw * (i + 0.5), 0.5 * (base + seat), 0.5 * back_t},
           {0.5 * cw - 0.01, 0.5 * (seat - base), 0.5 * (d - back_t) - 0.01});
  footprints_.push_back(footprint_of(f, w, d));
}

std::vector<Surface> SceneBuilder::bookcase(const Placement& f, double w, double h, double d) {
  const int obj = object(trans_id::background, gid::bookcase, "bookcase");
  const int mat = rng_.chance(0.6) ? wood_material() : paint_material(random_color(0, 1, 0, 0.3, 0.3, 0.95), 0.15);
  const double t = 0.02;
  for (double sx : {-1.0, 1.0}) box_at(obj, mat, f, {sx * (0.5 * w - 0.5 * t), 0.5 * h, 0}, {0.5 * t, 0.5 * h, 0.5 * d});
  box_at(obj, mat, f, {0, h - 0.5 * t, 0}, {0.5 * w, 0.5 * t, 0.5 * d});
  box_at(obj, mat, f, {0, 0.5 * t + 0.04, 0}, {0.5 * w, 0.5 * t + 0.04, 0.5 * d});
  box_at(obj, mat, f, {0, 0.5 * h, -0.5 * d + 0.005}, {0.5 * w, 0.5 * h, 0.005});
  const int shelves = std::max(2, static_cast<int>(h / rng_.uniform(0.3, 0.4)));
  const double step = (h - 0.1) / shelves;
  std::vector<Surface> free;
  std::vector<int> book_mats;
  for (int i = 0; i < 5; ++i) book_mats.push_back(paint_material(random_color(0, 1, 0.2, 0.9, 0.15, 0.9), 0.1));
  for (int s = 0; s < shelves; ++s) {
    const double y = 0.08 + step * s;
    if (s > 0) box_at(obj, mat, f, {0, y, 0}, {0.5 * w - t, 0.01, 0.5 * d - 0.01});
    const double fill = rng_.chance(0.6) ? 1.0 : rng_.uniform(0.3, 0.6);
    double x = -0.5 * w + t + 0.01;
    const double x_end = -0.5 * w + t + (w - 2 * t) * fill;
    while (x < x_end - 0.02) {
      const double bw = rng_.uniform(0.02, 0.07), bh = std::min(step - 0.04, rng_.uniform(0.15, 0.3));
      const double bd = std::min(d - 0.03, rng_.uniform(0.15, 0.25));
      box_at(obj, book_mats[rng_.integer(0, 4)], f, {x + 0.5 * bw, y + 0.01 + 0.5 * bh, 0.5 * d - 0.5 * bd - 0.01},
             {0.5 * bw - 0.001, 0.5 * bh, 0.5 * bd}, rng_.chance(0.1) ? rng_.uniform(-0.1, 0.1) : 0);
      x += bw;
      if (rng_.chance(0.05)) x += rng_.uniform(0.05, 0.15);
    }
    if (fill < 1.0 && step > 0.2) {
      Surface sf;
      const double cx = 0.5 * (x_end + 0.5 * w - t);
      const Vec3 c = f.at(cx, 0, 0);
      sf.frame = Placement{c.x, c.z, f.yaw};
      sf.half_width = 0.5 * (0.5 * w - t - x_end);
      sf.half_depth = 0.5 * d - 0.03;
      sf.height = y + 0.01;
      free.push_back(sf);
    }
  }
  footprints_.push_back(footprint_of(f, w, d));
  return free;
}

void SceneBuilder::board(const Placement& f, double w, double h, double bottom) {
  const int obj = object(trans_id::background, gid::board, "board");
  const double u = rng_.uniform();
  Material m;
  if (u < 0.55) { m.albedo = Vec3{0.85, 0.87, 0.88}; m.specular = 0.4; }
  else if (u < 0.8) { m.albedo = random_color(0.3, 0.45, 0.4, 0.7, 0.15, 0.35); }
  else { m.albedo = random_color(0.05, 0.12, 0.4, 0.7, 0.4, 0.7); m.pattern = Pattern::noise; m.albedo2 = m.albedo * 0.8; m.scale = 0.03; }
  if (u < 0.55 && rng_.chance(0.6)) { m.pattern = Pattern::noise; m.albedo2 = m.albedo * 0.8; m.scale = 0.04; }
  const int mat = material(m);
  const int frame = rng_.chance(0.6) ? metal_material() : wood_material();
  box_at(obj, mat, f, {0, bottom + 0.5 * h, 0.012}, {0.5 * w, 0.5 * h, 0.012});
  const double ft = 0.025;
  box_at(obj, frame, f, {0, bottom + 0.5 * ft, 0.02}, {0.5 * w + ft, 0.5 * ft, 0.02});
  box_at(obj, frame, f, {0, bottom + h - 0.5 * ft, 0.02}, {0.5 * w + ft, 0.5 * ft, 0.02});
  for (double sx : {-1.0, 1.0}) box_at(obj, frame, f, {sx * (0.5 * w + 0.5 * ft), bottom + 0.5 * h, 0.02}, {0.5 * ft, 0.5 * h, 0.02});
  if (rng_.chance(0.5)) box_at(obj, frame, f, {0, bottom - 0.02, 0.06}, {0.5 * w * 0.8, 0.01, 0.05});  // marker tray
}

void SceneBuilder::column(double x, double z, double size, double height, bool round) {
  const int obj = object(trans_id::background, gid::column, "column");
  Material m;
  m.albedo = random_color(0, 1, 0, 0.15, 0.5, 0.9);
  if (rng_.chance(0.5)) { m.pattern = Pattern::noise; m.albedo2 = m.albedo * 0.85; m.scale = 0.2; }
  const int mat = material(m);
  if (round) frustum(obj, mat, x, z, 0, height, 0.5 * size, 0.5 * size);
  else box(obj, mat, {x, 0.5 * height, z}, {0.5 * size, 0.5 * height, 0.5 * size});
  footprints_.push_back(Footprint{x - 0.5 * size, z - 0.5 * size, x + 0.5 * size, z + 0.5 * size});
}

void SceneBuilder::beam(double x0, double z0, double x1, double z1, double H, double drop, double width) {
  const int obj = object(trans_id::background, gid::beam, "beam");
  Material m;
  m.albedo = random_color(0, 1, 0, 0.15, 0.5, 0.92);
  const int mat = material(m);
  const bool along_x = std::abs(x1 - x0) > std::abs(z1 - z0);
  const Vec3 c{0.5 * (x0 + x1), H - 0.5 * drop, 0.5 * (z0 + z1)};
  if (along_x) box(obj, mat, c, {0.5 * std::abs(x1 - x0), 0.5 * drop, 0.5 * width});
  else box(obj, mat, c, {0.5 * width, 0.5 * drop, 0.5 * std::abs(z1 - z0)});
}

void SceneBuilder::clutter_on_floor(const Placement& f) {
  const int obj = object(trans_id::background, gid::clutter, "clutter");
  const int kind = rng_.integer(0, 4);
  double w = 0.4, d = 0.4;
  if (kind == 0) {  // waste bin
    const double r = rng_.uniform(0.12, 0.2), h = rng_.uniform(0.3, 0.6);
    frustum(obj, plastic_material(), f.x, f.z, 0, h, r * 0.85, r);
    w = d = 2 * r;
  } else if (kind == 1) {  // cardboard boxes
    Material m;
    m.albedo = random_color(0.07, 0.1, 0.4, 0.6, 0.5, 0.8);
    const int mat = material(m);
    w = rng_.uniform(0.3, 0.7); d = rng_.uniform(0.3, 0.6);
    double y = 0;
    const int n = rng_.integer(1, 3);
    for (int i = 0; i < n; ++i) {
      const double h = rng_.uniform(0.2, 0.45), s = 1.0 - 0.15 * i;
      box_at(obj, mat, f, {0, y + 0.5 * h, 0}, {0.5 * w * s, 0.5 * h, 0.5 * d * s}, rng_.uniform(-0.2, 0.2));
      y += h;
    }
  } else if (kind == 2) {  // plant
    const double r = rng_.uniform(0.12, 0.22), h = rng_.uniform(0.25, 0.45);
    frustum(obj, plastic_material(), f.x, f.z, 0, h, 0.8 * r, r);
    Material leaf;
    leaf.pattern = Pattern::noise;
    leaf.albedo = random_color(0.22, 0.38, 0.5, 0.9, 0.2, 0.6);
    leaf.albedo2 = leaf.albedo * 0.5;
    leaf.scale = 0.03;
    const int lm = material(leaf);
    const double fh = rng_.uniform(0.4, 1.2);
    frustum(obj, lm, f.x, f.z, h, h + fh, r * 1.6, r * 0.3);
    for (int i = 0; i < 3; ++i)
      box_at(obj, lm, f, {rng_.uniform(-r, r), h + rng_.uniform(0.2, 0.8) * fh, rng_.uniform(-r, r)}, {r, 0.08, r * 0.6}, rng_.uniform(0, kPi));
    w = d = 2 * r;
  } else if (kind == 3) {  // printer / cabinet
    w = rng_.uniform(0.4, 0.9); d = rng_.uniform(0.4, 0.6);
    const double h = rng_.uniform(0.4, 1.1);
    const int mat = plastic_material();
    box_at(obj, mat, f, {0, 0.5 * h, 0}, {0.5 * w, 0.5 * h, 0.5 * d});
    box_at(obj, paint_material(Vec3{0.05, 0.05, 0.06}, 0.4), f, {0, h + 0.03, 0}, {0.4 * w, 0.03, 0.4 * d});
  } else {  // coat stand / lamp
    const int mat = metal_material();
    const double h = rng_.uniform(1.4, 1.8);
    frustum(obj, mat, f.x, f.z, 0, 0.03, 0.18, 0.18);
    frustum(obj, mat, f.x, f.z, 0.03, h, 0.015, 0.015);
    if (rng_.chance(0.5)) frustum(obj, paint_material(random_color(0, 1, 0, 0.5, 0.6, 0.95)), f.x, f.z, h - 0.05, h + 0.2, 0.2, 0.1);
    w = d = 0.36;
  }
  footprints_.push_back(footprint_of(f, w, d));
}

void SceneBuilder::clutter_on_surface(const Surface& s, double lx, double lz) {
  const int obj = object(trans_id::background, gid::clutter, "clutter");
  const Vec3 c = s.frame.at(lx, s.height, lz);
  const Placement f{c.x, c.z, s.frame.yaw + rng_.uniform(-0.5, 0.5)};
  const double y = s.height;
  const int kind = rng_.integer(0, 4);
  if (kind == 0) {  // books
    const int n = rng_.integer(1, 4);
    double yy = y;
    for (int i = 0; i < n; ++i) {
      const double h = rng_.uniform(0.02, 0.05);
      box_at(obj, paint_material(random_color(0, 1, 0.2, 0.9, 0.2, 0.9)), f, {0, yy + 0.5 * h, 0}, {0.1, 0.5 * h, 0.14}, rng_.uniform(-0.2, 0.2));
      yy += h;
    }
  } else if (kind == 1) {  // laptop or monitor
    const int mat = paint_material(random_color(0, 1, 0, 0.1, 0.05, 0.6), 0.4);
    box_at(obj, mat, f, {0, y + 0.01, 0}, {0.17, 0.01, 0.12});
    Material screen;
    screen.albedo = Vec3{0.02, 0.02, 0.03};
    screen.emission = rng_.chance(0.5) ? random_color(0.5, 0.7, 0.1, 0.5, 0.3, 0.7) : Vec3{0, 0, 0};
    screen.specular = 0.6;
    box_at(obj, material(screen), f, {0, y + 0.13, -0.12}, {0.17, 0.11, 0.006}, 0);
  } else if (kind == 2) {  // mug / can (opaque)
    frustum(obj, plastic_material(), c.x, c.z, y, y + rng_.uniform(0.08, 0.12), 0.04, 0.04);
  } else if (kind == 3) {  // papers
    box_at(obj, paint_material(Vec3{0.85, 0.85, 0.82}), f, {0, y + 0.003, 0}, {0.105, 0.003, 0.148});
  } else {  // desk lamp / phone
    const int mat = metal_material();
    frustum(obj, mat, c.x, c.z, y, y + 0.02, 0.07, 0.07);
    frustum(obj, mat, c.x, c.z, y + 0.02, y + 0.35, 0.01, 0.01);
    frustum(obj, paint_material(random_color(0, 1, 0, 0.7, 0.4, 0.95)), c.x, c.z, y + 0.3, y + 0.42, 0.1, 0.05);
  }
}

// ---------------------------------------------------------------- transparent things
int SceneBuilder::cup(double x, double z, double y) {
  const int obj = object(trans_id::cup, gid::clutter, "cup");
  const int glass = vessel_glass_material();
  const double r0 = rng_.uniform(0.026, 0.04), r1 = r0 * rng_.uniform(1.0, 1.35), h = rng_.uniform(0.07, 0.14);
  frustum(obj, glass, x, z, y, y + h, r0, r1);
  if (rng_.chance(0.35)) {
    const double a = rng_.uniform(0, 2 * kPi), rr = 0.5 * (r0 + r1);
    box(obj, glass, {x + (rr + 0.015) * std::sin(a), y + 0.55 * h, z + (rr + 0.015) * std::cos(a)}, {0.004, 0.3 * h, 0.015}, a);
  }
  if (rng_.chance(0.4)) {
    Material liquid;
    liquid.albedo = rng_.chance(0.5) ? random_color(0.02, 0.12, 0.5, 0.9, 0.2, 0.8) : Vec3{0.5, 0.6, 0.65};
    liquid.specular = 0.5;
    const double fill = rng_.uniform(0.3, 0.85);
    frustum(obj, material(liquid), x, z, y + 0.004, y + fill * h, r0 * 0.9, (r0 + (r1 - r0) * fill) * 0.9);
  }
  return obj;
}

int SceneBuilder::bowl(double x, double z, double y) {
  const int obj = object(trans_id::bowl, gid::clutter, "bowl");
  const int glass = vessel_glass_material();
  const double r0 = rng_.uniform(0.03, 0.06), r1 = rng_.uniform(0.07, 0.15), h = rng_.uniform(0.04, 0.09);
  frustum(obj, glass, x, z, y, y + h, r0, r1);
  if (rng_.chance(0.4)) {
    const int fruit = paint_material(random_color(0, 0.2, 0.6, 1.0, 0.5, 0.95), 0.3);
    for (int i = 0; i < 3; ++i) {
      const double a = rng_.uniform(0, 2 * kPi), rr = rng_.uniform(0, 0.5 * r1);
      frustum(obj, fruit, x + rr * std::sin(a), z + rr * std::cos(a), y + 0.01, y + 0.6 * h, 0.02, 0.025);
    }
  }
  return obj;
}

int SceneBuilder::bottle(double x, double z, double y) {
  const int obj = object(trans_id::bottle, gid::clutter, "bottle");
  const int glass = vessel_glass_material();
  const double r = rng_.uniform(0.028, 0.042), h = rng_.uniform(0.14, 0.24), neck = rng_.uniform(0.011, 0.015);
  frustum(obj, glass, x, z, y, y + h, r, r);
  frustum(obj, glass, x, z, y + h, y + h + rng_.uniform(0.03, 0.06), r, neck);
  const double top = scene_.primitives.back().y1;  // top of the shoulder
  frustum(obj, glass, x, z, top, top + 0.025, neck, neck);
  frustum(obj, paint_material(random_color(0, 1, 0.3, 0.9, 0.3, 0.95), 0.3), x, z, top + 0.025, top + 0.045, neck * 1.15, neck * 1.15);
  if (rng_.chance(0.6)) {
    Material water;
    water.glass = true;
    water.tint = Vec3{0.8, 0.9, 0.95};
    water.reflectivity = 0.05;
    water.refraction_bend = 0.3;
    frustum(obj, material(water), x, z, y + 0.003, y + h * rng_.uniform(0.4, 0.95), r * 0.9, r * 0.9);
  }
  if (rng_.chance(0.5))  // label
    frustum(obj, paint_material(random_color(0, 1, 0.3, 0.9, 0.4, 0.95), 0.1), x, z, y + 0.35 * h, y + 0.6 * h, r * 1.01, r * 1.01);
  return obj;
}

int SceneBuilder::jar(double x, double z, double y) {
  const int obj = object(trans_id::jar, gid::clutter, "jar");
  const int glass = vessel_glass_material();
  const double r = rng_.uniform(0.04, 0.085), h = rng_.uniform(0.1, 0.25);
  frustum(obj, glass, x, z, y, y + h, r, r);
  frustum(obj, glass, x, z, y + h, y + h + 0.015, r, r * 0.85);
  frustum(obj, rng_.chance(0.5) ? metal_material() : plastic_material(), x, z, y + h + 0.015, y + h + 0.035, r * 0.88, r * 0.88);
  if (rng_.chance(0.7)) {
    Material content;
    content.pattern = Pattern::noise;
    content.albedo = random_color(0, 1, 0.3, 0.9, 0.3, 0.9);
    content.albedo2 = content.albedo * 0.6;
    content.scale = 0.01;
    frustum(obj, material(content), x, z, y + 0.004, y + h * rng_.uniform(0.3, 0.9), r * 0.9, r * 0.9);
  }
  return obj;
}

int SceneBuilder::eyeglasses(double x, double z, double y, double yaw) {
  const int obj = object(trans_id::eyeglass, gid::clutter, "eyeglass");
  Material lens_m;
  lens_m.glass = true;
  lens_m.tint = rng_.chance(0.25) ? Vec3{0.35, 0.33, 0.3} : Vec3{0.9, 0.93, 0.92};
  lens_m.reflectivity = 0.12;
  lens_m.refraction_bend = 0.2;
  const int lens = material(lens_m);
  const int frame = rng_.chance(0.5) ? paint_material(random_color(0, 0.1, 0.3, 0.8, 0.05, 0.4), 0.4) : metal_material();
  const Placement f{x, z, yaw};
  const double lw = rng_.uniform(0.022, 0.028), lh = rng_.uniform(0.014, 0.02);
  for (double s : {-1.0, 1.0}) {
    box_at(obj, lens, f, {s * (lw + 0.009), y + lh + 0.002, 0}, {lw, lh, 0.0015});
    box_at(obj, frame, f, {s * (lw + 0.009), y + 0.001, 0}, {lw, 0.0015, 0.002});   // lower rim
    box_at(obj, frame, f, {s * (2 * lw + 0.011), y + 0.03, -0.06}, {0.0015, 0.003, 0.06});  // temple
  }
  box_at(obj, frame, f, {0, y + 2 * lh + 0.004, 0}, {2 * lw + 0.012, 0.003, 0.0025});  // brow bar and bridge
  return obj;
}

int SceneBuilder::storage_box(const Placement& f, double y, double w, double d, double h) {
  const int obj = object(trans_id::storage_box, gid::clutter, "storage_box");
  box_at(obj, plastic_glass_material(), f, {0, y + 0.5 * h, 0}, {0.5 * w, 0.5 * h, 0.5 * d});
  box_at(obj, plastic_material(), f, {0, y + h + 0.012, 0}, {0.5 * w + 0.01, 0.012, 0.5 * d + 0.01});
  const int n = rng_.integer(0, 4);
  for (int i = 0; i < n; ++i) {
    const double bw = rng_.uniform(0.2, 0.45) * w, bd = rng_.uniform(0.2, 0.45) * d, bh = rng_.uniform(0.2, 0.8) * h;
    box_at(obj, paint_material(random_color(0, 1, 0.2, 0.9, 0.2, 0.9), 0.2), f,
           {rng_.uniform(-0.5 * w + 0.5 * bw, 0.5 * w - 0.5 * bw), y + 0.005 + 0.5 * bh, rng_.uniform(-0.5 * d + 0.5 * bd, 0.5 * d - 0.5 * bd)},
           {0.5 * bw, 0.5 * bh, 0.5 * bd});
  }
  return obj;
}

int SceneBuilder::tank(const Placement& f, double y, double w, double d, double h) {
  const int obj = object(trans_id::jar, gid::clutter, "tank");
  Material water;
  water.glass = true;
  water.tint = Vec3{rng_.uniform(0.55, 0.75), rng_.uniform(0.75, 0.9), rng_.uniform(0.75, 0.92)};
  water.reflectivity = 0.1;
  water.refraction_shift = 0.03;
  box_at(obj, material(water), f, {0, y + 0.5 * h, 0}, {0.5 * w, 0.5 * h, 0.5 * d});
  const int rim = paint_material(Vec3{0.02, 0.02, 0.02}, 0.4);
  box_at(obj, rim, f, {0, y + h + 0.015, 0}, {0.5 * w + 0.01, 0.015, 0.5 * d + 0.01});
  box_at(obj, rim, f, {0, y + 0.01, 0}, {0.5 * w + 0.01, 0.01, 0.5 * d + 0.01});
  Material gravel;
  gravel.pattern = Pattern::noise;
  gravel.albedo = random_color(0.05, 0.15, 0.2, 0.6, 0.4, 0.8);
  gravel.albedo2 = gravel.albedo * 0.5;
  gravel.scale = 0.01;
  box_at(obj, material(gravel), f, {0, y + 0.04, 0}, {0.5 * w - 0.01, 0.02, 0.5 * d - 0.01});
  const int plant = paint_material(random_color(0.25, 0.4, 0.5, 0.9, 0.3, 0.7));
  for (int i = 0; i < 3; ++i)
    box_at(obj, plant, f, {rng_.uniform(-0.4, 0.4) * w, y + 0.06 + 0.25 * h, rng_.uniform(-0.3, 0.3) * d}, {0.01, 0.25 * h, 0.02}, rng_.uniform(0, kPi));
  const int fish = paint_material(random_color(0.0, 0.12, 0.7, 1.0, 0.7, 1.0), 0.4);
  for (int i = 0; i < rng_.integer(1, 4); ++i)
    box_at(obj, fish, f, {rng_.uniform(-0.4, 0.4) * w, y + rng_.uniform(0.3, 0.8) * h, rng_.uniform(-0.3, 0.3) * d}, {0.025, 0.012, 0.006}, rng_.uniform(-0.3, 0.3));
  return obj;
}

int SceneBuilder::freezer(const Placement& f, double w, double h, double d) {
  const int obj = object(trans_id::freezer, gid::clutter, "freezer");
  const int body = rng_.chance(0.6) ? paint_material(random_color(0, 1, 0, 0.1, 0.8, 0.97), 0.3) : metal_material();
  const double t = 0.05;
  box_at(obj, body, f, {0, 0.5 * h, -0.5 * d + 0.5 * t}, {0.5 * w, 0.5 * h, 0.5 * t});
  for (double sx : {-1.0, 1.0}) box_at(obj, body, f, {sx * (0.5 * w - 0.5 * t), 0.5 * h, 0}, {0.5 * t, 0.5 * h, 0.5 * d});
  box_at(obj, body, f, {0, h - 0.1, 0}, {0.5 * w, 0.1, 0.5 * d});      // top with the light box
  box_at(obj, body, f, {0, 0.08, 0}, {0.5 * w, 0.08, 0.5 * d});         // base
  Material lamp;
  lamp.albedo = Vec3{0.9, 0.95, 1.0};
  lamp.emission = Vec3{0.8, 0.9, 1.0};
  box_at(obj, material(lamp), f, {0, h - 0.205, 0}, {0.5 * w - t, 0.005, 0.5 * d - 0.08});
  const int shelf = metal_material();
  const int shelves = rng_.integer(3, 5);
  const double y0 = 0.16, y1 = h - 0.21, step = (y1 - y0) / shelves;
  for (int s = 0; s < shelves; ++s) {
    const double y = y0 + s * step;
    if (s > 0) box_at(obj, shelf, f, {0, y, 0}, {0.5 * w - t, 0.005, 0.5 * d - 0.08});
    double x = -0.5 * w + t + 0.02;
    while (x < 0.5 * w - t - 0.08) {
      const double pw = rng_.uniform(0.05, 0.12), ph = std::min(step - 0.03, rng_.uniform(0.08, 0.25));
      box_at(obj, paint_material(random_color(0, 1, 0.3, 1.0, 0.4, 1.0), 0.3), f, {x + 0.5 * pw, y + 0.005 + 0.5 * ph, rng_.uniform(-0.1, 0.05)},
             {0.5 * pw - 0.003, 0.5 * ph, rng_.uniform(0.04, 0.1)});
      x += pw + rng_.uniform(0.0, 0.03);
    }
  }
  // glass front door with frame and handle
  const int frame = metal_material();
  const double ft = 0.04, zf = 0.5 * d - 0.02;
  for (double sx : {-1.0, 1.0}) box_at(obj, frame, f, {sx * (0.5 * w - 0.5 * ft), 0.5 * (0.16 + h - 0.2), zf}, {0.5 * ft, 0.5 * (h - 0.36), 0.02});
  box_at(obj, frame, f, {0, 0.16 + 0.5 * ft, zf}, {0.5 * w, 0.5 * ft, 0.02});
  box_at(obj, frame, f, {0, h - 0.2 - 0.5 * ft, zf}, {0.5 * w, 0.5 * ft, 0.02});
  const int doors = w > 1.0 ? 2 : 1;
  for (int i = 1; i < doors; ++i) box_at(obj, frame, f, {0, 0.5 * (0.16 + h - 0.2), zf}, {0.5 * ft, 0.5 * (h - 0.36), 0.02});
  box_at(obj, pane_glass_material(), f, {0, 0.5 * (0.16 + h - 0.2), zf}, {0.5 * w - 0.01, 0.5 * (h - 0.36), 0.006});
  box_at(obj, frame, f, {0.5 * w - 0.1, 0.5 * h, zf + 0.04}, {0.012, 0.3, 0.012});
  scene_.lights.push_back(Light{f.at(0, h - 0.3, 0), Vec3{0.5, 0.55, 0.6}, 0.6});
  footprints_.push_back(footprint_of(f, w, d));
  return obj;
}

int SceneBuilder::glass_shelf(const Placement& f, double w, double h, double d) {
  const int obj = object(trans_id::shelf, gid::bookcase, "glass_shelf");
  const int post = metal_material();
  const int glass = pane_glass_material();
  for (double sx : {-1.0, 1.0})
    for (double sz : {-1.0, 1.0}) {
      const Vec3 c = f.at(sx * (0.5 * w - 0.015), 0, sz * (0.5 * d - 0.015));
      frustum(obj, post, c.x, c.z, 0, h, 0.012, 0.012);
    }
  const int plates = rng_.integer(3, 5);
  const double step = (h - 0.1) / (plates - 1);
  for (int i = 0; i < plates; ++i) {
    const double y = 0.1 + step * i;
    box_at(obj, glass, f, {0, y, 0}, {0.5 * w, 0.006, 0.5 * d});
    if (i > 0 && i + 1 < plates && rng_.chance(0.5)) {
      Surface s;
      s.frame = f;
      s.half_width = 0.5 * w - 0.05;
      s.half_depth = 0.5 * d - 0.05;
      s.height = y + 0.006;
      const int n = rng_.integer(1, 2);
      for (int k = 0; k < n; ++k) {
        const double lx = rng_.uniform(-s.half_width, s.half_width) * 0.8;
        if (rng_.chance(0.5)) clutter_on_surface(s, lx, 0);
        else transparent_on_surface(s, lx, 0);
      }
    }
  }
  footprints_.push_back(footprint_of(f, w, d));
  return obj;
}

int SceneBuilder::transparent_on_surface(const Surface& s, double lx, double lz, int cls) {
  const Vec3 c = s.frame.at(lx, s.height, lz);
  if (cls < 0) {
    const double u = rng_.uniform();
    cls = u < 0.3 ? trans_id::cup : u < 0.5 ? trans_id::bottle : u < 0.68 ? trans_id::bowl : u < 0.86 ? trans_id::jar : trans_id::eyeglass;
  }
  switch (cls) {
    case trans_id::cup: return cup(c.x, c.z, s.height);
    case trans_id::bottle: return bottle(c.x, c.z, s.height);
    case trans_id::bowl: return bowl(c.x, c.z, s.height);
    case trans_id::jar: return jar(c.x, c.z, s.height);
    case trans_id::eyeglass: return eyeglasses(c.x, c.z, s.height, s.frame.yaw + rng_.uniform(-1.2, 1.2));
    case trans_id::storage_box: {
      const double w = std::min(2 * s.half_width, rng_.uniform(0.25, 0.45)), d = std::min(2 * s.half_depth, rng_.uniform(0.2, 0.35));
      return storage_box(Placement{c.x, c.z, s.frame.yaw}, s.height, w, d, rng_.uniform(0.12, 0.3));
    }
    default: return cup(c.x, c.z, s.height);
  }
}

}  // namespace t4t::sim
