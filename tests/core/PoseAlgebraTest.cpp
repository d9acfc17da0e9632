// The pose algebra of core/Pose: inverse, composition, rotation matrix round trip.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "core/Pose.hpp"

namespace lcpr {
namespace {

Pose rolledPose(double k) {
  Pose p = Pose::fromYaw(0.3 * k, {10.0 * k, -2.0 * k, 0.5});
  Pose roll;  // a small roll as well, so that x and y of the quaternion are not zero
  roll.rotation = {std::cos(0.05 * k), std::sin(0.05 * k), 0.0, 0.0};
  return p * roll;
}

double poseGap(const Pose& a, const Pose& b) {
  const Pose e = a.inverse() * b;
  return std::hypot(e.translation[0], e.translation[1], e.translation[2]) + e.angle();
}

TEST(PoseAlgebra, InverseComposeAndMatrixRoundTrip) {
  const Pose a = rolledPose(1.0), b = rolledPose(-2.0);
  EXPECT_LT(poseGap(a * a.inverse(), Pose{}), 1e-12);
  const std::array<double, 3> p = {1.0, 2.0, 3.0};
  const auto ab = (a * b).apply(p), a_b = a.apply(b.apply(p));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(ab[i], a_b[i], 1e-12);
  for (double yaw : {0.0, 1.0, 3.1, -3.1, 1.5707963}) {
    const Pose y = Pose::fromYaw(yaw, {1, 2, 3}) * rolledPose(0.5);
    EXPECT_LT(poseGap(Pose::fromMatrix(y.matrix(), y.translation), y), 1e-12) << yaw;
  }
  EXPECT_NEAR(Pose::fromYaw(0.7).angle(), 0.7, 1e-12);
}

}  // namespace
}  // namespace lcpr
