#pragma once
#include <array>
#include <string>

#include "core/Pose.hpp"

namespace lcpr {

/// A calibrated_sensor row: where a sensor sits on the vehicle, and a camera's intrinsics.
struct CalibratedSensor {
  std::string token;           ///< calibrated_sensor token
  std::string sensor_token;    ///< sensor token
  Pose sensor_to_ego;          ///< p_ego = R * p_sensor + t (metres; quaternion w, x, y, z)
  bool has_intrinsic = false;  ///< cameras: true; the lidar's camera_intrinsic is []
  /// 3 x 3 camera matrix K, row-major, pixels (K[0] = fx, K[2] = cx, K[4] = fy, K[5] = cy);
  /// all zero when !has_intrinsic.
  std::array<double, 9> intrinsic{};
};

}  // namespace lcpr
