// Room views for the datasets: a room with openings (windows to the outdoors, doors, glass doors
// and glass walls to neighbouring rooms), furnished, lit, and a camera aimed at the view's class.
#include "t4t/sim/world.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "layout.h"
#include "t4t/data/classes.h"

namespace t4t::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;

enum class SideUse { plain, windows, doors, glass_wall };

struct RoomPlan {
  RoomSpec main;
  std::vector<RoomSpec> neighbours;
  bool windows = false;
};

RoomPlan plan_room(Rng& rng, int focus_trans, int focus_general) {
  RoomPlan plan;
  RoomSpec& r = plan.main;
  r.x0 = 0;
  r.x1 = rng.uniform(3.5, 9.0);
  r.z0 = 0;
  r.z1 = rng.uniform(3.5, 9.0);
  r.height = rng.uniform(2.5, 3.3);
  const double H = r.height;
  std::vector<int> sides = {0, 1, 2, 3};
  for (int i = 3; i > 0; --i) std::swap(sides[i], sides[rng.integer(0, i)]);
  SideUse use[4] = {SideUse::plain, SideUse::plain, SideUse::plain, SideUse::plain};
  int next = 0;
  const bool want_window = focus_trans == trans_id::window || focus_general == general_id::window || rng.chance(0.5);
  const bool want_glass_wall = focus_trans == trans_id::glass_wall || rng.chance(0.2);
  const bool want_glass_door = focus_trans == trans_id::glass_door || rng.chance(0.35);
  const bool want_door = focus_general == general_id::door || rng.chance(0.7);
  if (want_window) use[sides[next++]] = SideUse::windows;
  if (want_glass_wall) use[sides[next++]] = SideUse::glass_wall;
  if (want_glass_door || want_door) use[sides[next++]] = SideUse::doors;
  for (int s = 0; s < 4; ++s) {
    const double lo = s < 2 ? r.x0 : r.z0, hi = s < 2 ? r.x1 : r.z1, L = hi - lo;
    auto& openings = r.openings[s];
    switch (use[s]) {
      case SideUse::plain: break;
      case SideUse::windows: {
        const int n = std::max(1, static_cast<int>(L / rng.uniform(1.8, 3.0)));
        const double w = rng.uniform(0.8, std::max(0.9, std::min(2.2, L / n - 0.4)));
        const double bottom = rng.uniform(0.5, 1.0), top = H - rng.uniform(0.2, 0.6);
        for (int i = 0; i < n; ++i) openings.push_back({OpeningKind::window, lo + L * (i + 0.5) / n, w, bottom, top});
        plan.windows = true;
        break;
      }
      case SideUse::glass_wall: {
        const double m0 = rng.chance(0.5) ? 0.0 : rng.uniform(0.2, 0.8), m1 = rng.chance(0.5) ? 0.0 : rng.uniform(0.2, 0.8);
        const double top = rng.chance(0.5) ? H : H - rng.uniform(0.2, 0.5);
        openings.push_back({OpeningKind::glass_wall, lo + m0 + 0.5 * (L - m0 - m1), L - m0 - m1, 0, top});
        plan.neighbours.push_back(neighbour_of(r, s, rng.uniform(2.5, 5.0)));
        break;
      }
      case SideUse::doors: {
        std::vector<OpeningKind> kinds;
        if (want_glass_door) kinds.push_back(OpeningKind::glass_door);
        if (want_door && (kinds.empty() || L > 4.5)) kinds.push_back(OpeningKind::wooden_door);
        const int n = static_cast<int>(kinds.size());
        for (int i = 0; i < n; ++i) {
          const bool glass = kinds[i] == OpeningKind::glass_door;
          const double w = glass && rng.chance(0.4) ? rng.uniform(1.5, 1.9) : rng.uniform(0.82, 1.0);
          const double slot = L / n;
          const double c = lo + slot * i + rng.uniform(0.5 * w + 0.25, std::max(0.5 * w + 0.26, slot - 0.5 * w - 0.25));
          openings.push_back({kinds[i], c, std::min(w, L - 0.3), 0, std::min(H - 0.15, rng.uniform(2.0, 2.3))});
        }
        if (want_glass_door) plan.neighbours.push_back(neighbour_of(r, s, rng.uniform(2.5, 5.0)));
        break;
      }
    }
  }
  return plan;
}

struct CameraPick {
  Camera camera;
  bool ok = false;
};

bool target_visible(const Scene& scene, const Vec3& eye, int target) {
  // aim at the object's own parts (the centre of a glass shelf or of eyeglasses is empty space)
  std::vector<Vec3> points;
  for (const Primitive& p : scene.primitives)
    if (p.object == target) points.push_back(p.center);
  const size_t step = std::max<size_t>(1, points.size() / 9);
  int hits = 0, tried = 0;
  for (size_t i = 0; i < points.size(); i += step) {
    ++tried;
    Hit h;
    if (scene.intersect(Ray{eye, points[i] - eye}, 1e-4, 1.0 + 1e-3, &h) && scene.primitives[h.primitive].object == target) ++hits;
  }
  return hits >= std::min(2, tried) && hits * 3 >= tried;
}

