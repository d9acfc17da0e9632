#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/CameraOrder.hpp"
#include "core/Pose.hpp"
#include "synth/CityStyle.hpp"
#include "synth/Lighting.hpp"

namespace lcpr::synth {

/// One keyframe (nuScenes sample): the LiDAR sweep's timestamp and ego pose, and each camera's
/// own exposure timestamp and the ego pose then (the cameras fire while the LiDAR turns, so
/// their poses lie a few decimetres along the drive from the sweep's).
struct SynthFrame {
  std::int64_t timestamp = 0;  ///< LIDAR_TOP = sample timestamp, microseconds since 1970 (UTC)
  Pose ego;                    ///< ego -> global at `timestamp`
  std::array<std::int64_t, kNumCameras> camera_timestamps{};  ///< kCameraChannels order
  std::array<Pose, kNumCameras> camera_ego{};                 ///< ego -> global at each camera's timestamp
  double arc = 0.0;  ///< position along the location's route at `timestamp`, metres
};

/// One scene: `frames` consecutive keyframes at 2 Hz on one stretch (slot) of the route, driven
/// in one direction.
struct SynthScene {
  std::string name;         ///< "scene-0001", numbered over the whole dataset in table order
  std::string description;  ///< location, Day/Night, sky, direction, lane, speed
  int slot = 0;             ///< which stretch of the route (the same stretches on every log)
  bool reverse = false;     ///< driven against the route's direction (in the opposite lanes)
  std::vector<SynthFrame> frames;
};

/// One drive (nuScenes log) of one vehicle on one day.
struct SynthLog {
  int location = 0;     ///< index into SynthPlan::locations
  int index = 0;        ///< index among its location's logs (also the "day" of the parked cars)
  std::string vehicle;  ///< e.g. "s101"
  std::string logfile;  ///< e.g. "s101-2019-03-04-09-12-05+0000"
  std::string date;     ///< date_captured, "YYYY-MM-DD"
  int day = 0;          ///< days after the location's first log
  double hour = 12.0;   ///< local solar time at the start
  bool night = false;
  double overcast = 0.0;           ///< 0 clear .. 1 overcast
  bool reverse = false;            ///< drives the route backwards (the opposite lanes)
  int lane = 0;                    ///< 0 kerb-side lane, 1 the inner lane where there are two
  double speed = 8.0;              ///< m/s
  std::uint64_t vehicle_seed = 0;  ///< the vehicle's calibration (SensorRig::make)
  Lighting lighting;
  std::vector<SynthScene> scenes;  ///< in time order
};

/// One location: a separate city and its drives.
struct SynthLocation {
  std::string name;
  std::uint64_t seed = 0;  ///< the city's seed (CityBuilder::build)
  CityStyle style;
  double route_length = 0.0;   ///< metres
  std::vector<SynthLog> logs;  ///< in time order
};

/// The whole dataset before any pixel is rendered: cities, drives, timestamps and poses.
struct SynthPlan {
  std::uint64_t seed = 0;
  int width = 0, height = 0;
  std::vector<SynthLocation> locations;
};

}  // namespace lcpr::synth
