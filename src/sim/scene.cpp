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
  const double c = p.cos_yaw, s = p.sin_yaw;
  const double ox = ray.origin.x - p.center.x, oy = ray.origin.y - p.center.y, oz = ray.origin.z - p.center.z;
  const double lox = c * ox + s * oz, loz = -s * ox + c * oz;
  const double ldx = c * ray.direction.x + s * ray.direction.z, ldy = ray.direction.y,
               ldz = -s * ray.direction.x + c * ray.direction.z;
  const double ix = safe_inverse(ldx), iy = safe_inverse(ldy), iz = safe_inverse(ldz);
  double x0 = (-p.half.x - lox) * ix, x1 = (p.half.x - lox) * ix;
  double y0 = (-p.half.y - oy) * iy, y1 = (p.half.y - oy) * iy;
  double z0 = (-p.half.z - loz) * iz, z1 = (p.half.z - loz) * iz;
  if (x0 > x1) std::swap(x0, x1);
  if (y0 > y1) std::swap(y0, y1);
  if (z0 > z1) std::swap(z0, z1);
  double t_enter = x0;
  int axis_enter = 0;
  if (y0 > t_enter) { t_enter = y0; axis_enter = 1; }
  if (z0 > t_enter) { t_enter = z0; axis_enter = 2; }
  double t_exit = x1;
  int axis_exit = 0;
  if (y1 < t_exit) { t_exit = y1; axis_exit = 1; }
  if (z1 < t_exit) { t_exit = z1; axis_exit = 2; }
  if (t_exit < t_enter) return false;
  double t;
  int axis;
  if (t_enter > t_min && t_enter < t_max) { t = t_enter; axis = axis_enter; }
  else if (t_exit > t_min && t_exit < t_max && t_enter <= t_min) { t = t_exit; axis = axis_exit; }
  else return false;
  Vec3 ln{0, 0, 0};
  const double ld = axis == 0 ? ldx : (axis == 1 ? ldy : ldz);
  const double sign = ld > 0 ? -1.0 : 1.0;  // against the ray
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
  Vec3 nlo{1e30, 1e30, 1e30}, nhi{-1e30, -1e30, -1e30};
  for (int i = first; i < first + count; ++i) {
    const int p = order_[i];
    nlo = Vec3{std::min(nlo.x, lo[p].x), std::min(nlo.y, lo[p].y), std::min(nlo.z, lo[p].z)};
    nhi = Vec3{std::max(nhi.x, hi[p].x), std::max(nhi.y, hi[p].y), std::max(nhi.z, hi[p].z)};
  }
  for (int a = 0; a < 3; ++a) {
    const double pad = 1e-4 + 1e-6 * std::max(std::abs(nlo[a]), std::abs(nhi[a]));
    node.lo[a] = static_cast<float>(nlo[a] - pad);
    node.hi[a] = static_cast<float>(nhi[a] + pad);
  }
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(node);
  auto area = [](const Vec3& a, const Vec3& b) {
    const Vec3 e = b - a;
    return e.x * e.y + e.y * e.z + e.z * e.x;
  };
  // surface-area heuristic over the three axes (primitives sorted by centroid)
  int best_axis = -1, best_split = 0;
  double best_cost = 1e300;
  if (count > 2) {
    std::vector<double> left_area(count);
    std::vector<int> sorted(order_.begin() + first, order_.begin() + first + count);
    for (int axis = 0; axis < 3; ++axis) {
      std::sort(sorted.begin(), sorted.end(), [&](int a, int b) {
        const double ca = centroid[a][axis], cb = centroid[b][axis];
        return ca < cb || (ca == cb && a < b);
      });
      Vec3 blo{1e30, 1e30, 1e30}, bhi{-1e30, -1e30, -1e30};
      for (int i = 0; i < count; ++i) {
        const int p = sorted[i];
        blo = Vec3{std::min(blo.x, lo[p].x), std::min(blo.y, lo[p].y), std::min(blo.z, lo[p].z)};
        bhi = Vec3{std::max(bhi.x, hi[p].x), std::max(bhi.y, hi[p].y), std::max(bhi.z, hi[p].z)};
        left_area[i] = area(blo, bhi);
      }
      blo = Vec3{1e30, 1e30, 1e30};
      bhi = Vec3{-1e30, -1e30, -1e30};
      for (int i = count - 1; i > 0; --i) {
        const int p = sorted[i];
        blo = Vec3{std::min(blo.x, lo[p].x), std::min(blo.y, lo[p].y), std::min(blo.z, lo[p].z)};
        bhi = Vec3{std::max(bhi.x, hi[p].x), std::max(bhi.y, hi[p].y), std::max(bhi.z, hi[p].z)};
        const double cost = left_area[i - 1] * i + area(blo, bhi) * (count - i);
        if (cost < best_cost) { best_cost = cost; best_axis = axis; best_split = i; }
      }
    }
  }
  const double leaf_cost = area(nlo, nhi) * count;
  if (count <= 2 || best_axis < 0 || (count <= 4 && best_cost + area(nlo, nhi) * 0.5 >= leaf_cost)) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  std::sort(order_.begin() + first, order_.begin() + first + count, [&](int a, int b) {
    const double ca = centroid[a][best_axis], cb = centroid[b][best_axis];
    return ca < cb || (ca == cb && a < b);
  });
  const int mid = first + best_split;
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
    primitives[i].cos_yaw = std::cos(primitives[i].yaw);
    primitives[i].sin_yaw = std::sin(primitives[i].yaw);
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

