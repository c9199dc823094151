// Furnishing a room: tables with chairs and things on them, bookcases, sofas, boards, columns,
// beams, clutter, freezers, glass shelves, tanks and storage boxes, placed without overlaps and
// away from doors and glass walls.
#include "layout.h"

#include <algorithm>
#include <cmath>

namespace t4t::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;

bool is_table_thing(int t) {
  return t == trans_id::cup || t == trans_id::bowl || t == trans_id::bottle || t == trans_id::jar || t == trans_id::eyeglass;
}
}  // namespace

RoomSpec neighbour_of(const RoomSpec& r, int side, double depth) {
  RoomSpec n;
  n.height = r.height;
  n.wall_thickness = r.wall_thickness;
  const double T = r.wall_thickness;
  n.x0 = r.x0; n.x1 = r.x1; n.z0 = r.z0; n.z1 = r.z1;
  switch (side) {
    case 0: n.z1 = r.z0 - T; n.z0 = n.z1 - depth; n.skip_wall[1] = true; break;
    case 1: n.z0 = r.z1 + T; n.z1 = n.z0 + depth; n.skip_wall[0] = true; break;
    case 2: n.x1 = r.x0 - T; n.x0 = n.x1 - depth; n.skip_wall[3] = true; break;
    default: n.x0 = r.x1 + T; n.x1 = n.x0 + depth; n.skip_wall[2] = true; break;
  }
  return n;
}

void light_room(SceneBuilder& b, const RoomSpec& r, Scene& scene) {
  Rng& rng = b.rng();
  const double W = r.x1 - r.x0, D = r.z1 - r.z0;
  const int nx = std::max(1, static_cast<int>(std::round(W / rng.uniform(2.5, 3.5))));
  const int nz = std::max(1, static_cast<int>(std::round(D / rng.uniform(2.5, 3.5))));
  const double warm = rng.uniform(0, 1), intensity = rng.uniform(0.55, 1.0);
  const Vec3 color = lerp(Vec3{1.0, 0.88, 0.72}, Vec3{0.9, 0.96, 1.05}, warm) * intensity;
  const double range = rng.uniform(2.5, 4.5);
  for (int i = 0; i < nx; ++i)
    for (int k = 0; k < nz; ++k)
      b.ceiling_light(r.x0 + (i + 0.5) * W / nx, r.z0 + (k + 0.5) * D / nz, r.height, color, range);
  (void)scene;
}

void reserve_openings(SceneBuilder& b, const RoomSpec& r) {
  for (int side = 0; side < 4; ++side)
    for (const auto& o : r.openings[side]) {
      if (o.kind == OpeningKind::window) continue;
      const double depth = o.kind == OpeningKind::glass_wall ? 0.7 : 1.0;
      const double a = o.center - 0.5 * o.width, c = o.center + 0.5 * o.width;
      Footprint f{};
      switch (side) {
        case 0: f = {a, r.z0, c, r.z0 + depth}; break;
        case 1: f = {a, r.z1 - depth, c, r.z1}; break;
        case 2: f = {r.x0, a, r.x0 + depth, c}; break;
        default: f = {r.x1 - depth, a, r.x1, c}; break;
      }
      b.footprints().push_back(f);
    }
}

Targets collect_targets(const Scene& scene, const RoomSpec& r, double margin) {
  Targets t;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const Vec3& c = scene.objects[i].center;
    if (c.x < r.x0 - margin || c.x > r.x1 + margin || c.z < r.z0 - margin || c.z > r.z1 + margin) continue;
    t.add(scene, static_cast<int>(i));
  }
  return t;
}

