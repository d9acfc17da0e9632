#pragma once
#include <cstddef>
#include <vector>

#include "core/Pose.hpp"

namespace lcpr {

/// Absolute trajectory error of an estimate against the ground truth, both starting at the same
/// pose (no alignment is fitted: the first pose anchors both, as an odometry starts from a known
/// pose): the RMS and the largest distance between corresponding positions, metres.
struct TrajectoryError {
  double rmse_m = 0.0;
  double max_m = 0.0;
  std::size_t frames = 0;

  /// lcpr::Error when the two have different lengths.
  static TrajectoryError of(const std::vector<Pose>& estimate, const std::vector<Pose>& truth);
};

}  // namespace lcpr
