// Walks through a corridor towards glass, round a corner, with the ground truth beside the TUM
// RGB-D sequence.
#include "t4t/sim/walk.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "layout.h"
#include "t4t/core/error.h"
#include "t4t/core/image_io.h"
#include "t4t/data/classes.h"
#include "t4t/sim/bench.h"
#include "t4t/sim/dataset.h"

namespace t4t::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;

struct Point2 {
  double x, z;
};

std::vector<Point2> chaikin(std::vector<Point2> p, int iterations) {
  for (int it = 0; it < iterations; ++it) {
    if (p.size() < 3) return p;
    std::vector<Point2> q;
    q.push_back(p.front());
    for (size_t i = 0; i + 1 < p.size(); ++i) {
      const Point2 a = p[i], b = p[i + 1];
      q.push_back({0.75 * a.x + 0.25 * b.x, 0.75 * a.z + 0.25 * b.z});
      q.push_back({0.25 * a.x + 0.75 * b.x, 0.25 * a.z + 0.75 * b.z});
    }
    q.push_back(p.back());
    p = std::move(q);
  }
  return p;
}

// Position at arc length s along a polyline (clamped to its ends).
Point2 along(const std::vector<Point2>& p, const std::vector<double>& cum, double s) {
  if (s <= 0) return p.front();
  if (s >= cum.back()) return p.back();
  const size_t i = static_cast<size_t>(std::upper_bound(cum.begin(), cum.end(), s) - cum.begin()) - 1;
  const double seg = cum[i + 1] - cum[i];
  const double t = seg > 0 ? (s - cum[i]) / seg : 0;
  return {p[i].x + t * (p[i + 1].x - p[i].x), p[i].z + t * (p[i + 1].z - p[i].z)};
}

// Camera-to-world rotation as a quaternion (x, y, z, w) in TUM's camera frame (x right, y down, z forward).
void camera_quaternion(const Camera& c, double q[4]) {
  const Vec3 r = c.right(), d = -c.up(), f = c.forward();
  const double m00 = r.x, m01 = d.x, m02 = f.x, m10 = r.y, m11 = d.y, m12 = f.y, m20 = r.z, m21 = d.z, m22 = f.z;
  const double tr = m00 + m11 + m22;
  double x, y, z, w;
  if (tr > 0) {
    const double s = std::sqrt(tr + 1.0) * 2;
    w = 0.25 * s; x = (m21 - m12) / s; y = (m02 - m20) / s; z = (m10 - m01) / s;
  } else if (m00 > m11 && m00 > m22) {
    const double s = std::sqrt(1.0 + m00 - m11 - m22) * 2;
    w = (m21 - m12) / s; x = 0.25 * s; y = (m01 + m10) / s; z = (m02 + m20) / s;
  } else if (m11 > m22) {
    const double s = std::sqrt(1.0 + m11 - m00 - m22) * 2;
    w = (m02 - m20) / s; x = (m01 + m10) / s; y = 0.25 * s; z = (m12 + m21) / s;
  } else {
    const double s = std::sqrt(1.0 + m22 - m00 - m11) * 2;
    w = (m10 - m01) / s; x = (m02 + m20) / s; y = (m12 + m21) / s; z = 0.25 * s;
  }
  q[0] = x; q[1] = y; q[2] = z; q[3] = w;
}

void measure_ahead(const Scene& scene, WalkFrame* f) {
  const Vec3 dir = f->direction;
  const Vec3 side{dir.z, 0, -dir.x};
  const Vec3 base{f->camera.position.x, 0, f->camera.position.z};
  for (double h : {0.3, 0.8, 1.3, 1.7})
    for (double lateral : {-0.25, 0.0, 0.25}) {
      Hit hit;
      if (!scene.intersect(Ray{base + side * lateral + Vec3{0, h, 0}, dir}, 1e-4, 10.0, &hit)) continue;
      const SceneObject& o = scene.object_of(hit.primitive);
      if (o.general == general_id::floor || o.general == general_id::ceiling) continue;
      if (f->obstacle_distance < 0 || hit.t < f->obstacle_distance) f->obstacle_distance = hit.t;
      if (o.trans != 0 && (f->glass_distance < 0 || hit.t < f->glass_distance)) {
        f->glass_distance = hit.t;
        f->glass_object = scene.primitives[hit.primitive].object;
        f->glass_class = o.trans;
      }
    }
}

}  // namespace

