#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/Pose.hpp"

namespace lcpr {

/// A verified loop closure: the pose of an earlier frame relative to a later one, for a pose
/// graph. Frames are the LiDAR sweeps' frames (sensor frames) of the drive's samples.
struct LoopEdge {
  std::size_t from = 0;  ///< index of the later frame (the query) along the drive
  std::size_t to = 0;    ///< index of the earlier frame (the place it recognised)
  std::string from_token, to_token;
  std::int64_t from_timestamp_us = 0, to_timestamp_us = 0;
  /// p_from = relative.apply(p_to): the earlier sweep's frame in the later one's (the registration
  /// of the earlier sweep onto the later).
  Pose relative;
  std::array<double, 36> information{};  ///< 6 x 6, row-major, (tx, ty, tz, rx, ry, rz): RegistrationResult
  double descriptor_distance = 0.0;      ///< squared L2 distance of the two descriptors
  double fitness = 0.0, rmse_m = 0.0;    ///< of the registration
};

}  // namespace lcpr
