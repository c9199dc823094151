// The renderer: one primary ray per pixel (labels and exact depth from it), glass as tinted
// transmission with a refraction offset plus a Fresnel-weighted reflection and highlights, then the
// camera (exposure, blur, noise) and the stereo depth sensor (range limits, glass behaviour,
// occlusion shadows, noise growing with distance).
#include "t4t/sim/render.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <thread>

namespace t4t::sim {

namespace {

inline uint32_t hash3(int32_t x, int32_t y, uint32_t seed) {
  uint32_t h = static_cast<uint32_t>(x) * 0x8da6b343u ^ static_cast<uint32_t>(y) * 0xd8163841u ^ seed * 0xcb1ab31fu;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return h;
}
inline double hash01(int32_t x, int32_t y, uint32_t seed) { return (hash3(x, y, seed) & 0xffffff) / double(0x1000000); }

// smooth value noise in [0, 1)
double value_noise(double u, double v, uint32_t seed) {
  const double fu = std::floor(u), fv = std::floor(v);
  const int32_t iu = static_cast<int32_t>(fu), iv = static_cast<int32_t>(fv);
  double su = u - fu, sv = v - fv;
  su = su * su * (3 - 2 * su);
  sv = sv * sv * (3 - 2 * sv);
  const double a = hash01(iu, iv, seed), b = hash01(iu + 1, iv, seed), c = hash01(iu, iv + 1, seed),
               d = hash01(iu + 1, iv + 1, seed);
  return (a * (1 - su) + b * su) * (1 - sv) + (c * (1 - su) + d * su) * sv;
}
double fbm(double u, double v, uint32_t seed) {
  return 0.6 * value_noise(u, v, seed) + 0.3 * value_noise(2.03 * u, 2.03 * v, seed + 17) +
         0.1 * value_noise(4.1 * u, 4.1 * v, seed + 31);
}

Vec3 albedo_at(const Material& m, const Vec3& p, const Vec3& n) {
  // planar texture coordinates on the plane the surface mostly faces
  const double ax = std::abs(n.x), ay = std::abs(n.y), az = std::abs(n.z);
  double u, v;
  if (ay >= ax && ay >= az) { u = p.x; v = p.z; }
  else if (ax >= az) { u = p.z; v = p.y; }
  else { u = p.x; v = p.y; }
  const double s = m.scale > 1e-6 ? m.scale : 1.0;
  switch (m.pattern) {
    case Pattern::flat: return m.albedo * (0.94 + 0.12 * value_noise(u * 7, v * 7, m.seed));
    case Pattern::checker: {
      const int c = static_cast<int>(std::floor(u / s) + std::floor(v / s));
      return (c & 1) ? m.albedo2 : m.albedo;
    }
    case Pattern::stripes: return (std::fmod(std::floor(u / s), 2.0) == 0) ? m.albedo : m.albedo2;
    case Pattern::noise: return lerp(m.albedo, m.albedo2, fbm(u / s, v / s, m.seed));
    case Pattern::tiles: {
      const double fu = u / s - std::floor(u / s), fv = v / s - std::floor(v / s);
      if (fu < 0.04 || fv < 0.04) return m.albedo2;
      const double k = 0.9 + 0.2 * hash01(static_cast<int32_t>(std::floor(u / s)), static_cast<int32_t>(std::floor(v / s)), m.seed);
      return m.albedo * k;
    }
    case Pattern::wood: {
      const double w = v / s * 6 + 2.5 * fbm(u * 1.5, v * 0.4, m.seed);
      const double g = 0.5 + 0.5 * std::sin(w * 3.0);
      return lerp(m.albedo, m.albedo2, g * g);
    }
    case Pattern::sky: {
      const double h = std::clamp(p.y / 30.0, 0.0, 1.0);
      return lerp(m.albedo, m.albedo2, h);
    }
  }
  return m.albedo;
}

inline Vec3 vpow(const Vec3& v, double e) { return {std::pow(v.x, e), std::pow(v.y, e), std::pow(v.z, e)}; }

struct Tracer {
  const Scene& scene;
  const Camera& camera;
  bool shadows = true;

  Vec3 sky(const Vec3& d) const {
    const double h = std::clamp(d.y, 0.0, 1.0);
    return lerp(Vec3{0.85, 0.88, 0.95}, Vec3{0.45, 0.6, 0.9}, h) * 1.3;
  }