std::string walk_timestamp(double seconds) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6f", seconds);
  return buf;
}

Walk generate_walk(uint64_t seed, uint64_t walk_index, int frames, double fps, int height, int width) {
  check(frames >= 1, "a walk needs at least one frame, got " + std::to_string(frames));
  check(fps > 0 && fps <= 1000, "--fps must be in (0, 1000], got " + std::to_string(fps));
  Walk walk;
  walk.seed = seed;
  walk.index = walk_index;
  walk.fps = fps;
  Rng rng = Rng::for_scene(seed, kWalkIndexBase + walk_index, 3);
  SceneBuilder b(rng);
  const double T = 0.15;
  const double speed = rng.uniform(0.9, 1.3), step = speed / fps;
  const double path_len = std::max(frames - 1, 1) * step;
  const double cw = rng.uniform(1.6, 2.8), ch = rng.uniform(2.5, 3.0);
  // the walker stops `stop` metres before the end of the corridor (glass or door), within 1 m of it,
  // and turns into a side corridor `wc` wide
  const double stop = rng.uniform(0.45, 0.8), wc = rng.uniform(std::max(1.4, 2 * stop + 0.2), 2.2);
  const double frac = rng.uniform(0.55, 0.75), start_z = 0.8;
  const double L = std::max(5.0, start_z + frac * path_len + stop);
  const double Lc = std::max(4.0, (1 - frac) * path_len + 3.0);
  const int turn_side = rng.chance(0.5) ? 3 : 2;  // east (+x) or west (-x)
  const int other_side = turn_side == 3 ? 2 : 3;
  const double turn_sign = turn_side == 3 ? 1.0 : -1.0;

  RoomSpec main;
  main.x0 = -0.5 * cw;
  main.x1 = 0.5 * cw;
  main.z0 = 0;
  main.z1 = L;
  main.height = ch;
  main.wall_thickness = T;
  // the end of the corridor
  const double u = rng.uniform();
  Opening end;
  if (u < 0.38) {
    walk.end_kind = "glass_door";
    const double w = std::min(cw - 0.2, rng.chance(0.4) ? rng.uniform(1.4, 1.8) : rng.uniform(0.9, 1.05));
    end = {OpeningKind::glass_door, rng.uniform(-0.15, 0.15) * (cw - w), w, 0, std::min(ch - 0.15, rng.uniform(2.0, 2.3))};
  } else if (u < 0.75) {
    walk.end_kind = "glass_wall";
    end = {OpeningKind::glass_wall, 0, cw, 0, rng.chance(0.5) ? ch : ch - rng.uniform(0.2, 0.4)};
  } else {
    walk.end_kind = "door";
    const double w = std::min(cw - 0.2, rng.uniform(0.85, 1.0));
    end = {OpeningKind::wooden_door, rng.uniform(-0.3, 0.3) * (cw - w), w, 0, std::min(ch - 0.15, rng.uniform(2.0, 2.2))};
  }
  main.openings[1].push_back(end);
  main.openings[turn_side].push_back({OpeningKind::empty, L - 0.5 * wc, wc, 0, ch - rng.uniform(0.0, 0.3)});
  // side features along the corridor
  std::vector<RoomSpec> side_rooms;
  bool windows = false;
  const double feature_end = L - wc - 1.2;
  for (int s : {other_side, turn_side}) {
    if (feature_end < 2.5) break;
    const double v = rng.uniform();
    const double a = rng.uniform(0.8, std::max(0.9, feature_end - 2.0));
    const double len = std::min(feature_end - a, rng.uniform(2.0, 4.5));
    if (v < 0.45 && len > 1.5) {  // a glass wall onto a room
      main.openings[s].push_back({OpeningKind::glass_wall, a + 0.5 * len, len, 0, rng.chance(0.5) ? ch : ch - rng.uniform(0.2, 0.4)});
      RoomSpec r;
      r.height = ch;
      r.z0 = std::max(0.1, a - rng.uniform(0.2, 0.8));
      r.z1 = std::min(feature_end + 0.3, a + len + rng.uniform(0.2, 0.8));
      const double depth = rng.uniform(2.5, 4.5);
      if (s == 3) { r.x0 = 0.5 * cw + T; r.x1 = r.x0 + depth; r.skip_wall[2] = true; }
      else { r.x1 = -0.5 * cw - T; r.x0 = r.x1 - depth; r.skip_wall[3] = true; }
      side_rooms.push_back(r);
    } else if (v < 0.7 && s == other_side) {  // windows to the outdoors
      const int n = std::max(1, static_cast<int>((feature_end - 1.0) / rng.uniform(2.0, 3.5)));
      const double w = rng.uniform(0.8, 1.6), bottom = rng.uniform(0.6, 1.0), top = ch - rng.uniform(0.2, 0.5);
      for (int i = 0; i < n; ++i)
        main.openings[s].push_back({OpeningKind::window, 1.0 + (feature_end - 1.0) * (i + 0.5) / n, w, bottom, top});
      windows = true;
    } else {  // wooden doors
      const int n = rng.integer(1, 2);
      for (int i = 0; i < n; ++i) {
        const double slot = (feature_end - 1.0) / n;
        main.openings[s].push_back({OpeningKind::wooden_door, 1.0 + slot * (i + 0.5) + rng.uniform(-0.2, 0.2) * slot,
                                    rng.uniform(0.85, 1.0), 0, std::min(ch - 0.15, rng.uniform(2.0, 2.2))});
      }
    }
  }
  b.room(main);
  walk.end_object = main.openings[1].front().object;
  for (auto& r : side_rooms) b.room(r);
  // the side corridor the walker turns into, and what lies behind a glass end
  RoomSpec cross;
  cross.height = ch;
  cross.z0 = L - wc;
  cross.z1 = L;
  if (turn_side == 3) { cross.x0 = 0.5 * cw + T; cross.x1 = cross.x0 + Lc; cross.skip_wall[2] = true; }
  else { cross.x1 = -0.5 * cw - T; cross.x0 = cross.x1 - Lc; cross.skip_wall[3] = true; }
  cross.wall_material = -1;
  const int far_side = turn_side;
  if (rng.chance(0.5)) cross.openings[far_side].push_back({OpeningKind::wooden_door, 0.5 * (cross.z0 + cross.z1), std::min(wc - 0.2, 0.9), 0, 2.05});
  b.room(cross);
  std::vector<RoomSpec> rooms_to_furnish = side_rooms;
  if (walk.end_kind != "door") {
    RoomSpec lobby = neighbour_of(main, 1, rng.uniform(3.0, 6.0));
    b.room(lobby);
    rooms_to_furnish.push_back(lobby);
  }
  // obstacles along the corridor walls, and the path that avoids them
  std::vector<Point2> waypoints;
  waypoints.push_back({rng.uniform(-0.15, 0.15) * cw, start_z});
  double z = start_z + rng.uniform(1.5, 3.0);
  while (z < L - wc - 1.2) {
    if (!rng.chance(0.6)) { z += rng.uniform(1.5, 3.0); continue; }
    const double side = rng.chance(0.5) ? 1.0 : -1.0;
    const double max_depth = std::min(0.45, 0.5 * cw - 0.45);
    if (max_depth < 0.2) break;
    const double size = rng.uniform(0.25, max_depth);
    const double ox = side * (0.5 * cw - 0.5 * size - 0.03);
    const int kind = rng.integer(0, 4);
    const Placement p{ox, z, side > 0 ? 0.5 * kPi : -0.5 * kPi};
    if (kind == 0) b.clutter_on_floor(p);
    else if (kind == 1) b.column(ox, z, size, ch, rng.chance(0.4));
    else if (kind == 2 && cw > 2.2) b.chair(Placement{ox, z, side > 0 ? -0.5 * kPi : 0.5 * kPi});
    else if (kind == 3) b.storage_box(p, 0, size, size, rng.uniform(0.25, 0.5));
    else b.clutter_on_floor(p);
    // pass on the other side, at least 0.4 m from the obstacle's inner edge
    const double inner = side * (0.5 * cw - size - 0.03);
    const double pass_x = inner - side * std::max(0.45, rng.uniform(0.45, 0.7));
    waypoints.push_back({pass_x, z - 0.7});
    waypoints.push_back({pass_x, z + 0.7});
    z += rng.uniform(2.0, 3.5);
  }
  // boards and clutter on the walls of the corridor
  for (int i = rng.integer(0, 2); i > 0; --i) {
    const int s = rng.chance(0.5) ? 2 : 3;
    const double bz = rng.uniform(1.0, std::max(1.1, feature_end));
    bool clash = false;
    for (const auto& o : main.openings[s]) clash |= std::abs(o.center - bz) < 0.5 * o.width + 0.8;
    if (clash) continue;
    const double wx = s == 3 ? 0.5 * cw - 0.01 : -0.5 * cw + 0.01;
    b.board(Placement{wx, bz, s == 3 ? 0.5 * kPi : -0.5 * kPi}, rng.uniform(0.8, 1.6), rng.uniform(0.6, 1.0), rng.uniform(0.9, 1.2));
  }
  for (const RoomSpec& r : rooms_to_furnish) {
    FurnishOptions fo;
    fo.amount = 0.8;
    furnish_room(b, r, fo);
  }
  light_room(b, main, b.scene());
  light_room(b, cross, b.scene());
  for (const RoomSpec& r : rooms_to_furnish) light_room(b, r, b.scene());
  const double amb = rng.uniform(0.15, 0.3);
  b.scene().ambient = Vec3{amb, amb, amb * rng.uniform(0.95, 1.08)};
  if (windows) b.outdoors(Vec3{0, 0, 0.5 * L}, 0.5 * L + Lc + 8);
  walk.scene = b.finish();

  // the path: down the corridor, stop in front of its end, turn into the side corridor
  waypoints.push_back({rng.uniform(-0.1, 0.1) * cw, L - stop - 0.4});
  waypoints.push_back({0.0, L - stop});
  waypoints.push_back({turn_sign * (0.5 * cw + 0.3), L - stop});
  waypoints.push_back({turn_sign * (0.5 * cw + T + Lc - 0.8), L - stop});
  const std::vector<Point2> path = chaikin(waypoints, 3);
  std::vector<double> cum(path.size(), 0.0);
  for (size_t i = 1; i < path.size(); ++i) cum[i] = cum[i - 1] + std::hypot(path[i].x - path[i - 1].x, path[i].z - path[i - 1].z);

  const double eye = rng.uniform(1.4, 1.8), pitch0 = rng.uniform(-0.3, -0.08), hfov = rng.uniform(55, 65) * kPi / 180;
  const double step_hz = speed / 0.7, sway_phase = rng.uniform(0, 2 * kPi);
  Vec3 last_dir{0, 0, 1};
  for (int i = 0; i < frames; ++i) {
    WalkFrame f;
    f.index = i;
    f.seconds = i / fps;
    const double s = i * step;
    const Point2 p = along(path, cum, s);
    const Point2 a = along(path, cum, s - 0.3), c = along(path, cum, s + 0.3);
    Vec3 dir{c.x - a.x, 0, c.z - a.z};
    if (length(dir) > 1e-6) last_dir = normalize(dir);
    f.direction = last_dir;
    Camera& cam = f.camera;
    cam.width = width;
    cam.height = height;
    cam.hfov = hfov;
    const double t = f.seconds;
    const bool moving = s < cum.back();
    const double bob = moving ? 1.0 : 0.0;
    cam.position = Vec3{p.x, eye + bob * 0.02 * std::sin(2 * kPi * step_hz * t), p.z};
    cam.yaw = std::atan2(last_dir.x, last_dir.z) + 0.04 * std::sin(2 * kPi * 0.3 * t + sway_phase);
    cam.pitch = pitch0 + bob * 0.015 * std::sin(2 * kPi * step_hz * t + 0.5);
    cam.roll = bob * 0.01 * std::sin(kPi * step_hz * t);
    measure_ahead(walk.scene, &f);
    walk.frames.push_back(f);
  }
  walk.render.noise_seed = mix_seed(seed ^ (walk_index * 0x9e3779b97f4a7c15ull));
  walk.render.glass_seed = mix_seed(seed + walk_index * 31 + 11);
  walk.render.color_noise = rng.uniform(1.0, 4.0);
  walk.render.blur_sigma = rng.chance(0.5) ? rng.uniform(0.3, 0.8) : 0.0;
  walk.render.motion_blur = rng.chance(0.5) ? rng.uniform(1.0, 3.0) : 0.0;
  walk.render.exposure = rng.uniform(0.9, 1.3);
  walk.render.depth_noise_b = rng.uniform(0.0015, 0.004);
  return walk;
}

