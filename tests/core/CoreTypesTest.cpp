#include <gtest/gtest.h>

#include <cmath>

#include "core/CameraOrder.hpp"
#include "core/Pose.hpp"

namespace lcpr {
namespace {

TEST(Pose, YawOfQuaternionAboutZ) {
  for (double yaw : {-3.0, -1.2, 0.0, 0.4, 2.9}) {
    Pose p;
    p.rotation = {std::cos(yaw / 2), 0.0, 0.0, std::sin(yaw / 2)};
    EXPECT_NEAR(p.yaw(), yaw, 1e-12);
  }
}

TEST(Pose, ApplyRotatesThenTranslates) {
  Pose p;
  p.rotation = {std::cos(M_PI / 4), 0.0, 0.0, std::sin(M_PI / 4)};  // +90 deg about z
  p.translation = {10.0, 20.0, 1.0};
  auto q = p.apply({1.0, 0.0, 0.0});
  EXPECT_NEAR(q[0], 10.0, 1e-12);
  EXPECT_NEAR(q[1], 21.0, 1e-12);
  EXPECT_NEAR(q[2], 1.0, 1e-12);
}

TEST(CameraOrder, ReferenceOrder) {
  EXPECT_EQ(cameraIndex("CAM_FRONT"), 0);
  EXPECT_EQ(cameraIndex("CAM_BACK"), 3);
  EXPECT_EQ(cameraIndex("CAM_FRONT_LEFT"), 5);
  EXPECT_EQ(cameraIndex("LIDAR_TOP"), -1);
}

}  // namespace
}  // namespace lcpr
