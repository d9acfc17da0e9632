#pragma once
// Geometric verification of a loop candidate: the two LiDAR sweeps registered by Open3D's
// Generalized ICP (Segal et al., RSS 2009; Open3D 0.16 from Debian), from several yaw hypotheses.
#include "core/PointCloud.hpp"
#include "core/Pose.hpp"
#include "loop/RegistrationResult.hpp"
#include "loop/RegistrationSettings.hpp"

namespace lcpr {

class SweepRegistration {
 public:
  explicit SweepRegistration(RegistrationSettings settings = {});

  /// Registers `source` onto `target` (sweeps in their sensor frames, metres), starting from
  /// `initial` (source -> target; identity when nothing is known) turned by each yaw hypothesis.
  /// A sweep with fewer than 20 points after cropping gives fitness 0 (not accepted).
  RegistrationResult align(const PointCloud& source, const PointCloud& target,
                           const Pose& initial = {}) const;

  /// The sweep as align uses it: cropped to the ranges and voxel-downsampled (x, y, z kept;
  /// intensity and ring 0). Aligning a downsampled sweep again gives the same result within the
  /// voxel size: a sweep kept for later verifications can be kept this way, at about 8,000 points.
  PointCloud downsample(const PointCloud& sweep) const;

  const RegistrationSettings& settings() const { return settings_; }

 private:
  RegistrationSettings settings_;
};

}  // namespace lcpr