RenderedFrame render_walk_frame(const Walk& walk, int i, int threads) {
  check(i >= 0 && i < static_cast<int>(walk.frames.size()), "walk frame " + std::to_string(i) + " out of range");
  RenderOptions ro = walk.render;
  ro.threads = threads;
  ro.noise_seed = mix_seed(walk.render.noise_seed + static_cast<uint64_t>(i));
  return render(walk.scene, walk.frames[i].camera, ro);
}

void write_walk(const Walk& walk, const fs::path& dir, int threads, const std::function<void(int, int)>& progress) {
  for (const char* sub : {"rgb", "depth", "gt/t", "gt/g", "gt/depth"}) ensure_directory(dir / sub);
  const auto& trans_palette = class_set("trans10k").palette_rgb;
  const auto& general_palette = class_set("stanford2d3d").palette_rgb;
  const auto& trans_names = class_set("trans10k").class_names;
  std::ostringstream rgb_txt, depth_txt, assoc_txt, gt_txt, frames_txt;
  const std::string name = dir.filename().string();
  rgb_txt << "# color images\n# file: '" << name << "'\n# timestamp filename\n";
  depth_txt << "# depth maps (16-bit PNG, scale 1000: millimetres, 0 = no measurement)\n# file: '" << name
            << "'\n# timestamp filename\n";
  gt_txt << "# ground truth trajectory\n# file: '" << name << "'\n# timestamp tx ty tz qx qy qz qw\n";
  const int n = static_cast<int>(walk.frames.size());
  nlohmann::json frames_json = nlohmann::json::array();
  struct GlassStats {
    int first_ahead = -1, first_within_1m = -1;
    double min_distance = 1e9;
    int cls = 0;
  };
  std::map<int, GlassStats> glass;
  std::unique_ptr<CameraSensor> sensor;
  nlohmann::json camera_frames = nlohmann::json::array();
  if (walk.camera.enabled) {
    CameraSensorOptions co = walk.camera;
    co.seed = mix_seed(co.seed ^ mix_seed(walk.seed * 0x9e3779b97f4a7c15ull + walk.index + 1));
    sensor = std::make_unique<CameraSensor>(co);
  }
  for (int i = 0; i < n; ++i) {
    const WalkFrame& f = walk.frames[i];
    RenderedFrame r = render_walk_frame(walk, i, threads);
    if (sensor) {  // the walker's speed and turning since the last frame blur this one
      const WalkFrame& p = walk.frames[i > 0 ? i - 1 : 0];
      const double dt = i > 0 ? f.seconds - p.seconds : 1.0 / walk.fps;
      const double moved = std::hypot(f.camera.position.x - p.camera.position.x, f.camera.position.z - p.camera.position.z);
      const double turned = std::remainder(f.camera.yaw - p.camera.yaw, 2 * kPi);
      CameraFrameInfo ci;
      r.bgr = sensor->capture(r.bgr, dt > 0 ? moved / dt : 0, dt > 0 ? turned / dt : 0, f.camera.fx(), dt, &ci);
      camera_frames.push_back({{"gain", ci.gain}, {"exposure_s", ci.exposure_s}, {"analog_gain", ci.analog_gain},
                               {"blur_px", ci.blur_px}, {"noise_std", ci.noise_std}});
    }
    const std::string ts = walk_timestamp(f.seconds);
    char idx[16];
    std::snprintf(idx, sizeof(idx), "%06d", i);
    write_image(dir / "rgb" / (ts + ".png"), r.bgr);
    write_image(dir / "depth" / (ts + ".png"), r.sensor_depth);
    write_palette_png(dir / "gt" / "t" / (std::string(idx) + ".png"), r.trans_ids, trans_palette);
    write_palette_png(dir / "gt" / "g" / (std::string(idx) + ".png"), r.general_ids, general_palette);
    write_image(dir / "gt" / "depth" / (std::string(idx) + ".png"), depth_to_millimetres(r.depth));
    rgb_txt << ts << " rgb/" << ts << ".png\n";
    depth_txt << ts << " depth/" << ts << ".png\n";
    assoc_txt << ts << " rgb/" << ts << ".png " << ts << " depth/" << ts << ".png\n";
    double q[4];
    camera_quaternion(f.camera, q);
    char pose[256];
    std::snprintf(pose, sizeof(pose), "%s %.4f %.4f %.4f %.6f %.6f %.6f %.6f\n", ts.c_str(), f.camera.position.x,
                  f.camera.position.y, f.camera.position.z, q[0], q[1], q[2], q[3]);
    gt_txt << pose;
    frames_txt << idx << " " << ts << "\n";
    nlohmann::json fj = {{"index", i},
                         {"seconds", f.seconds},
                         {"position", {f.camera.position.x, f.camera.position.y, f.camera.position.z}},
                         {"yaw", f.camera.yaw},
                         {"pitch", f.camera.pitch},
                         {"roll", f.camera.roll},
                         {"direction", {f.direction.x, f.direction.y, f.direction.z}},
                         {"glass_distance", f.glass_distance >= 0 ? nlohmann::json(f.glass_distance) : nlohmann::json()},
                         {"glass_object", f.glass_object},
                         {"glass_class", f.glass_class},
                         {"glass_class_name", trans_names[f.glass_class]},
                         {"obstacle_distance", f.obstacle_distance >= 0 ? nlohmann::json(f.obstacle_distance) : nlohmann::json()}};
    frames_json.push_back(fj);
    if (f.glass_object >= 0) {
      GlassStats& g = glass[f.glass_object];
      g.cls = f.glass_class;
      if (g.first_ahead < 0) g.first_ahead = i;
      if (g.first_within_1m < 0 && f.glass_distance < 1.0) g.first_within_1m = i;
      g.min_distance = std::min(g.min_distance, f.glass_distance);
    }
    if (progress) progress(i + 1, n);
  }
  nlohmann::json glass_json = nlohmann::json::array();
  for (const auto& [object, g] : glass) {
    const SceneObject& o = walk.scene.objects[object];
    glass_json.push_back({{"object", object},
                          {"class", g.cls},
                          {"class_name", trans_names[g.cls]},
                          {"kind", o.kind},
                          {"center", {o.center.x, o.center.y, o.center.z}},
                          {"first_frame_ahead", g.first_ahead},
                          {"first_frame_within_1m", g.first_within_1m >= 0 ? nlohmann::json(g.first_within_1m) : nlohmann::json()},
                          {"min_distance", g.min_distance}});
  }
  const Camera& c0 = walk.frames.front().camera;
  nlohmann::json info = {
      {"generator", "t4t sim walk"},
      {"seed", walk.seed},
      {"walk", walk.index},
      {"fps", walk.fps},
      {"frames", n},
      {"size", {c0.height, c0.width}},
      {"intrinsics", {{"fx", c0.fx()}, {"fy", c0.fy()}, {"cx", c0.cx()}, {"cy", c0.cy()}}},
      {"depth_scale", 1000},
      {"depth_note", "depth/*.png and gt/depth/*.png are 16-bit millimetres (scale 1000, not TUM's 5000); 0 = none"},
      {"sensor", {{"min_range_m", walk.render.min_range}, {"max_range_m", walk.render.max_range}}},
      {"end", {{"kind", walk.end_kind}, {"object", walk.end_object}}},
      {"glass_distance_note", "metres from the walker to the first transparent object hit by body rays (heights 0.3-1.7 m, "
                              "+-0.25 m sideways) along the walking direction, within 10 m; null = none"},
      {"glass_obstacles", glass_json},
      {"frame_list", frames_json}};
  if (sensor) {
    const CameraSensorOptions& co = sensor->options();
    info["camera"] = {{"model", "small-sensor webcam (t4t/sim/camera.h)"}, {"target_mean", co.target_mean},
                      {"ae_time_s", co.ae_time_s}, {"max_gain", co.max_gain}, {"max_exposure_s", co.max_exposure_s},
                      {"shot", co.shot}, {"read", co.read}, {"jpeg_quality", co.jpeg_quality}, {"frames", camera_frames}};
  }
  write_file_atomically(dir / "rgb.txt", rgb_txt.str());
  write_file_atomically(dir / "depth.txt", depth_txt.str());
  write_file_atomically(dir / "associations.txt", assoc_txt.str());
  write_file_atomically(dir / "groundtruth.txt", gt_txt.str());
  write_file_atomically(dir / "gt" / "frames.txt", frames_txt.str());
  write_file_atomically(dir / "walk.json", info.dump(1) + "\n");
  // gt/messages.jsonl: what the decision engine says on this ground truth (default settings)
  write_ground_truth_messages(dir);
}

