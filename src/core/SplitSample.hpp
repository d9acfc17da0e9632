#pragma once
#include <cstdint>
#include <string>

namespace lcpr {

/// One keyframe as the split protocol sees it (docs/PROTOCOL.md "Data organisation").
struct SplitSample {
  std::string token;           ///< nuScenes sample token (unique)
  double x = 0.0;              ///< LIDAR_TOP ego position, global frame, metres
  double y = 0.0;              ///< LIDAR_TOP ego position, global frame, metres
  std::int64_t timestamp = 0;  ///< sample timestamp, microseconds since the epoch
};

}  // namespace lcpr