struct FloatRay {
  float o[3], inv[3];
};

static inline bool ray_box(const float* lo, const float* hi, const FloatRay& r, float t_min, float t_max,
                           float* t_near) {
  float ta = (lo[0] - r.o[0]) * r.inv[0], tb = (hi[0] - r.o[0]) * r.inv[0];
  float t0 = std::max(t_min, std::min(ta, tb)), t1 = std::min(t_max, std::max(ta, tb));
  ta = (lo[1] - r.o[1]) * r.inv[1];
  tb = (hi[1] - r.o[1]) * r.inv[1];
  t0 = std::max(t0, std::min(ta, tb));
  t1 = std::min(t1, std::max(ta, tb));
  ta = (lo[2] - r.o[2]) * r.inv[2];
  tb = (hi[2] - r.o[2]) * r.inv[2];
  t0 = std::max(t0, std::min(ta, tb));
  t1 = std::min(t1, std::max(ta, tb));
  *t_near = t0;
  return t0 <= t1;
}

bool Scene::intersect(const Ray& ray, double t_min, double t_max, Hit* hit, int skip_primitive,
                      bool opaque_only) const {
  if (nodes_.empty() || primitives.empty()) return false;
  FloatRay fr;
  for (int a = 0; a < 3; ++a) {
    fr.o[a] = static_cast<float>(ray.origin[a]);
    double inv = safe_inverse(ray.direction[a]);
    inv = std::clamp(inv, -1e30, 1e30);
    fr.inv[a] = static_cast<float>(inv);
  }
  // node tests in float, widened a little so that they never cut off a double-precision hit
  const float slack = 1e-3f;
  struct Entry {
    int node;
    float t_near;
  };
  Entry stack[64];
  int top = 0;
  float tn0;
  if (!ray_box(nodes_[0].lo, nodes_[0].hi, fr, static_cast<float>(t_min) - slack, static_cast<float>(std::min(t_max, 1e30)) + slack, &tn0)) return false;
  stack[top++] = {0, tn0};
  bool found = false;
  double best = t_max;
  while (top > 0) {
    const Entry e = stack[--top];
    if (e.t_near > best + slack) continue;  // a nearer hit was found after this node was queued
    const Node& node = nodes_[e.node];
    if (node.left < 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const int pi = order_[i];
        if (pi == skip_primitive) continue;
        const Primitive& p = primitives[pi];
        if (opaque_only && materials[p.material].glass) continue;
        double t;
        Vec3 n;
        if (intersect_primitive(p, ray, t_min, best + 1e-12, &t, &n)) {
          // ties (coincident faces) go to the lower primitive index: deterministic labels
          if (t < best || (found && t == best && pi < hit->primitive) || !found) {
            best = t;
            hit->t = t;
            hit->primitive = pi;
            hit->normal = n;
            found = true;
          }
        }
      }
    } else if (top < 62) {
      // push the farther child first so the nearer one is visited first
      float tl = 0, tr = 0;
      const float fmin = static_cast<float>(t_min) - slack, fmax = static_cast<float>(std::min(best, 1e30)) + slack;
      const bool hl = ray_box(nodes_[node.left].lo, nodes_[node.left].hi, fr, fmin, fmax, &tl);
      const bool hr = ray_box(nodes_[node.right].lo, nodes_[node.right].hi, fr, fmin, fmax, &tr);
      if (hl && hr) {
        if (tl < tr) { stack[top++] = {node.right, tr}; stack[top++] = {node.left, tl}; }
        else { stack[top++] = {node.left, tl}; stack[top++] = {node.right, tr}; }
      } else if (hl) stack[top++] = {node.left, tl};
      else if (hr) stack[top++] = {node.right, tr};
    }
  }
  return found;
}

bool Scene::inside_solid(const Vec3& p, double margin) const {
  for (const Primitive& q : primitives) {
    if (objects[q.object].general == kIgnoreLabel) continue;  // the sky and the outdoors enclose everything
    if (q.shape == Shape::box) {
      const double c = q.cos_yaw, s = q.sin_yaw;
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
