#pragma once
#include <array>
#include <cstdint>
#include <string>

#include "core/CameraOrder.hpp"
#include "core/ImageU8.hpp"
#include "core/PointCloud.hpp"
#include "core/Pose.hpp"

namespace lcpr {

/// One multimodal frame: what model, training and evaluation consume. Torch-free on purpose, so
/// that the experiments (camera blackout, brightness, yaw rotation of the sweep before projection,
/// LiDAR occlusion) can act on it before the tensors are built.
struct Frame {
  std::string token;           ///< nuScenes sample token ("" for files given directly)
  std::int64_t timestamp = 0;  ///< LIDAR_TOP timestamp, microseconds since the epoch
  Pose ego_pose;               ///< ego pose at the LIDAR_TOP timestamp, global frame
  Pose lidar_to_ego;           ///< LIDAR_TOP calibrated_sensor (identity when unknown)
  PointCloud lidar;            ///< the LIDAR_TOP sweep, sensor frame
  std::array<ImageU8, kNumCameras> cameras;  ///< RGB HWC, already resized, kCameraChannels order
  std::array<bool, kNumCameras> camera_substituted{};  ///< true where a missing image became black
  bool lidar_substituted = false;  ///< true where a missing sweep became an empty cloud
};

}  // namespace lcpr
