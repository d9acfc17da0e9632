#pragma once
#include <array>
#include <cmath>

namespace lcpr {

/// A rigid transform as nuScenes writes it (ego_pose, calibrated_sensor): translation in metres
/// and a unit quaternion [w, x, y, z]. Maps points of the child frame into the parent frame:
/// p_parent = R(rotation) * p_child + translation.
struct Pose {
  std::array<double, 3> translation{0.0, 0.0, 0.0};    ///< metres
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

  /// The inverse transform: p_child = inverse().apply(p_parent).
  Pose inverse() const {
    const auto m = matrix();
    Pose inv;
    inv.rotation = {rotation[0], -rotation[1], -rotation[2], -rotation[3]};
    for (int r = 0; r < 3; ++r)
      inv.translation[r] =
          -(m[0 + r] * translation[0] + m[3 + r] * translation[1] + m[6 + r] * translation[2]);
    return inv;
  }

  /// This transform after `child`: (a.then(b)).apply(p) = a.apply(b.apply(p)), i.e. the matrix
  /// product A * B (a parent <- b parent = a child <- b child).
  Pose operator*(const Pose& child) const {
    Pose out;
    out.translation = apply(child.translation);
    const double aw = rotation[0], ax = rotation[1], ay = rotation[2], az = rotation[3];
    const double bw = child.rotation[0], bx = child.rotation[1], by = child.rotation[2],
                 bz = child.rotation[3];
    out.rotation = {aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                    aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw};
    const double n = std::sqrt(out.rotation[0] * out.rotation[0] + out.rotation[1] * out.rotation[1] +
                               out.rotation[2] * out.rotation[2] + out.rotation[3] * out.rotation[3]);
    for (double& q : out.rotation) q /= n;
    return out;
  }

  /// From a row-major rotation matrix and a translation (Shepperd's method: the largest of
  /// w, x, y, z is computed first, so that no branch divides by a small number). w >= 0.
  static Pose fromMatrix(const std::array<double, 9>& m, const std::array<double, 3>& t) {
    Pose p;
    p.translation = t;
    const double trace = m[0] + m[4] + m[8];
    double w, x, y, z;
    if (trace > 0) {
      const double s = 2.0 * std::sqrt(1.0 + trace);
      w = 0.25 * s, x = (m[7] - m[5]) / s, y = (m[2] - m[6]) / s, z = (m[3] - m[1]) / s;
    } else if (m[0] > m[4] && m[0] > m[8]) {
      const double s = 2.0 * std::sqrt(1.0 + m[0] - m[4] - m[8]);
      w = (m[7] - m[5]) / s, x = 0.25 * s, y = (m[1] + m[3]) / s, z = (m[2] + m[6]) / s;
    } else if (m[4] > m[8]) {
      const double s = 2.0 * std::sqrt(1.0 + m[4] - m[0] - m[8]);
      w = (m[2] - m[6]) / s, x = (m[1] + m[3]) / s, y = 0.25 * s, z = (m[5] + m[7]) / s;
    } else {
      const double s = 2.0 * std::sqrt(1.0 + m[8] - m[0] - m[4]);
      w = (m[3] - m[1]) / s, x = (m[2] + m[6]) / s, y = (m[5] + m[7]) / s, z = 0.25 * s;
    }
    const double sign = w < 0 ? -1.0 : 1.0;
    const double n = std::sqrt(w * w + x * x + y * y + z * z);
    p.rotation = {sign * w / n, sign * x / n, sign * y / n, sign * z / n};
    return p;
  }

  /// A rotation by `yaw` radians about +z with a translation.
  static Pose fromYaw(double yaw, const std::array<double, 3>& t = {0.0, 0.0, 0.0}) {
    Pose p;
    p.translation = t;
    p.rotation = {std::cos(0.5 * yaw), 0.0, 0.0, std::sin(0.5 * yaw)};
    return p;
  }

  /// Rotation angle in radians, [0, pi].
  double angle() const {
    return 2.0 * std::atan2(std::sqrt(rotation[1] * rotation[1] + rotation[2] * rotation[2] +
                                      rotation[3] * rotation[3]),
                            std::abs(rotation[0]));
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
