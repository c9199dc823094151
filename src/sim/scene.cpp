// Ray casting against yaw-rotated boxes and vertical frusta, accelerated by a bounding-volume
// hierarchy (median split on the longest axis).
#include "t4t/sim/scene.h"

#include <algorithm>
#include <limits>

namespace t4t::sim {

uint8_t general_id_of_transparent(int trans) {
  switch (trans) {
    case trans_id::glass_door: return general_id::door;
    case trans_id::window: return general_id::window;
    case trans_id::glass_wall: return general_id::wall;
    case trans_id::shelf: return general_id::bookcase;
    default: return general_id::clutter;
  }
}

void primitive_bounds(const Primitive& p, Vec3* lo, Vec3* hi) {
  if (p.shape == Shape::box) {
    const double c = std::abs(std::cos(p.yaw)), s = std::abs(std::sin(p.yaw));
    const Vec3 e{c * p.half.x + s * p.half.z, p.half.y, s * p.half.x + c * p.half.z};
    *lo = p.center - e;
    *hi = p.center + e;
  } else {
    const double r = std::max(p.radius0, p.radius1);
    *lo = Vec3{p.center.x - r, p.y0, p.center.z - r};
    *hi = Vec3{p.center.x + r, p.y1, p.center.z + r};
  }
}

static inline double safe_inverse(double d) {
  if (std::abs(d) < 1e-12) d = d < 0 ? -1e-12 : 1e-12;
  return 1.0 / d;
}

static bool intersect_box(const Primitive& p, const Ray& ray, double t_min, double t_max, double* t_out,
                          Vec3* normal) {
  // into the box frame: local x = (cos, 0, sin), local z = (-sin, 0, cos)
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  const Vec3 o = ray.origin - p.center;
  const Vec3 lo{c * o.x + s * o.z, o.y, -s * o.x + c * o.z};
  const Vec3 ld{c * ray.direction.x + s * ray.direction.z, ray.direction.y,
                -s * ray.direction.x + c * ray.direction.z};
  double t_enter = -std::numeric_limits<double>::infinity(), t_exit = std::numeric_limits<double>::infinity();
  int axis_enter = 0, axis_exit = 0;
  for (int a = 0; a < 3; ++a) {
    const double inv = safe_inverse(ld[a]);
    double t0 = (-p.half[a] - lo[a]) * inv, t1 = (p.half[a] - lo[a]) * inv;
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > t_enter) { t_enter = t0; axis_enter = a; }
    if (t1 < t_exit) { t_exit = t1; axis_exit = a; }
  }
  if (t_exit < t_enter) return false;
  double t;
  int axis;
  if (t_enter > t_min && t_enter < t_max) { t = t_enter; axis = axis_enter; }
  else if (t_exit > t_min && t_exit < t_max && t_enter <= t_min) { t = t_exit; axis = axis_exit; }
  else return false;
  Vec3 ln{0, 0, 0};
  const double sign = ld[axis] > 0 ? -1.0 : 1.0;  // against the ray
  if (axis == 0) ln.x = sign; else if (axis == 1) ln.y = sign; else ln.z = sign;
  *normal = Vec3{c * ln.x - s * ln.z, ln.y, s * ln.x + c * ln.z};
  *t_out = t;
  return true;
}