  Vec3 shade_opaque(const Material& m, const Vec3& p, const Vec3& n, const Vec3& view_dir, bool primary) const {
    if (m.pattern == Pattern::sky) return albedo_at(m, p, n) * 1.25;
    const Vec3 albedo = albedo_at(m, p, n);
    Vec3 light = scene.ambient * (0.8 + 0.2 * n.y);
    Vec3 spec{0, 0, 0};
    // one shadow ray, towards the light that contributes most here, on upward-facing surfaces
    // (floors, table tops, seats: where shadows of ceiling lights show)
    int strongest = -1;
    double best = 0;
    if (shadows && primary && n.y > 0.5) {
      for (size_t li = 0; li < scene.lights.size(); ++li) {
        const Light& L = scene.lights[li];
        const Vec3 to = L.position - p;
        const double d2 = dot(to, to), ndl = dot(n, to);
        if (ndl <= 0) continue;
        const double w = ndl / std::sqrt(d2) / (1.0 + d2 / (L.range * L.range)) * (L.color.x + L.color.y + L.color.z);
        if (w > best) { best = w; strongest = static_cast<int>(li); }
      }
    }
    for (size_t li = 0; li < scene.lights.size(); ++li) {
      const Light& L = scene.lights[li];
      Vec3 to = L.position - p;
      const double dist = length(to);
      if (dist < 1e-6) continue;
      to = to / dist;
      const double ndl = dot(n, to);
      if (ndl <= 0) continue;
      const double atten = 1.0 / (1.0 + (dist / L.range) * (dist / L.range));
      double visible = 1.0;
      if (static_cast<int>(li) == strongest) {
        Hit h;
        if (scene.intersect(Ray{p + n * 1e-3, to}, 1e-4, dist - 0.05, &h, -1, true)) visible = 0.3;
      }
      light += L.color * (ndl * atten * visible);
      if (m.specular > 0) {
        const Vec3 hv = normalize(to - view_dir);
        const double c = std::max(0.0, dot(n, hv));
        if (c > 0.5) spec += L.color * (m.specular * std::pow(c, m.shininess) * atten * visible);
      }
    }
    return mul(albedo, light) + spec + m.emission;
  }

  // Colour seen along `ray`; `level` counts glass layers. When `behind` is given, it receives the
  // first opaque point along the (transmitted) ray chain.
  Vec3 trace(const Ray& ray, int level, int skip, bool opaque_only, Vec3* behind, bool* has_behind) const {
    Hit hit;
    if (!scene.intersect(ray, 1e-5, 1e4, &hit, skip, opaque_only)) return sky(normalize(ray.direction));
    return shade_hit(ray, hit, level, behind, has_behind);
  }

