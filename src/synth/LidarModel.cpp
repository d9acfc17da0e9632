#include "synth/LidarModel.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "synth/EgoVehicle.hpp"
#include "synth/Rigid.hpp"
#include "synth/Rng.hpp"

namespace lcpr::synth {

namespace {

// One beam: the first surface (ego body or world) and how it returns. False if no return.
struct Beam {
  Vec3 origin_ego, origin;  // sensor origin in the ego and global frames
  Mat3 r_le, r_eg;          // LiDAR -> ego and ego -> global rotations
};

bool firstReturn(const LidarSpec& spec, const Beam& b, const World& world, const SurfaceModel& surfaces,
                 const Vec3& dir_s, Rng& rng, double& range, double& intensity) {
  const Vec3 dir_e = rotate(b.r_le, dir_s);
  Hit hit;
  double reflectivity = 0.3;  // the ego car's paint
  Vec3 normal;                // ego frame: only its angle to the beam matters
  if (EgoVehicle::intersect({b.origin_ego, dir_e}, spec.max_range, hit)) {
    normal = hit.normal;
  } else {
    const Ray ray{b.origin, rotate(b.r_eg, dir_e)};
    if (!world.intersect(ray, spec.max_range, hit)) return false;
    normal = rotateTransposed(b.r_eg, hit.normal);
    reflectivity = surfaces.reflectivity(hit);
  }
  const double incidence = std::abs(normal.dot(dir_e));
  range = hit.t + spec.range_sigma * rng.normal();
  const double raw =
      0.45 * 255.0 * reflectivity * (0.35 + 0.65 * incidence) / (1.0 + (hit.t / 60.0) * (hit.t / 60.0));
  double drop = spec.dropout;
  if (incidence < 0.1) drop += 0.4 * (1.0 - incidence / 0.1);  // grazing incidence
  if (raw < 2.0 && hit.t > 40.0) drop += 0.5;                  // faint and far
  if (rng.uniform() < drop || range <= 0.0) return false;
  intensity = std::clamp(std::round(raw + 1.5 * rng.normal()), 0.0, 255.0);
  return true;
}

}  // namespace

PointCloud LidarModel::scan(const World& world, const SurfaceModel& surfaces, const Pose& ego,
                            std::uint64_t noise_key) const {
  constexpr double kDeg = 3.141592653589793 / 180.0;
  Beam beam;
  beam.r_le = to_ego_.matrix();
  beam.r_eg = ego.matrix();
  beam.origin_ego = {to_ego_.translation[0], to_ego_.translation[1], to_ego_.translation[2]};
  beam.origin = apply(ego, beam.origin_ego);
  std::vector<double> cos_e(spec_.beams), sin_e(spec_.beams);
  for (int k = 0; k < spec_.beams; ++k) {
    cos_e[k] = std::cos(elevationDeg(k) * kDeg);
    sin_e[k] = std::sin(elevationDeg(k) * kDeg);
  }
  PointCloud cloud;
  cloud.data.assign(static_cast<std::size_t>(spec_.beams) * spec_.firings * PointCloud::kFieldsPerPoint,
                    0.0f);
  for (int i = 0; i < spec_.firings; ++i) {
    const double az = (spec_.start_azimuth_deg - 360.0 * i / spec_.firings) * kDeg;
    const double ca = std::cos(az), sa = std::sin(az);
    for (int k = 0; k < spec_.beams; ++k) {
      float* out = cloud.point(static_cast<std::size_t>(i) * spec_.beams + k);
      out[4] = static_cast<float>(k);
      const Vec3 dir_s{cos_e[k] * ca, cos_e[k] * sa, sin_e[k]};
      Rng rng(hashOf(noise_key, static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(k)));
      double range = 0.0, intensity = 0.0;
      if (!firstReturn(spec_, beam, world, surfaces, dir_s, rng, range, intensity))
        continue;  // stays (0, 0, 0)
      out[0] = static_cast<float>(dir_s.x * range);
      out[1] = static_cast<float>(dir_s.y * range);
      out[2] = static_cast<float>(dir_s.z * range);
      out[3] = static_cast<float>(intensity);
    }
  }
  return cloud;
}

}  // namespace lcpr::synth