static bool intersect_frustum(const Primitive& p, const Ray& ray, double t_min, double t_max, double* t_out,
                              Vec3* normal) {
  const Vec3& o = ray.origin;
  const Vec3& d = ray.direction;
  const double k = (p.radius1 - p.radius0) / (p.y1 - p.y0);
  const double px = o.x - p.center.x, pz = o.z - p.center.z;
  const double q = p.radius0 + k * (o.y - p.y0), qd = k * d.y;
  double best = t_max;
  bool found = false;
  Vec3 best_n;
  // side: (px + t dx)^2 + (pz + t dz)^2 = (q + t qd)^2
  const double a = d.x * d.x + d.z * d.z - qd * qd;
  const double b = 2 * (px * d.x + pz * d.z - q * qd);
  const double cc = px * px + pz * pz - q * q;
  auto try_side = [&](double t) {
    if (!(t > t_min && t < best)) return;
    const double y = o.y + t * d.y;
    if (y < p.y0 || y > p.y1) return;
    const double r = q + t * qd;
    if (r < 0) return;
    const double hx = px + t * d.x, hz = pz + t * d.z;
    Vec3 n = normalize(Vec3{hx, -r * k, hz});
    if (dot(n, d) > 0) n = -n;
    best = t; best_n = n; found = true;
  };
  if (std::abs(a) > 1e-12) {
    const double disc = b * b - 4 * a * cc;
    if (disc >= 0) {
      const double sq = std::sqrt(disc);
      try_side((-b - sq) / (2 * a));
      try_side((-b + sq) / (2 * a));
    }
  } else if (std::abs(b) > 1e-12) {
    try_side(-cc / b);
  }
  // caps
  if (std::abs(d.y) > 1e-12) {
    for (int cap = 0; cap < 2; ++cap) {
      const double yc = cap == 0 ? p.y0 : p.y1, rc = cap == 0 ? p.radius0 : p.radius1;
      const double t = (yc - o.y) / d.y;
      if (!(t > t_min && t < best)) continue;
      const double hx = px + t * d.x, hz = pz + t * d.z;
      if (hx * hx + hz * hz > rc * rc) continue;
      best = t; best_n = Vec3{0, d.y > 0 ? -1.0 : 1.0, 0}; found = true;
    }
  }
  if (found) { *t_out = best; *normal = best_n; }
  return found;
}

bool intersect_primitive(const Primitive& p, const Ray& ray, double t_min, double t_max, double* t, Vec3* normal) {
  return p.shape == Shape::box ? intersect_box(p, ray, t_min, t_max, t, normal)
                               : intersect_frustum(p, ray, t_min, t_max, t, normal);
}