  Vec3 shade_hit(const Ray& ray, const Hit& hit, int level, Vec3* behind, bool* has_behind) const {
    const Material& m = scene.material_of(hit.primitive);
    const Vec3 p = ray.origin + ray.direction * hit.t;
    const Vec3 d = normalize(ray.direction);
    const Vec3& n = hit.normal;
    if (!m.glass || level >= 4) {
      if (behind) { *behind = p; *has_behind = true; }
      return shade_opaque(m, p, n, d, level == 0);
    }
    const double cosi = std::clamp(-dot(d, n), 0.0, 1.0);
    const double fresnel = m.reflectivity + (1 - m.reflectivity) * std::pow(1 - cosi, 5);
    // transmission: shifted sideways (thin pane) and bent towards the normal (thick, curved glass)
    const Vec3 tangential = d + n * cosi;
    const Vec3 origin = p + tangential * m.refraction_shift;
    const Vec3 dt = m.refraction_bend > 0 ? normalize(d - n * (m.refraction_bend * (1.2 - cosi))) : d;
    Vec3 through = trace(Ray{origin, dt}, level + 1, hit.primitive, false, behind, has_behind);
    through = mul(through, vpow(m.tint, 1.0 / std::max(cosi, 0.25)));
    if (m.milky > 0) {
      Vec3 lit = scene.ambient;
      for (const Light& L : scene.lights) {
        const Vec3 to = L.position - p;
        lit += L.color * (0.5 / (1.0 + dot(to, to) / (L.range * L.range)));
      }
      through = lerp(through, mul(Vec3{0.92, 0.93, 0.95}, lit), m.milky);
    }
    Vec3 reflected{0, 0, 0};
    if (level < 2) {
      const Vec3 r = d + n * (2 * cosi);
      reflected = trace(Ray{p + n * 1e-4, r}, 4, -1, true, nullptr, nullptr);
    }
    Vec3 spec{0, 0, 0};
    for (const Light& L : scene.lights) {
      const Vec3 to = L.position - p;
      const double dist2 = dot(to, to);
      const Vec3 hv = normalize(to / std::sqrt(dist2) - d);
      const double c = std::max(0.0, dot(n, hv));
      if (c > 0.9) spec += L.color * (2.5 * std::pow(c, 180.0) / (1.0 + dist2 / (L.range * L.range)));
    }
    return through * (1 - fresnel) + reflected * fresnel + spec;
  }
};

inline uint64_t mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

}  // namespace

RenderedFrame render(const Scene& scene, const Camera& camera, const RenderOptions& options) {
  const int W = camera.width, H = camera.height;
  RenderedFrame out;
  cv::Mat radiance(H, W, CV_32FC3);
  out.trans_ids.create(H, W, CV_8UC1);
  out.general_ids.create(H, W, CV_8UC1);
  out.depth.create(H, W, CV_32FC1);
  out.object_ids.create(H, W, CV_32SC1);
  cv::Mat behind_depth(H, W, CV_32FC1);

  Tracer tracer{scene, camera};
  const Vec3 fwd = camera.forward(), right = camera.right(), up = camera.up();
  const double fx = camera.fx(), fy = camera.fy(), cx = camera.cx(), cy = camera.cy();
  auto render_rows = [&](int first_row, int step) {
    for (int y = first_row; y < H; y += step) {
      auto* rad = radiance.ptr<cv::Vec3f>(y);
      auto* tid = out.trans_ids.ptr<uint8_t>(y);
      auto* gid = out.general_ids.ptr<uint8_t>(y);
      auto* dep = out.depth.ptr<float>(y);
      auto* oid = out.object_ids.ptr<int32_t>(y);
      auto* beh = behind_depth.ptr<float>(y);
      for (int x = 0; x < W; ++x) {
        // camera.pixel_ray without the per-pixel trigonometry
        const Ray ray{camera.position, right * ((x + 0.5 - cx) / fx) + up * (-(y + 0.5 - cy) / fy) + fwd};
        Hit hit;
        Vec3 color;
        if (scene.intersect(ray, 1e-4, 1e4, &hit)) {
          const SceneObject& obj = scene.object_of(hit.primitive);
          tid[x] = obj.trans;
          gid[x] = obj.general;
          dep[x] = static_cast<float>(hit.t);  // t of a primary ray is depth along the optical axis
          oid[x] = scene.primitives[hit.primitive].object;
          Vec3 behind;
          bool has_behind = false;
          color = tracer.shade_hit(ray, hit, 0, &behind, &has_behind);
          beh[x] = has_behind ? static_cast<float>(dot(behind - camera.position, fwd)) : 0.f;
        } else {
          tid[x] = kIgnoreLabel;
          gid[x] = kIgnoreLabel;
          dep[x] = 0;
          oid[x] = -1;
          beh[x] = 0;
          color = tracer.sky(normalize(ray.direction));
        }
        rad[x] = cv::Vec3f(static_cast<float>(color.z), static_cast<float>(color.y), static_cast<float>(color.x));  // BGR
      }
    }
  };
  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, std::max(1, H));
  if (threads == 1) {
    render_rows(0, 1);
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(render_rows, t, threads);
    for (auto& th : pool) th.join();
  }

  // ---- camera: auto exposure (mean luminance to mid grey), highlight roll-off, gamma, blur, noise
  const cv::Scalar mean = cv::mean(radiance);
  const double luminance = 0.114 * mean[0] + 0.587 * mean[1] + 0.299 * mean[2];
  const double auto_gain = std::clamp(0.24 / std::max(luminance, 1e-4), 0.4, 4.0);
  cv::Mat img = radiance * (auto_gain * options.exposure);
  const Vec3& wb = options.white_balance;
  if (wb.x != 1 || wb.y != 1 || wb.z != 1) cv::multiply(img, cv::Scalar(wb.z, wb.y, wb.x), img);  // BGR
  // extended Reinhard: x (1 + x / w^2) / (1 + x), white point w = 2.5
  cv::Mat denom = img + cv::Scalar::all(1.0);
  cv::Mat num = img.mul(img * (1.0 / 6.25) + cv::Scalar::all(1.0));
  cv::divide(num, denom, img);
  cv::min(img, 1.0, img);
  cv::pow(img, 1.0 / 2.2, img);
  img *= 255.0;
  if (options.blur_sigma > 0.05) cv::GaussianBlur(img, img, cv::Size(0, 0), options.blur_sigma);
  if (options.motion_blur >= 1.0) {
    const int len = std::max(1, static_cast<int>(std::lround(options.motion_blur)));
    cv::Mat kernel = cv::Mat::ones(1, len, CV_32F) / static_cast<float>(len);
    cv::filter2D(img, img, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  }
  cv::RNG rng(mix64(options.noise_seed) | 1);
  if (options.color_noise > 0) {
    cv::Mat noise(H, W, CV_32FC3);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, options.color_noise);
    img += noise;
  }
  img.convertTo(out.bgr, CV_8UC3);  // saturating

