#include "synth/Shader.hpp"

#include <algorithm>
#include <cmath>

#include "synth/Hash.hpp"

namespace lcpr::synth {
namespace {

constexpr int kLut = 4096;           // 16 KB: stays in the L1 cache
constexpr double kLutMax = 4.0;      // exposure-scaled radiance at the top of the table (saturated)
constexpr double kLampReach = 16.0;  // metres; World::forEachLampNear finds every lamp this close

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Smooth value noise in [0, 1] on a lattice of unit spacing (bilinear with smoothstep weights).
double valueNoise(std::uint64_t seed, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::uint64_t>(static_cast<std::int64_t>(fx));
  const auto iy = static_cast<std::uint64_t>(static_cast<std::int64_t>(fy));
  const double tx = smoothstep(0.0, 1.0, x - fx), ty = smoothstep(0.0, 1.0, y - fy);
  const double a = unitFromHash(hashOf(seed, ix, iy)), b = unitFromHash(hashOf(seed, ix + 1, iy));
  const double c = unitFromHash(hashOf(seed, ix, iy + 1)), d = unitFromHash(hashOf(seed, ix + 1, iy + 1));
  return (a + (b - a) * tx) * (1.0 - ty) + (c + (d - c) * tx) * ty;
}

// The camera's tone curve on exposure-scaled linear radiance: linear up to 0.8, then a soft
// shoulder towards 1.
double shoulder(double x) {
  if (x <= 0.8) return std::max(x, 0.0);
  return 0.8 + 0.2 * (1.0 - std::exp(-(x - 0.8) / 0.2));
}

}  // namespace

Shader::Shader(const World& world, const Lighting& lighting)
    : world_(world), lighting_(lighting), surfaces_(world, lighting.night, lighting.autumn) {
  // Entry i holds the levels of exposure-scaled radiance x = kLutMax (i / kLut)^2 (finer steps
  // in the dark, where sRGB is steep): the tone curve, then the sRGB transfer function.
  for (int i = 0; i <= kLut; ++i) {
    const double lin = shoulder(kLutMax * std::pow(static_cast<double>(i) / kLut, 2.0));
    const double srgb = lin <= 0.0031308 ? 12.92 * lin : 1.055 * std::pow(lin, 1.0 / 2.4) - 0.055;
    gamma_lut_[i] = static_cast<float>(255.0 * srgb);
  }
}

Vec3 Shader::sky(const Vec3& dir) const {
  const Lighting& l = lighting_;
  const double up = std::clamp(dir.z, 0.0, 1.0);
  Vec3 c = lerp(l.sky_horizon, l.sky_zenith, std::sqrt(up));
  if (dir.z > 0.01) {
    // Clouds on a layer 1500 m up, drifting with the drive's offset.
    const double k = 1500.0 / dir.z;
    const double n =
        valueNoise(l.seed, (dir.x * k + l.cloud_offset_x) / 450.0, (dir.y * k + l.cloud_offset_y) / 450.0);
    const double n2 = valueNoise(l.seed + 7, (dir.x * k + l.cloud_offset_x) / 130.0,
                                 (dir.y * k + l.cloud_offset_y) / 130.0);
    const double density = smoothstep(1.0 - l.cloud_cover, 1.15 - 0.6 * l.cloud_cover, 0.7 * n + 0.3 * n2);
    c = lerp(c, l.cloud, density * smoothstep(0.01, 0.15, dir.z));
  }
  if (!l.night) {
    // Halo s^8 and sun disc s^512 by repeated squaring (pow is slow per pixel).
    double s = std::max(0.0, dir.dot(l.sun_dir));
    s *= s;
    s *= s;
    s *= s;
    const double halo = s;
    for (int k = 0; k < 6; ++k) s *= s;
    c += l.sun * (0.25 * halo + 2.0 * s);
  }
  return c;
}

Vec3 Shader::irradiance(const Vec3& p, const Vec3& n, const Headlights* lights) const {
  const Lighting& l = lighting_;
  if (!l.night) {
    const Vec3 sky = l.ambient * (0.75 + 0.25 * n.z);
    const double facing = n.dot(l.sun_dir);
    if (facing <= 0.0) return sky;
    // Hard shadows: one ray towards the sun (it leaves the city's height range quickly).
    Hit blocker;
    if (l.shadows && world_.intersect({p + n * 1e-3, l.sun_dir}, 2000.0, blocker)) return sky;
    return sky + l.sun * facing;
  }
  Vec3 e = l.ambient * (0.75 + 0.25 * n.z);
  world_.forEachLampNear(p, [&](const LampLight& lamp) {
    const Vec3 v = lamp.position - p;
    const double d2 = v.dot(v);
    if (d2 >= kLampReach * kLampReach) return;
    const double d = std::sqrt(d2);
    const Vec3 to_lamp = v / d;
    const double facing = n.dot(to_lamp);
    if (facing <= 0.0) return;
    const double window = 1.0 - d2 / (kLampReach * kLampReach);
    const double below = smoothstep(-0.2, 0.6, to_lamp.z);  // the lamp shines downwards
    e += lamp.colour * (lamp.intensity * facing * below * window * window / (d2 + 1.0));
  });
  if (lights != nullptr && l.headlight_intensity > 0.0) {
    for (const Vec3& lamp : {lights->left, lights->right}) {
      const Vec3 v = lamp - p;
      const double d2 = v.dot(v);
      const double d = std::sqrt(d2);
      const Vec3 to_lamp = v / d;
      const double facing = n.dot(to_lamp);
      if (facing <= 0.0) continue;
      const Vec3 beam = -to_lamp;  // from the lamp to the point
      const double cone =
          smoothstep(0.77, 0.985, beam.dot(lights->forward));  // about 40 .. 10 degrees off axis
      const double cutoff = smoothstep(0.12, -0.04, beam.z);   // low beam: little light upwards
      e += Vec3{1.0, 0.97, 0.9} * (l.headlight_intensity * cone * cutoff * facing / std::max(d2, 1.0));
    }
  }
  return e;
}

Vec3 Shader::radiance(const Ray& ray, const Hit& hit, double footprint, const Headlights* lights) const {
  if (!hit.valid()) return sky(ray.dir);
  const SurfaceSample s = surfaces_.at(hit, footprint);
  Vec3 n = hit.normal;
  if (n.dot(ray.dir) > 0.0) n = -n;
  const Vec3 lit = s.albedo.mul(irradiance(hit.point, n, lights)) + s.emission;
  const double haze = 1.0 - std::exp(-hit.t / lighting_.fog_distance);
  return lerp(lit, lighting_.sky_horizon, haze);
}

double Shader::curve(double x) const {
  const double v = std::clamp(x * lighting_.exposure / kLutMax, 0.0, 1.0);
  const double f = std::sqrt(v) * kLut;
  const int i = std::min(static_cast<int>(f), kLut - 1);
  const double t = f - i;
  return gamma_lut_[i] + (gamma_lut_[i + 1] - gamma_lut_[i]) * t;
}

std::array<double, 3> Shader::toLevels(const Vec3& r) const {
  const Vec3& wb = lighting_.white_balance;
  return {curve(r.x * wb.x), curve(r.y * wb.y), curve(r.z * wb.z)};
}

std::array<std::uint8_t, 3> Shader::toPixel(const Vec3& radiance, std::uint64_t noise_key) const {
  const auto levels = toLevels(radiance);
  const std::uint64_t h = mix64(noise_key);
  // Triangular noise with standard deviation sigma: (u1 + u2 - 1) has variance 1/6.
  const double u1 = static_cast<double>(h & 0xFFFFFFFFull) * (1.0 / 4294967296.0);
  const double u2 = static_cast<double>(h >> 32) * (1.0 / 4294967296.0);
  const double noise = (u1 + u2 - 1.0) * 2.449489742783178 * lighting_.noise_sigma;
  std::array<std::uint8_t, 3> px{};
  for (int c = 0; c < 3; ++c) {
    // Luminance noise (same on all channels) as most of a camera's visible noise.
    const double v = std::clamp(levels[c] + noise, 0.0, 255.0);
    px[c] = static_cast<std::uint8_t>(static_cast<int>(v + 0.5));  // round half up
  }
  return px;
}

}  // namespace lcpr::synth
