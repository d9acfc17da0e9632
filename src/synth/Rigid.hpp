#pragma once
// Rigid-transform helpers on core/Pose (translation + unit quaternion w, x, y, z, mapping child
// to parent coordinates), for the synthetic sensors.
#include <array>
#include <cmath>

#include "core/Pose.hpp"
#include "synth/Vec3.hpp"

namespace lcpr::synth {

using Mat3 = std::array<double, 9>;  ///< row-major 3 x 3

inline Vec3 apply(const Pose& pose, const Vec3& p) {
  const auto q = pose.apply({p.x, p.y, p.z});
  return {q[0], q[1], q[2]};
}

inline Vec3 rotate(const Mat3& m, const Vec3& v) {
  return {m[0] * v.x + m[1] * v.y + m[2] * v.z, m[3] * v.x + m[4] * v.y + m[5] * v.z,
          m[6] * v.x + m[7] * v.y + m[8] * v.z};
}
inline Vec3 rotateTransposed(const Mat3& m, const Vec3& v) {
  return {m[0] * v.x + m[3] * v.y + m[6] * v.z, m[1] * v.x + m[4] * v.y + m[7] * v.z,
          m[2] * v.x + m[5] * v.y + m[8] * v.z};
}
inline Mat3 multiply(const Mat3& a, const Mat3& b) {
  Mat3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
  return c;
}

/// The unit quaternion [w, x, y, z] (w >= 0) of a rotation matrix (Shepperd's method).
inline std::array<double, 4> quaternionFromMatrix(const Mat3& m) {
  const double tr = m[0] + m[4] + m[8];
  std::array<double, 4> q{};
  if (tr > 0.0) {
    const double s = 2.0 * std::sqrt(1.0 + tr);
    q = {0.25 * s, (m[7] - m[5]) / s, (m[2] - m[6]) / s, (m[3] - m[1]) / s};
  } else if (m[0] > m[4] && m[0] > m[8]) {
    const double s = 2.0 * std::sqrt(1.0 + m[0] - m[4] - m[8]);
    q = {(m[7] - m[5]) / s, 0.25 * s, (m[1] + m[3]) / s, (m[2] + m[6]) / s};
  } else if (m[4] > m[8]) {
    const double s = 2.0 * std::sqrt(1.0 + m[4] - m[0] - m[8]);
    q = {(m[2] - m[6]) / s, (m[1] + m[3]) / s, 0.25 * s, (m[5] + m[7]) / s};
  } else {
    const double s = 2.0 * std::sqrt(1.0 + m[8] - m[0] - m[4]);
    q = {(m[3] - m[1]) / s, (m[2] + m[6]) / s, (m[5] + m[7]) / s, 0.25 * s};
  }
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  const double sign = q[0] < 0.0 ? -1.0 : 1.0;
  for (double& v : q) v *= sign / n;
  return q;
}

/// A pose at (x, y, z) turned by `yaw` radians about +z.
inline Pose yawPose(double x, double y, double z, double yaw) {
  Pose p;
  p.translation = {x, y, z};
  p.rotation = {std::cos(0.5 * yaw), 0.0, 0.0, std::sin(0.5 * yaw)};
  return p;
}

}  // namespace lcpr::synth