void furnish_room(SceneBuilder& b, const RoomSpec& r, const FurnishOptions& opt) {
  Rng& rng = b.rng();
  const double W = r.x1 - r.x0, D = r.z1 - r.z0, H = r.height, area = W * D;
  const double cx = 0.5 * (r.x0 + r.x1);
  auto inside = [&](const Footprint& f) {
    return f.x0 >= r.x0 + 0.005 && f.x1 <= r.x1 - 0.005 && f.z0 >= r.z0 + 0.005 && f.z1 <= r.z1 - 0.005;
  };
  auto lane_ok = [&](const Footprint& f) {
    return !opt.keep_center_free || f.x1 < cx - opt.lane_half_width || f.x0 > cx + opt.lane_half_width;
  };
  auto free = [&](const Footprint& f, double margin) { return inside(f) && lane_ok(f) && b.floor_free(f, margin); };

  // A spot against a wall (not a wall another room builds, not in front of an opening); local +z
  // points into the room.
  auto wall_slot = [&](double width, double depth, Placement* out) {
    for (int attempt = 0; attempt < 30; ++attempt) {
      const int s = rng.integer(0, 3);
      if (r.skip_wall[s]) continue;
      const bool along_x = s < 2;
      const double lo = along_x ? r.x0 : r.z0, hi = along_x ? r.x1 : r.z1;
      if (hi - lo < width + 0.2) continue;
      const double c = rng.uniform(lo + 0.5 * width + 0.05, hi - 0.5 * width - 0.05);
      bool clash = false;
      for (const auto& o : r.openings[s])
        if (c + 0.5 * width + 0.1 > o.center - 0.5 * o.width && c - 0.5 * width - 0.1 < o.center + 0.5 * o.width) clash = true;
      if (clash) continue;
      Placement p;
      switch (s) {
        case 0: p = {c, r.z0 + 0.5 * depth + 0.01, 0}; break;
        case 1: p = {c, r.z1 - 0.5 * depth - 0.01, kPi}; break;
        case 2: p = {r.x0 + 0.5 * depth + 0.01, c, -0.5 * kPi}; break;
        default: p = {r.x1 - 0.5 * depth - 0.01, c, 0.5 * kPi}; break;
      }
      if (!free(footprint_of(p, width, depth), 0.05)) continue;
      *out = p;
      return true;
    }
    return false;
  };
  auto floor_slot = [&](double width, double depth, Placement* out, double wall_margin) {
    for (int attempt = 0; attempt < 30; ++attempt) {
      if (W < width + 2 * wall_margin || D < depth + 2 * wall_margin) return false;
      Placement p{rng.uniform(r.x0 + wall_margin + 0.5 * width, r.x1 - wall_margin - 0.5 * width),
                  rng.uniform(r.z0 + wall_margin + 0.5 * depth, r.z1 - wall_margin - 0.5 * depth),
                  rng.chance(0.7) ? rng.integer(0, 3) * 0.5 * kPi + rng.uniform(-0.1, 0.1) : rng.uniform(0, 2 * kPi)};
      if (!free(footprint_of(p, width, depth), 0.1)) continue;
      *out = p;
      return true;
    }
    return false;
  };
  // Things on a surface, spread out; the first `forced` of them of class `forced_class`.
  auto dress_surface = [&](const Surface& s, int count, int forced_class, double p_transparent) {
    std::vector<std::pair<double, double>> used;
    for (int i = 0; i < count; ++i) {
      for (int attempt = 0; attempt < 8; ++attempt) {
        const double mx = std::max(0.0, s.half_width - 0.08), mz = std::max(0.0, s.half_depth - 0.08);
        const double lx = rng.uniform(-mx, mx), lz = rng.uniform(-mz, mz);
        bool near = false;
        for (auto& u : used) near |= std::hypot(u.first - lx, u.second - lz) < 0.16;
        if (near) continue;
        used.emplace_back(lx, lz);
        if (i == 0 && forced_class > 0) b.transparent_on_surface(s, lx, lz, forced_class);
        else if (rng.chance(p_transparent)) b.transparent_on_surface(s, lx, lz, rng.chance(0.08) ? trans_id::storage_box : -1);
        else b.clutter_on_surface(s, lx, lz);
        break;
      }
    }
  };

  const int ft = opt.focus_trans, fg = opt.focus_general;
  const double amount = opt.amount;

  // specials first: they are big and need wall space
  if (ft == trans_id::freezer || rng.chance(0.08 * amount)) {
    Placement p;
    const double w = rng.uniform(0.6, 1.4), d = rng.uniform(0.6, 0.75);
    if (wall_slot(w, d, &p)) b.freezer(p, w, rng.uniform(1.7, std::min(2.05, H - 0.2)), d);
  }
  if (ft == trans_id::shelf || rng.chance(0.1 * amount)) {
    Placement p;
    const double w = rng.uniform(0.6, 1.2), d = rng.uniform(0.3, 0.45);
    if (rng.chance(0.7) ? wall_slot(w, d, &p) : floor_slot(w, d, &p, 0.6)) b.glass_shelf(p, w, rng.uniform(1.0, 1.9), d);
  }
  // tables with chairs and things
  int tables = static_cast<int>(std::round(rng.uniform(0.2, 1.3) * area / 12.0 * amount));
  tables = std::min(tables, 3);
  const bool need_table = is_table_thing(ft) || fg == general_id::table || fg == general_id::chair ||
                          (ft == trans_id::jar);
  if (need_table) tables = std::max(tables, 1);
  for (int t = 0; t < tables; ++t) {
    const bool coffee = rng.chance(0.15);
    const double w = coffee ? rng.uniform(0.6, 1.1) : rng.uniform(0.8, 1.8), d = coffee ? rng.uniform(0.4, 0.7) : rng.uniform(0.6, 1.0);
    const double h = coffee ? rng.uniform(0.4, 0.5) : rng.uniform(0.7, 0.78);
    Placement p;
    const bool at_wall = rng.chance(0.4);
    if (!(at_wall ? wall_slot(w, d, &p) : floor_slot(w, d, &p, 0.7))) {
      if (!floor_slot(w, d, &p, 0.2)) continue;
    }
    const Surface top = b.table(p, w, d, h);
    if (t == 0 && ft == trans_id::jar && rng.chance(0.4)) {
      const double tw = std::min(w - 0.1, rng.uniform(0.4, 0.9)), td = std::min(d - 0.1, rng.uniform(0.25, 0.45));
      b.tank(top.frame, h, tw, td, rng.uniform(0.25, 0.5));
    } else {
      const int forced = t == 0 && (is_table_thing(ft) || ft == trans_id::storage_box) ? ft : -1;
      dress_surface(top, rng.integer(forced > 0 ? 1 : 0, 5), forced, 0.55);
    }
    if (!coffee) {
      const int chairs = rng.integer(fg == general_id::chair ? 1 : 0, 4);
      for (int c = 0; c < chairs; ++c) {
        const int side = rng.integer(0, 3);
        Placement cp;
        const double off_z = 0.5 * d + 0.32, off_x = 0.5 * w + 0.32;
        Vec3 at;
        double yaw;
        switch (side) {
          case 0: at = p.at(rng.uniform(-0.3, 0.3) * w, 0, off_z); yaw = p.yaw + kPi; break;
          case 1: at = p.at(rng.uniform(-0.3, 0.3) * w, 0, -off_z); yaw = p.yaw; break;
          case 2: at = p.at(off_x, 0, 0); yaw = p.yaw - 0.5 * kPi; break;
          default: at = p.at(-off_x, 0, 0); yaw = p.yaw + 0.5 * kPi; break;
        }
        cp = Placement{at.x, at.z, yaw + rng.uniform(-0.4, 0.4)};
        const Footprint fp = footprint_of(cp, 0.5, 0.5);
        if (inside(fp) && lane_ok(fp) && b.floor_free(fp, 0.0)) b.chair(cp);
      }
    }
  }
  // loose chairs
  for (int c = rng.integer(0, 1); c > 0; --c) {
    Placement p;
    if (floor_slot(0.55, 0.55, &p, 0.3)) b.chair(p);
  }
  // bookcases
  int bookcases = rng.chance(0.45 * amount) ? rng.integer(1, 2) : 0;
  if (fg == general_id::bookcase) bookcases = std::max(bookcases, 1);
  for (int i = 0; i < bookcases; ++i) {
    Placement p;
    const double w = rng.uniform(0.6, 1.3), d = rng.uniform(0.28, 0.4);
    if (!wall_slot(w, d, &p)) continue;
    const auto shelves = b.bookcase(p, w, rng.uniform(1.2, std::min(2.3, H - 0.2)), d);
    for (const Surface& s : shelves)
      if (rng.chance(0.6)) {
        const int cls = rng.chance(0.3) ? trans_id::storage_box : rng.chance(0.5) ? trans_id::jar : -1;
        b.transparent_on_surface(s, 0, 0, cls);
      }
  }
  // sofa
  if (fg == general_id::sofa || rng.chance(0.3 * amount)) {
    Placement p;
    const double w = rng.uniform(1.2, 2.2);
    if (wall_slot(w, 0.9, &p)) {
      b.sofa(p, w);
      if (rng.chance(0.5)) {
        const Vec3 c = p.at(0, 0, 0.45 + 0.5 + 0.3);
        Placement tp{c.x, c.z, p.yaw};
        const Footprint fp = footprint_of(tp, 0.9, 0.5);
        if (inside(fp) && lane_ok(fp) && b.floor_free(fp, 0.05)) {
          const Surface s = b.table(tp, 0.9, 0.5, 0.42);
          dress_surface(s, rng.integer(0, 3), -1, 0.5);
        }
      }
    }
  }
  // boards on walls
  int boards = rng.chance(0.4 * amount) ? rng.integer(1, 2) : 0;
  if (fg == general_id::board) boards = std::max(boards, 1);
  for (int i = 0; i < boards; ++i) {
    Placement p;
    const double w = rng.uniform(0.8, 2.4);
    if (wall_slot(w, 0.0, &p)) {
      const double h = rng.uniform(0.6, 1.2), bottom = rng.uniform(0.8, std::max(0.85, H - h - 0.3));
      b.board(p, w, h, bottom);
    }
  }
  // columns
  int columns = rng.chance(0.3 * amount) ? rng.integer(1, 2) : 0;
  if (fg == general_id::column) columns = std::max(columns, 1);
  for (int i = 0; i < columns; ++i) {
    const double size = rng.uniform(0.3, 0.6);
    Placement p;
    const bool ok = rng.chance(0.5) ? wall_slot(size, size, &p) : floor_slot(size, size, &p, 0.8);
    if (ok) b.column(p.x, p.z, size, H, rng.chance(0.35));
  }
  // beams
  int beams = rng.chance(0.3 * amount) ? rng.integer(1, 2) : 0;
  if (fg == general_id::beam) beams = std::max(beams, 1);
  for (int i = 0; i < beams; ++i) {
    const double drop = rng.uniform(0.2, 0.5), width = rng.uniform(0.2, 0.45);
    if (rng.chance(0.5)) {
      const double z = rng.uniform(r.z0 + 0.5, r.z1 - 0.5);
      b.beam(r.x0, z, r.x1, z, H, drop, width);
    } else {
      const double x = rng.uniform(r.x0 + 0.5, r.x1 - 0.5);
      b.beam(x, r.z0, x, r.z1, H, drop, width);
    }
  }
  // storage boxes on the floor
  int boxes = rng.chance(0.2 * amount) ? 1 : 0;
  if (ft == trans_id::storage_box) boxes = std::max(boxes, rng.integer(1, 2));
  for (int i = 0; i < boxes; ++i) {
    Placement p;
    const double w = rng.uniform(0.35, 0.7), d = rng.uniform(0.3, 0.5);
    if (wall_slot(w, d, &p) || floor_slot(w, d, &p, 0.4)) {
      double y = 0;
      for (int k = rng.integer(1, 2); k > 0; --k) {
        const double h = rng.uniform(0.2, 0.4);
        b.storage_box(p, y, w, d, h);
        y += h + 0.024;
      }
    }
  }
  // clutter
  for (int c = static_cast<int>(std::round(rng.uniform(0, 4) * amount)); c > 0; --c) {
    Placement p;
    const double s = rng.uniform(0.3, 0.6);
    if (rng.chance(0.7) ? wall_slot(s, s, &p) : floor_slot(s, s, &p, 0.5)) b.clutter_on_floor(p);
  }
}

}  // namespace t4t::sim
