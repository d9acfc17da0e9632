#pragma once
#include <cstdint>

#include "core/PointCloud.hpp"
#include "core/Pose.hpp"
#include "synth/LidarSpec.hpp"
#include "synth/SurfaceModel.hpp"
#include "synth/World.hpp"

namespace lcpr::synth {

/// Casts a LiDAR sweep into the world. Each beam starts at the sensor origin; its direction in
/// the sensor frame is (cos e cos a, cos e sin a, sin e) for elevation e and azimuth a, turned
/// into the ego frame by the LIDAR_TOP calibrated_sensor pose and into the global frame by the
/// ego pose. The first surface within max_range (the ego body included) gives the return:
/// range = true distance + N(0, range_sigma); intensity 0..255 (integers) from the surface's
/// reflectivity, the incidence angle and the range, plus noise. Returns are dropped at random,
/// more often at grazing incidence and for faint far returns. All beams use the pose at the
/// sweep's timestamp (no motion distortion).
class LidarModel {
 public:
  LidarModel(const LidarSpec& spec, const Pose& lidar_to_ego) : spec_(spec), to_ego_(lidar_to_ego) {}

  /// One sweep in the sensor frame: spec.beams * spec.firings points (x, y, z, intensity, ring).
  /// `noise_key` makes the noise deterministic per sweep.
  PointCloud scan(const World& world, const SurfaceModel& surfaces, const Pose& ego,
                  std::uint64_t noise_key) const;

  /// Elevation of ring k, degrees.
  double elevationDeg(int ring) const {
    return spec_.elevation_min_deg +
           (spec_.elevation_max_deg - spec_.elevation_min_deg) * ring / (spec_.beams - 1);
  }
  const LidarSpec& spec() const { return spec_; }

 private:
  LidarSpec spec_;
  Pose to_ego_;
};

}  // namespace lcpr::synth
