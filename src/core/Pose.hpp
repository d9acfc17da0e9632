#pragma once
#include <array>
#include <cmath>

namespace lcpr {

/// A rigid transform as nuScenes writes it (ego_pose, calibrated_sensor): translation in metres
/// and a unit quaternion [w, x, y, z]. Maps points of the child frame into the parent frame:
/// p_parent = R(rotation) * p_child + translation.
struct Pose {
  std::array<double, 3> translation{0.0, 0.0, 0.0};  ///< metres
  std::array<double, 4> rotation{1.0, 0.0, 0.0, 0.0};  ///< unit quaternion w, x, y, z

  /// Heading about +z in radians, (-pi, pi]: the yaw of the rotated x axis.
  double yaw() const {
    const double w = rotation[0], x = rotation[1], y = rotation[2], z = rotation[3];
    return std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  }

  /// Rotation matrix, row-major.
  std::array<double, 9> matrix() const {
    const double w = rotation[0], x = rotation[1], y = rotation[2], z = rotation[3];
    return {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
            2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
            2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
  }

  /// p_parent for a point p_child.
  std::array<double, 3> apply(const std::array<double, 3>& p) const {
    const auto m = matrix();
    return {m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + translation[0],
            m[3] * p[0] + m[4] * p[1] + m[5] * p[2] + translation[1],
            m[6] * p[0] + m[7] * p[1] + m[8] * p[2] + translation[2]};
  }
};

}  // namespace lcpr
