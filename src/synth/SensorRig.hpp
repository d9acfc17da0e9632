#pragma once
#include <array>
#include <cstdint>

#include "core/CameraOrder.hpp"
#include "core/Pose.hpp"
#include "synth/CameraModel.hpp"
#include "synth/LidarSpec.hpp"

namespace lcpr::synth {

/// The sensors of one synthetic vehicle, as nuScenes' calibrated_sensor rows describe them:
/// LIDAR_TOP on the roof at about (0.94, 0, 1.84) m, turned -90 degrees about z like the real
/// one (its x axis points to the vehicle's right, its y axis forward; the reference's -90 degree
/// yaw offset before the range projection applies unchanged), and six cameras about where the
/// real ones are, looking at 0, -55, -110, 180, 110 and 55 degrees of yaw (CAM_FRONT,
/// CAM_FRONT_RIGHT, CAM_BACK_RIGHT, CAM_BACK, CAM_BACK_LEFT, CAM_FRONT_LEFT) with 70 degrees of
/// horizontal field of view (the back camera 110). Each vehicle's calibration differs from the
/// nominal one by a few millimetres and tenths of a degree, as real vehicles do.
struct SensorRig {
  Pose lidar_to_ego;
  LidarSpec lidar;
  std::array<CameraModel, kNumCameras> cameras;  ///< in kCameraChannels order

  /// The rig of vehicle `vehicle_seed` with images of width x height pixels.
  static SensorRig make(int width, int height, std::uint64_t vehicle_seed);

  /// Nominal yaw (degrees) and horizontal field of view of camera i (kCameraChannels order).
  static double nominalYawDeg(int camera);
  static double fieldOfViewDeg(int camera);
  /// The camera's exposure time offset from the LiDAR sweep timestamp, microseconds (negative:
  /// earlier). nuScenes cameras fire when the spinning LiDAR sweeps across their view.
  static std::int64_t timestampOffsetUs(int camera);
};

}  // namespace lcpr::synth
