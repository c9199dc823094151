// The wide appearance of generated views: see t4t/sim/appearance.h.
#include "t4t/sim/appearance.h"

#include <algorithm>
#include <cmath>

#include "t4t/core/error.h"

namespace t4t::sim {

Appearance parse_appearance(const std::string& name) {
  if (name == "standard") return Appearance::standard;
  if (name == "wide") return Appearance::wide;
  throw Error("--appearance: '" + name + "' is not an appearance; expected standard or wide");
}

const char* appearance_name(Appearance a) { return a == Appearance::wide ? "wide" : "standard"; }

namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3 to_linear(const Vec3& srgb) { return {std::pow(srgb.x, 2.2), std::pow(srgb.y, 2.2), std::pow(srgb.z, 2.2)}; }

double luminance(const Vec3& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

// A black body's colour at `kelvin` (2200..8000), linear RGB of luminance 1: the sRGB colours of
// lamps from sodium-warm to overcast daylight, interpolated.
Vec3 colour_temperature(double kelvin) {
  struct Point {
    double k;
    Vec3 srgb;
  };
  static const Point table[] = {{2200, {1.00, 0.60, 0.28}}, {3000, {1.00, 0.71, 0.42}}, {4000, {1.00, 0.81, 0.64}},
                                {5000, {1.00, 0.89, 0.81}}, {6500, {0.98, 0.98, 1.00}}, {8000, {0.81, 0.87, 1.00}}};
  const int n = static_cast<int>(sizeof(table) / sizeof(table[0]));
  kelvin = std::clamp(kelvin, table[0].k, table[n - 1].k);
  int i = 0;
  while (i + 2 < n && kelvin > table[i + 1].k) ++i;
  const double t = (kelvin - table[i].k) / (table[i + 1].k - table[i].k);
  const Vec3 c = to_linear(lerp(table[i].srgb, table[i + 1].srgb, t));
  return c / luminance(c);
}

double log_uniform(Rng& rng, double lo, double hi) { return std::exp(rng.uniform(std::log(lo), std::log(hi))); }

void widen_material(Material& m, Rng& rng) {
  if (m.glass) {
    // clear, green (float glass edges), blue, grey (smoked), amber
    static const Vec3 tints[] = {{0.93, 0.95, 0.94}, {0.80, 0.93, 0.84}, {0.78, 0.86, 0.95}, {0.72, 0.72, 0.74},
                                 {0.95, 0.82, 0.62}};
    const Vec3 t = tints[rng.integer(0, 4)];
    m.tint = lerp(m.tint, t, rng.uniform(0.3, 1.0));
    m.reflectivity = rng.uniform(0.03, 0.2);
    return;
  }
  if (m.pattern == Pattern::sky || luminance(m.emission) > 0) return;  // the sky and light fixtures: see the lights
  if (rng.chance(0.6)) {  // a new colour over the whole range, blended with the old one
    const Vec3 c = hsv_linear(rng.uniform(), rng.uniform(0, 0.85), rng.uniform(0.08, 0.97));
    const double keep = rng.uniform(0, 0.5);
    m.albedo = lerp(c, m.albedo, keep);
    const Vec3 c2 = rng.chance(0.5) ? c * rng.uniform(0.4, 0.9) : hsv_linear(rng.uniform(), rng.uniform(0, 0.7), rng.uniform(0.08, 0.97));
    m.albedo2 = lerp(c2, m.albedo2, keep);
  }
  if (rng.chance(0.3)) {
    static const Pattern patterns[] = {Pattern::flat, Pattern::checker, Pattern::stripes, Pattern::noise, Pattern::tiles};
    m.pattern = patterns[rng.integer(0, 4)];
  }
  if (m.pattern != Pattern::flat) m.scale = std::clamp(m.scale * log_uniform(rng, 0.4, 2.5), 0.02, 2.0);
  if (rng.chance(0.3)) {
    m.specular = rng.uniform(0, 0.6);
    m.shininess = log_uniform(rng, 8, 120);
  }
  m.seed = static_cast<uint32_t>(rng.next());
}

}  // namespace

void widen_appearance(Scene& scene, RenderOptions& render, const Vec3& camera_position, Rng& rng) {
  for (Material& m : scene.materials) widen_material(m, rng);

  // lights: one colour temperature and strength for the view, now and then a coloured lamp
  const Vec3 temperature = colour_temperature(rng.uniform(2200, 8000));
  const double strength = log_uniform(rng, 0.3, 2.0);
  for (Light& l : scene.lights) {
    Vec3 c = temperature * (luminance(l.color) * strength);
    if (rng.chance(0.1)) c = mul(c, hsv_linear(rng.uniform(), rng.uniform(0.3, 0.8), 1.0) * 2.0);
    l.color = c;
    l.range *= rng.uniform(0.7, 1.5);
  }
  for (Material& m : scene.materials)
    if (!m.glass && m.pattern != Pattern::sky && luminance(m.emission) > 0)
      m.emission = temperature * (luminance(m.emission) * strength);
  const int lamps = rng.chance(0.4) ? rng.integer(1, 2) : 0;
  for (int i = 0; i < lamps; ++i) {
    const double a = rng.uniform(0, 2 * kPi), d = rng.uniform(0.8, 3.0);
    const Vec3 at{camera_position.x + d * std::cos(a), rng.uniform(0.4, 2.4), camera_position.z + d * std::sin(a)};
    scene.lights.push_back(Light{at, colour_temperature(rng.uniform(2200, 6500)) * log_uniform(rng, 0.2, 1.0),
                                 rng.uniform(1.0, 3.0)});
  }
  const double ambient = log_uniform(rng, 0.3, 2.0);
  scene.ambient = mul(scene.ambient * ambient, lerp(Vec3{1, 1, 1}, colour_temperature(rng.uniform(2500, 8000)), 0.5));

  // camera
  render.exposure = log_uniform(rng, 0.6, 1.8);
  const double g = rng.uniform(-0.25, 0.25), tint = rng.uniform(-0.08, 0.08);
  render.white_balance = Vec3{1 + g / 2, 1 + tint, 1 - g};  // warm (g > 0) or cool, a little green or magenta
  render.color_noise = log_uniform(rng, 0.5, 10.0);
  render.blur_sigma = rng.chance(0.4) ? rng.uniform(0.3, 1.8) : 0.0;
  render.motion_blur = rng.chance(0.25) ? rng.uniform(2, 9) : 0.0;
}

}  // namespace t4t::sim