  // ---- depth sensor
  // per glass object: 0 = no measurement, 1 = the surface behind, 2 = the glass itself
  std::vector<uint8_t> glass_mode(scene.objects.size(), 2);
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    const double u = (mix64(mix64(options.glass_seed) + 0x51ed27ull * (o + 1)) >> 11) * (1.0 / 9007199254740992.0);
    glass_mode[o] = u < options.glass_missing ? 0 : (u < options.glass_missing + options.glass_behind ? 1 : 2);
  }
  cv::Mat z(H, W, CV_32FC1);
  for (int y = 0; y < H; ++y) {
    const float* dep = out.depth.ptr<float>(y);
    const float* beh = behind_depth.ptr<float>(y);
    const int32_t* oid = out.object_ids.ptr<int32_t>(y);
    float* zr = z.ptr<float>(y);
    for (int x = 0; x < W; ++x) {
      float v = dep[x];
      if (oid[x] >= 0) {
        const SceneObject& obj = scene.objects[oid[x]];
        if (obj.trans != 0) {  // a transparent object
          const uint8_t mode = glass_mode[oid[x]];
          // frames and handles of glass objects are measured normally (the nearer opaque hit equals
          // the glass depth there)
          const bool see_through = beh[x] > dep[x] + 1e-4f;
          if (see_through) v = mode == 0 ? 0.f : (mode == 1 ? beh[x] : dep[x]);
        }
      }
      zr[x] = v;
    }
  }
  const double f = camera.fx();
  out.sensor_depth = cv::Mat::zeros(H, W, CV_16UC1);
  for (int y = 0; y < H; ++y) {
    const float* zr = z.ptr<float>(y);
    uint16_t* sd = out.sensor_depth.ptr<uint16_t>(y);
    double min_proj = 1e30;
    for (int x = W - 1; x >= 0; --x) {
      const double zz = zr[x];
      if (zz <= 0) continue;
      // occlusion shadow of a stereo pair: the point is hidden from the second camera
      const double proj = x - f * options.stereo_baseline / zz;
      const bool occluded = proj > min_proj + 0.5;
      min_proj = std::min(min_proj, proj);
      if (occluded) continue;
      // flying pixels at depth edges are dropped by the sensor's filters
      bool edge = false;
      if (x > 0 && x < W - 1) {
        const double a = zr[x - 1], b = zr[x + 1];
        edge = (a > 0 && std::abs(a - zz) > 0.08 * zz) || (b > 0 && std::abs(b - zz) > 0.08 * zz);
      }
      const double u = rng.uniform(0.0, 1.0);
      if (u < options.dropout || (edge && u < 0.5)) continue;
      const double sigma = options.depth_noise_a + options.depth_noise_b * zz * zz;
      const double measured = zz + rng.gaussian(sigma);
      if (measured < options.min_range || measured > options.max_range) continue;
      sd[x] = static_cast<uint16_t>(std::lround(measured * 1000.0));
    }
  }
  return out;
}

cv::Mat depth_to_millimetres(const cv::Mat& depth_m) {
  cv::Mat mm;
  depth_m.convertTo(mm, CV_16UC1, 1000.0);  // saturates at 65535
  return mm;
}

cv::Mat colorize_labels(const cv::Mat& ids, const std::vector<cv::Vec3b>& palette_rgb) {
  cv::Mat out(ids.size(), CV_8UC3);
  for (int y = 0; y < ids.rows; ++y)
    for (int x = 0; x < ids.cols; ++x) {
      const int id = ids.at<uint8_t>(y, x);
      const cv::Vec3b c = id < static_cast<int>(palette_rgb.size()) ? palette_rgb[id] : cv::Vec3b(255, 255, 255);
      out.at<cv::Vec3b>(y, x) = cv::Vec3b(c[2], c[1], c[0]);
    }
  return out;
}

cv::Mat colorize_depth(const cv::Mat& depth, double max_m) {
  cv::Mat m;
  if (depth.type() == CV_16UC1) depth.convertTo(m, CV_32F, 0.001);
  else depth.convertTo(m, CV_32F);
  cv::Mat scaled;
  m.convertTo(scaled, CV_8U, 255.0 / max_m);
  cv::Mat color;
  cv::applyColorMap(255 - scaled, color, cv::COLORMAP_JET);
  color.setTo(cv::Scalar(0, 0, 0), m <= 0);
  return color;
}

}  // namespace t4t::sim
