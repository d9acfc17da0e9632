#pragma once
#include <cstdint>
#include <string>

#include "core/Pose.hpp"
#include "data/CalibratedSensor.hpp"

namespace lcpr {

/// One key-frame sample_data of a sample: a sensor file with its time, ego pose and calibration.
struct SensorRecord {
  std::string channel;            ///< "LIDAR_TOP" or one of kCameraChannels
  std::string sample_data_token;  ///< sample_data token
  /// dataroot / sample_data.filename: the .pcd.bin or .jpg. A string, not a std::filesystem::path,
  /// which would keep a heap list of its components (7 paths x 34k samples for v1.0-trainval).
  std::string path;
  std::int64_t timestamp = 0;    ///< this sensor's capture time, microseconds since the epoch
  Pose ego_pose;                 ///< ego pose at `timestamp`, global frame (its ego_pose row)
  CalibratedSensor calibration;  ///< sensor -> ego transform, camera intrinsics
  int width = 0;                 ///< image width in pixels (0 for the lidar)
  int height = 0;                ///< image height in pixels (0 for the lidar)
};

}  // namespace lcpr