void aim(Camera* cam, const Vec3& at, Rng& rng, double jitter) {
  const Vec3 d = at - cam->position;
  cam->yaw = std::atan2(d.x, d.z) + rng.uniform(-jitter, jitter) * 0.5 * cam->hfov;
  cam->pitch = std::atan2(d.y, std::hypot(d.x, d.z)) + rng.uniform(-jitter, jitter) * 0.35 * cam->hfov;
}

bool free_spot(const Scene& scene, const std::vector<Footprint>& fps, const Vec3& p, double margin) {
  if (scene.inside_solid(p, margin)) return false;
  for (const auto& f : fps)
    if (p.x > f.x0 - margin && p.x < f.x1 + margin && p.z > f.z0 - margin && p.z < f.z1 + margin && p.y < 2.0) return false;
  return true;
}

CameraPick room_camera(const Scene& scene, const RoomSpec& r, const std::vector<Footprint>& fps, Rng& rng,
                       int target, int focus_general, int height, int width) {
  CameraPick pick;
  Camera& cam = pick.camera;
  cam.width = width;
  cam.height = height;
  for (int attempt = 0; attempt < 60; ++attempt) {
    cam.hfov = rng.uniform(55, 75) * kPi / 180;
    cam.roll = rng.normal(0, 0.02);
    cam.position = Vec3{rng.uniform(r.x0 + 0.4, r.x1 - 0.4), rng.uniform(1.4, 1.8), rng.uniform(r.z0 + 0.4, r.z1 - 0.4)};
    if (!free_spot(scene, fps, cam.position, 0.25)) continue;
    if (target >= 0 && attempt < 45) {
      const SceneObject& o = scene.objects[target];
      if (!target_visible(scene, cam.position, target)) continue;
      aim(&cam, o.center, rng, 0.5);
    } else {
      cam.yaw = rng.uniform(0, 2 * kPi);
      cam.pitch = rng.uniform(-0.5, 0.15);
    }
    if (focus_general == general_id::ceiling) cam.pitch = rng.uniform(0.25, 0.55);
    else if (focus_general == general_id::floor) cam.pitch = rng.uniform(-0.8, -0.4);
    cam.pitch = std::clamp(cam.pitch, -0.85, 0.6);
    Hit h;
    const Ray centre = cam.pixel_ray(0.5 * width, 0.5 * height);
    if (!scene.intersect(centre, 1e-4, 1e4, &h) || h.t < 0.9) continue;
    pick.ok = true;
    return pick;
  }
  return pick;
}

CameraPick closeup_camera(const Scene& scene, const RoomSpec& r, const std::vector<Footprint>& fps, Rng& rng,
                          int target, int height, int width) {
  CameraPick pick;
  Camera& cam = pick.camera;
  cam.width = width;
  cam.height = height;
  const SceneObject& o = scene.objects[target];
  const bool stuff = is_transparent_stuff(o.trans);
  // seen from the front: windows, doors and glass walls sit in a wall, freezers stand against one
  const bool wall_facing = stuff || o.trans == trans_id::freezer;
  // the inward normal of the nearest wall
  Vec3 normal{0, 0, 1};
  if (wall_facing) {
    const double d[4] = {std::abs(o.center.z - r.z0), std::abs(o.center.z - r.z1), std::abs(o.center.x - r.x0), std::abs(o.center.x - r.x1)};
    const int s = static_cast<int>(std::min_element(d, d + 4) - d);
    normal = s == 0 ? Vec3{0, 0, 1} : s == 1 ? Vec3{0, 0, -1} : s == 2 ? Vec3{1, 0, 0} : Vec3{-1, 0, 0};
  }
  const double extent = std::max({o.size.x, o.size.y, o.size.z, 0.05});
  for (int attempt = 0; attempt < 80; ++attempt) {
    cam.hfov = rng.uniform(55, 75) * kPi / 180;
    cam.roll = rng.normal(0, 0.03);
    const double fill = rng.uniform(0.35, 0.85);
    double dist = std::clamp(extent / (2 * std::tan(0.5 * cam.hfov) * fill), 0.3, 5.0);
    if (attempt > 40) dist *= rng.uniform(1.0, 1.8);
    if (wall_facing) {
      const double a = rng.uniform(-0.7, 0.7);
      const Vec3 dir{normal.x * std::cos(a) - normal.z * std::sin(a), 0, normal.x * std::sin(a) + normal.z * std::cos(a)};
      cam.position = Vec3{o.center.x, 0, o.center.z} + dir * dist;
      cam.position.y = rng.uniform(1.4, 1.8);
    } else {
      const double az = rng.uniform(0, 2 * kPi), el = rng.uniform(0.2, 0.85);
      cam.position = o.center + Vec3{std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el)} * dist;
      cam.position.y = std::clamp(cam.position.y, 0.6, 1.9);
    }
    const Vec3& p = cam.position;
    if (p.x < r.x0 + 0.15 || p.x > r.x1 - 0.15 || p.z < r.z0 + 0.15 || p.z > r.z1 - 0.15) continue;
    if (scene.inside_solid(p, 0.1)) continue;
    (void)fps;
    if (!target_visible(scene, p, target)) continue;
    aim(&cam, o.center, rng, 0.35);
    pick.ok = true;
    return pick;
  }
  return pick;
}