void write_walks(const WalkOptions& o) {
  check(!o.out.empty(), "--out: an output folder is needed");
  check(o.walks >= 1 && o.walks <= 100000, "--walks must be in 1..100000, got " + std::to_string(o.walks));
  check(o.frames >= 1 && o.frames <= 100000, "--frames must be in 1..100000, got " + std::to_string(o.frames));
  check(o.height >= 8 && o.width >= 8 && o.height <= 4096 && o.width <= 4096,
        "--size: " + std::to_string(o.height) + "x" + std::to_string(o.width) + " is outside 8..4096");
  ensure_directory(o.out);
  const int total = o.walks * o.frames;
  for (int w = 0; w < o.walks; ++w) {
    const uint64_t index = o.first_walk + static_cast<uint64_t>(w);
    Walk walk = generate_walk(o.seed, index, o.frames, o.fps, o.height, o.width);
    walk.camera = o.camera;
    char name[32];
    std::snprintf(name, sizeof(name), "walk_%03llu", static_cast<unsigned long long>(index));
    write_walk(walk, o.out / name, o.threads, [&](int done, int) {
      if (o.progress) o.progress(w * o.frames + done, total);
    });
  }
  const std::string readme =
      "# Generated walks (t4t sim walk)\n\n"
      "Each `walk_NNN/` is a TUM RGB-D sequence with its ground truth:\n\n"
      "- `rgb.txt`, `depth.txt`, `associations.txt`: TUM lists (`TIMESTAMP rgb/TIMESTAMP.png`).\n"
      "- `rgb/TIMESTAMP.png`: colour; `depth/TIMESTAMP.png`: 16-bit sensor depth, **scale 1000 (millimetres)**, "
      "not TUM's 5000; 0 = no measurement (glass, closer than 0.5 m, occlusion shadows).\n"
      "- `groundtruth.txt`: TUM trajectory (camera x right, y down, z forward; world y up).\n"
      "- `gt/t/NNNNNN.png`: transparency ids (Trans10K-v2), `gt/g/NNNNNN.png`: general ids (Stanford2D3D), "
      "`gt/depth/NNNNNN.png`: exact depth in millimetres, `gt/frames.txt`: `NNNNNN SECONDS`.\n"
      "- `walk.json`: intrinsics, per-frame pose, and the ground-truth distance to the nearest glass obstacle "
      "along the walking direction (`glass_distance`), with per-obstacle `first_frame_within_1m`.\n\n"
      "General label of glass: glass door -> door, window -> window, glass wall -> wall, shelf -> bookcase, "
      "other transparent things -> clutter.\n";
  write_file_atomically(o.out / "README.md", readme);
}

}  // namespace t4t::sim
