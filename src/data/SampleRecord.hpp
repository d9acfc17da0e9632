#pragma once
#include <array>
#include <cstdint>
#include <string>

#include "core/CameraOrder.hpp"
#include "core/Pose.hpp"
#include "data/SensorRecord.hpp"

namespace lcpr {

/// One nuScenes keyframe (sample) with everything a Frame needs: what the reference's info
/// pickles hold (tools/gen_info.py), read straight from the tables.
struct SampleRecord {
  std::string token;           ///< sample token
  std::string scene_token;     ///< scene token
  std::string scene_name;      ///< e.g. "scene-0061"
  std::string location;        ///< the scene's log location, e.g. "boston-seaport"
  std::string version;         ///< the table folder it came from, e.g. "v1.0-trainval"
  std::int64_t timestamp = 0;  ///< sample timestamp, microseconds since the epoch (= LIDAR_TOP's)
  Pose ego_pose;               ///< = lidar.ego_pose: the ego pose of the LIDAR_TOP sample_data
  double x = 0.0;              ///< ego_pose.translation[0], global frame, metres
  double y = 0.0;              ///< ego_pose.translation[1], global frame, metres
  double yaw = 0.0;            ///< ego_pose.yaw(), radians in (-pi, pi]
  SensorRecord lidar;          ///< the LIDAR_TOP key frame
  std::array<SensorRecord, kNumCameras> cameras;  ///< the six camera key frames, kCameraChannels order
};

}  // namespace lcpr