RenderOptions random_render_options(Rng& rng, uint64_t seed, uint64_t index) {
  RenderOptions ro;
  ro.noise_seed = mix_seed(seed * 0x9e37 + index);
  ro.glass_seed = mix_seed(seed + 0x51 * index + 7);
  ro.exposure = rng.uniform(0.85, 1.4);
  ro.color_noise = rng.uniform(0.5, 5.0);
  ro.blur_sigma = rng.chance(0.5) ? rng.uniform(0.3, 1.1) : 0.0;
  ro.depth_noise_b = rng.uniform(0.0015, 0.004);
  return ro;
}

}  // namespace

int focus_class_of_index(ViewStyle style, uint64_t index) {
  if (style == ViewStyle::closeup) return 1 + static_cast<int>(index % 11);
  return static_cast<int>(index % 13);
}

SimView generate_view(uint64_t seed, uint64_t index, ViewStyle style, int height, int width, int focus_class,
                      Appearance appearance) {
  Rng rng = Rng::for_scene(seed, index, style == ViewStyle::closeup ? 1 : 2);
  const int focus = focus_class >= 0 ? focus_class : focus_class_of_index(style, index);
  const int ft = style == ViewStyle::closeup ? focus : -1;
  const int fg = style == ViewStyle::room ? focus : -1;
  SimView view;
  for (int attempt = 0; attempt < 4; ++attempt) {
    SceneBuilder b(rng);
    RoomPlan plan = plan_room(rng, ft, fg);
    b.room(plan.main);
    for (auto& n : plan.neighbours) b.room(n);
    reserve_openings(b, plan.main);
    FurnishOptions fo;
    fo.focus_trans = ft;
    fo.focus_general = fg;
    furnish_room(b, plan.main, fo);
    for (auto& n : plan.neighbours) {
      FurnishOptions nf;
      nf.amount = 0.6;
      furnish_room(b, n, nf);
    }
    light_room(b, plan.main, b.scene());
    for (auto& n : plan.neighbours) light_room(b, n, b.scene());
    const double amb = rng.uniform(0.12, 0.3);
    b.scene().ambient = Vec3{amb, amb * rng.uniform(0.95, 1.05), amb * rng.uniform(0.95, 1.08)};
    if (plan.windows) b.outdoors(Vec3{0.5 * (plan.main.x0 + plan.main.x1), 0, 0.5 * (plan.main.z0 + plan.main.z1)}, 16.0);
    const std::vector<Footprint> fps = b.footprints();
    view.scene = b.finish();
    const Targets targets = collect_targets(view.scene, plan.main, 0.2);
    const std::vector<int>& candidates = style == ViewStyle::closeup ? targets.by_trans[focus] : targets.by_general[focus];
    const int target = candidates.empty() ? -1 : candidates[rng.integer(0, static_cast<int>(candidates.size()) - 1)];
    CameraPick pick;
    if (style == ViewStyle::closeup && target >= 0) pick = closeup_camera(view.scene, plan.main, fps, rng, target, height, width);
    const bool general_stuff = focus == general_id::wall || focus == general_id::floor || focus == general_id::ceiling;
    if (!pick.ok)
      pick = room_camera(view.scene, plan.main, fps, rng, general_stuff || style == ViewStyle::closeup ? -1 : target, fg, height, width);
    view.camera = pick.camera;
    view.focus_object = target;
    view.focus_class = focus;
    if (pick.ok && (target >= 0 || general_stuff)) break;
  }
  view.render = random_render_options(rng, seed, index);
  if (appearance == Appearance::wide) {
    Rng wide = Rng::for_scene(seed, index, 4);
    widen_appearance(view.scene, view.render, view.camera.position, wide);
  }
  return view;
}

RenderedFrame render_view(const SimView& view, int threads) {
  RenderOptions ro = view.render;
  ro.threads = threads;
  return render(view.scene, view.camera, ro);
}

cv::Mat preview_image(uint64_t seed, int height, int width, int threads) {
  std::vector<cv::Mat> rows;
  for (ViewStyle style : {ViewStyle::room, ViewStyle::closeup}) {
    const SimView view = generate_view(seed, 0, style, height, width, style == ViewStyle::closeup ? 1 + static_cast<int>(seed % 11) : -1);
    const RenderedFrame f = render_view(view, threads);
    std::vector<cv::Mat> parts = {f.bgr, colorize_depth(f.sensor_depth), colorize_labels(f.trans_ids, class_set("trans10k").palette_rgb),
                                  colorize_labels(f.general_ids, class_set("stanford2d3d").palette_rgb)};
    cv::Mat row;
    cv::hconcat(parts, row);
    rows.push_back(row);
  }
  cv::Mat out;
  cv::vconcat(rows, out);
  return out;
}

}  // namespace t4t::sim