int Scene::build_node(int first, int count, std::vector<Vec3>& lo, std::vector<Vec3>& hi,
                      std::vector<Vec3>& centroid) {
  Node node;
  node.lo = Vec3{1e30, 1e30, 1e30};
  node.hi = Vec3{-1e30, -1e30, -1e30};
  Vec3 clo{1e30, 1e30, 1e30}, chi{-1e30, -1e30, -1e30};
  for (int i = first; i < first + count; ++i) {
    const int p = order_[i];
    node.lo = Vec3{std::min(node.lo.x, lo[p].x), std::min(node.lo.y, lo[p].y), std::min(node.lo.z, lo[p].z)};
    node.hi = Vec3{std::max(node.hi.x, hi[p].x), std::max(node.hi.y, hi[p].y), std::max(node.hi.z, hi[p].z)};
    clo = Vec3{std::min(clo.x, centroid[p].x), std::min(clo.y, centroid[p].y), std::min(clo.z, centroid[p].z)};
    chi = Vec3{std::max(chi.x, centroid[p].x), std::max(chi.y, centroid[p].y), std::max(chi.z, centroid[p].z)};
  }
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(node);
  if (count <= 3) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  const Vec3 ext = chi - clo;
  const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
  const int mid = first + count / 2;
  // stable ordering keeps the tree (and ties between coincident surfaces) deterministic
  std::nth_element(order_.begin() + first, order_.begin() + mid, order_.begin() + first + count,
                   [&](int a, int b) {
                     const double ca = centroid[a][axis], cb = centroid[b][axis];
                     return ca < cb || (ca == cb && a < b);
                   });
  const int left = build_node(first, mid - first, lo, hi, centroid);
  const int right = build_node(mid, first + count - mid, lo, hi, centroid);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

void Scene::build() {
  nodes_.clear();
  order_.resize(primitives.size());
  std::vector<Vec3> lo(primitives.size()), hi(primitives.size()), centroid(primitives.size());
  for (size_t i = 0; i < primitives.size(); ++i) {
    order_[i] = static_cast<int>(i);
    primitive_bounds(primitives[i], &lo[i], &hi[i]);
    centroid[i] = (lo[i] + hi[i]) * 0.5;
  }
  // object bounds
  std::vector<Vec3> olo(objects.size(), Vec3{1e30, 1e30, 1e30}), ohi(objects.size(), Vec3{-1e30, -1e30, -1e30});
  for (size_t i = 0; i < primitives.size(); ++i) {
    const int o = primitives[i].object;
    olo[o] = Vec3{std::min(olo[o].x, lo[i].x), std::min(olo[o].y, lo[i].y), std::min(olo[o].z, lo[i].z)};
    ohi[o] = Vec3{std::max(ohi[o].x, hi[i].x), std::max(ohi[o].y, hi[i].y), std::max(ohi[o].z, hi[i].z)};
  }
  for (size_t o = 0; o < objects.size(); ++o) {
    if (olo[o].x > ohi[o].x) continue;
    objects[o].center = (olo[o] + ohi[o]) * 0.5;
    objects[o].size = ohi[o] - olo[o];
  }
  if (primitives.empty()) {
    nodes_.push_back(Node{});
    return;
  }
  build_node(0, static_cast<int>(primitives.size()), lo, hi, centroid);
}

static inline bool ray_box(const Vec3& lo, const Vec3& hi, const Vec3& o, const Vec3& inv, double t_min,
                           double t_max, double* t_near) {
  double t0 = t_min, t1 = t_max;
  for (int a = 0; a < 3; ++a) {
    double ta = (lo[a] - o[a]) * inv[a], tb = (hi[a] - o[a]) * inv[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = ta > t0 ? ta : t0;
    t1 = tb < t1 ? tb : t1;
    if (t0 > t1) return false;
  }
  *t_near = t0;
  return true;
}

bool Scene::intersect(const Ray& ray, double t_min, double t_max, Hit* hit, int skip_primitive,
                      bool opaque_only) const {
  if (nodes_.empty() || primitives.empty()) return false;
  const Vec3 inv{safe_inverse(ray.direction.x), safe_inverse(ray.direction.y), safe_inverse(ray.direction.z)};
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  bool found = false;
  double best = t_max;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    double tn;
    if (!ray_box(node.lo, node.hi, ray.origin, inv, t_min, best, &tn)) continue;
    if (node.left < 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const int pi = order_[i];
        if (pi == skip_primitive) continue;
        const Primitive& p = primitives[pi];
        if (opaque_only && materials[p.material].glass) continue;
        double t;
        Vec3 n;
        if (intersect_primitive(p, ray, t_min, best, &t, &n)) {
          // ties (coincident faces) go to the lower primitive index: deterministic labels
          if (t < best || (found && t == best && pi < hit->primitive)) {
            best = t;
            hit->t = t;
            hit->primitive = pi;
            hit->normal = n;
            found = true;
          }
        }
      }
    } else if (top < 62) {
      // visit the nearer child first
      double tl = 1e30, tr = 1e30;
      const bool hl = ray_box(nodes_[node.left].lo, nodes_[node.left].hi, ray.origin, inv, t_min, best, &tl);
      const bool hr = ray_box(nodes_[node.right].lo, nodes_[node.right].hi, ray.origin, inv, t_min, best, &tr);
      if (hl && hr) {
        if (tl < tr) { stack[top++] = node.right; stack[top++] = node.left; }
        else { stack[top++] = node.left; stack[top++] = node.right; }
      } else if (hl) stack[top++] = node.left;
      else if (hr) stack[top++] = node.right;
    }
  }
  return found;
}

bool Scene::inside_solid(const Vec3& p, double margin) const {
  for (const Primitive& q : primitives) {
    if (objects[q.object].general == kIgnoreLabel) continue;  // the sky and the outdoors enclose everything
    if (q.shape == Shape::box) {
      const double c = std::cos(q.yaw), s = std::sin(q.yaw);
      const Vec3 o = p - q.center;
      const double lx = c * o.x + s * o.z, lz = -s * o.x + c * o.z;
      if (std::abs(lx) <= q.half.x + margin && std::abs(o.y) <= q.half.y + margin &&
          std::abs(lz) <= q.half.z + margin)
        return true;
    } else {
      if (p.y < q.y0 - margin || p.y > q.y1 + margin) continue;
      const double dx = p.x - q.center.x, dz = p.z - q.center.z;
      const double r = std::max(q.radius0, q.radius1) + margin;
      if (dx * dx + dz * dz <= r * r) return true;
    }
  }
  return false;
}

}  // namespace t4t::sim
