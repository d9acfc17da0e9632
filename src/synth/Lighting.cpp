#include "synth/Lighting.hpp"

#include <algorithm>
#include <cmath>

#include "synth/Rng.hpp"

namespace lcpr::synth {

Lighting Lighting::forDrive(bool night, double hour, double overcast, double day_of_year,
                            std::uint64_t seed) {
  constexpr double kPi = 3.141592653589793;
  Rng rng(hashOf(seed, 0x11647ull));
  Lighting l;
  l.seed = seed;
  l.night = night;
  // Foliage turns from late August (day 240) to late November (day 330).
  l.autumn = std::clamp((day_of_year - 240.0) / 90.0, 0.0, 1.0);
  l.cloud_offset_x = rng.uniform(0.0, 1e4);
  l.cloud_offset_y = rng.uniform(0.0, 1e4);
  l.white_balance = {rng.uniform(0.95, 1.05), 1.0, rng.uniform(0.95, 1.05)};
  if (night) {
    l.sun = {};
    l.sun_dir = {0.0, 0.0, -1.0};
    l.ambient = Vec3{0.006, 0.007, 0.011} * rng.uniform(0.7, 1.4);
    l.sky_zenith = {0.004, 0.005, 0.012};
    l.sky_horizon = Vec3{0.03, 0.025, 0.03} * rng.uniform(0.7, 1.5);  // city glow
    l.cloud = {0.02, 0.018, 0.02};
    l.cloud_cover = rng.uniform(0.0, 0.8);
    l.fog_distance = rng.uniform(250.0, 600.0);
    l.exposure = rng.uniform(1.0, 1.4);
    l.noise_sigma = 4.0;
    l.headlight_intensity = 30.0;
    return l;
  }
  // Sun path: rises in the east at 6 h, south at noon (northern hemisphere), sets west at 18 h.
  const double a = kPi * (hour - 6.0) / 12.0;
  const double elevation =
      std::max(0.12, (0.65 + 0.4 * std::sin(2.0 * kPi * (day_of_year - 80.0) / 365.0)) * std::sin(a));
  const Vec3 dir{std::cos(a) * std::cos(elevation), -std::sin(a) * std::cos(elevation), std::sin(elevation)};
  l.sun_dir = dir.normalized();
  overcast = std::clamp(overcast, 0.0, 1.0);
  const double warm = std::clamp(1.0 - elevation / 0.5, 0.0, 1.0);  // low sun is warmer
  l.sun = Vec3{1.0, 0.95 - 0.12 * warm, 0.88 - 0.25 * warm} * (1.05 * (1.0 - 0.85 * overcast));
  l.ambient = lerp(Vec3{0.30, 0.33, 0.40}, Vec3{0.55, 0.56, 0.58}, overcast);
  l.sky_zenith = lerp(Vec3{0.16, 0.30, 0.62}, Vec3{0.55, 0.57, 0.60}, overcast);
  l.sky_horizon = lerp(Vec3{0.60, 0.68, 0.80}, Vec3{0.70, 0.71, 0.72}, overcast);
  l.cloud = lerp(Vec3{0.85, 0.85, 0.86}, Vec3{0.62, 0.63, 0.65}, overcast);
  l.cloud_cover = std::clamp(overcast + rng.uniform(0.0, 0.3), 0.0, 1.0);
  l.fog_distance = rng.uniform(500.0, 1200.0) * (1.0 - 0.4 * overcast);
  l.exposure = rng.uniform(0.9, 1.1) * (1.0 + 0.3 * overcast);
  l.noise_sigma = 1.5;
  return l;
}

}  // namespace lcpr::synth
