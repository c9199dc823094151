#pragma once
// Small geometry for the synthetic indoor world: vectors, rays and the pinhole camera of a
// head-mounted RGB-D sensor.
//
// World frame: metres, y up, the floor at y = 0; x and z span the floor plan. A camera with yaw 0
// looks along +z; positive yaw turns it towards +x; negative pitch looks down.
#include <cmath>

namespace t4t::sim {

struct Vec3 {
  double x = 0, y = 0, z = 0;
  Vec3() = default;
  Vec3(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}
  Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  Vec3 operator-() const { return {-x, -y, -z}; }
  Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
  Vec3 operator/(double s) const { return {x / s, y / s, z / s}; }
  Vec3& operator+=(const Vec3& o) { x += o.x; y += o.y; z += o.z; return *this; }
  Vec3& operator*=(double s) { x *= s; y *= s; z *= s; return *this; }
  double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
};
inline Vec3 operator*(double s, const Vec3& v) { return v * s; }
inline double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline Vec3 mul(const Vec3& a, const Vec3& b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
inline double length(const Vec3& v) { return std::sqrt(dot(v, v)); }
inline Vec3 normalize(const Vec3& v) {
  const double l = length(v);
  return l > 0 ? v / l : v;
}
inline Vec3 lerp(const Vec3& a, const Vec3& b, double t) { return a * (1 - t) + b * t; }

// A ray origin + t * direction. The direction need not be unit length: primary camera rays use
// (x, y, 1) in camera coordinates, so that t of a hit is its depth along the optical axis (what an
// RGB-D sensor measures).
struct Ray {
  Vec3 origin, direction;
};

// A pinhole camera. Intrinsics follow from the horizontal field of view and the image size (square
// pixels, principal point at the centre).
struct Camera {
  Vec3 position{0, 1.6, 0};
  double yaw = 0;      // radians, around +y; 0 = looking along +z, positive towards +x
  double pitch = 0;    // radians; negative looks down
  double roll = 0;     // radians, around the optical axis
  double hfov = 1.05;  // horizontal field of view, radians (60 degrees)
  int width = 320, height = 240;

  double fx() const { return 0.5 * width / std::tan(0.5 * hfov); }
  double fy() const { return fx(); }
  double cx() const { return 0.5 * width; }
  double cy() const { return 0.5 * height; }

  // Unit axes of the camera in the world: right, up and forward (optical axis).
  Vec3 right() const { return rotate({1, 0, 0}); }
  Vec3 up() const { return rotate({0, 1, 0}); }
  Vec3 forward() const { return rotate({0, 0, 1}); }

  // Camera-to-world rotation of a vector (x right, y up, z forward): roll, then pitch, then yaw.
  Vec3 rotate(const Vec3& c) const {
    const double cr = std::cos(roll), sr = std::sin(roll);
    Vec3 v{cr * c.x - sr * c.y, sr * c.x + cr * c.y, c.z};
    const double cp = std::cos(pitch), sp = std::sin(pitch);
    v = Vec3{v.x, cp * v.y + sp * v.z, -sp * v.y + cp * v.z};
    const double cyw = std::cos(yaw), syw = std::sin(yaw);
    return {cyw * v.x + syw * v.z, v.y, -syw * v.x + cyw * v.z};
  }
  // World-to-camera rotation (the inverse of rotate).
  Vec3 unrotate(const Vec3& w) const {
    const double cyw = std::cos(yaw), syw = std::sin(yaw);
    Vec3 v{cyw * w.x - syw * w.z, w.y, syw * w.x + cyw * w.z};
    const double cp = std::cos(pitch), sp = std::sin(pitch);
    v = Vec3{v.x, cp * v.y - sp * v.z, sp * v.y + cp * v.z};
    const double cr = std::cos(roll), sr = std::sin(roll);
    return {cr * v.x + sr * v.y, -sr * v.x + cr * v.y, v.z};
  }

  // The ray through pixel (u, v) (pixel centres at +0.5); t along it is depth along the optical axis.
  Ray pixel_ray(double u, double v) const {
    const Vec3 c{(u - cx()) / fx(), -(v - cy()) / fy(), 1.0};
    return {position, rotate(c)};
  }
  // Projects a world point; returns false when it is behind the camera. (u, v) in pixels, depth in m.
  bool project(const Vec3& p, double* u, double* v, double* depth) const {
    const Vec3 c = unrotate(p - position);
    if (c.z <= 1e-9) return false;
    *u = cx() + fx() * c.x / c.z;
    *v = cy() - fy() * c.y / c.z;
    *depth = c.z;
    return true;
  }
};

}  // namespace t4t::sim
