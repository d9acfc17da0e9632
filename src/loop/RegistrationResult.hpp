#pragma once
#include <array>
#include <cstddef>

#include "core/Pose.hpp"

namespace lcpr {

/// The relative pose of two LiDAR sweeps and how well they agree.
struct RegistrationResult {
  /// Maps points of the source sweep's frame into the target sweep's frame:
  /// p_target = relative.apply(p_source).
  Pose relative;
  double fitness = 0.0;  ///< share of source points with a target point within the correspondence distance
  double rmse_m = 0.0;   ///< RMS distance of those pairs, metres
  /// 6 x 6 information matrix of `relative`, row-major, variables (tx, ty, tz, rx, ry, rz): metres
  /// and radians of a small perturbation applied on the left (Open3D's
  /// GetInformationMatrixFromPointClouds: the Gauss-Newton J^T J of the point pairs, reordered).
  std::array<double, 36> information{};
  std::size_t source_points = 0, target_points = 0;  ///< after cropping and downsampling
  std::size_t correspondences = 0;
  double best_yaw_hypothesis_rad = 0.0;  ///< the initial yaw (added to the guess) that converged best
  bool accepted = false;                 ///< fitness and RMSE pass RegistrationSettings
  double milliseconds = 0.0;             ///< wall time of the whole verification
};

}  // namespace lcpr
