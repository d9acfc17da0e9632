#pragma once
// The public sensor types (include/lcpr/Sensors.hpp) as the internal ones: camera file names as
// paths, a sweep view as a PointCloud (copied: the pipeline owns its frames).
#include <array>
#include <filesystem>

#include "core/CameraOrder.hpp"
#include "core/Error.hpp"
#include "core/PointCloud.hpp"
#include "lcpr/Sensors.hpp"

namespace lcpr {

inline std::array<std::filesystem::path, kNumCameras> cameraPaths(const CameraFiles& files) {
  std::array<std::filesystem::path, kNumCameras> paths;
  for (std::size_t i = 0; i < kNumCameras; ++i) paths[i] = files[i];
  return paths;
}

/// Throws lcpr::Error for a null pointer with points.
inline PointCloud pointCloudOf(const SweepView& sweep) {
  if (!sweep.points && sweep.count > 0)
    throw Error("points: a null pointer for " + std::to_string(sweep.count) + " points");
  PointCloud cloud;
  cloud.data.assign(sweep.points, sweep.points + PointCloud::kFieldsPerPoint * sweep.count);
  return cloud;
}

}  // namespace lcpr
