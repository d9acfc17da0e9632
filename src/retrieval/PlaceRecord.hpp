#pragma once
#include <cstdint>
#include <string>

#include "core/PlaceXY.hpp"

namespace lcpr {

/// What a place database knows about one of its entries besides the descriptor.
struct PlaceRecord {
  std::string token;              ///< the nuScenes sample token (any 1..4096 bytes)
  PlaceXY xy;                     ///< position of the sample (LIDAR_TOP ego pose x, y), metres
  std::int64_t timestamp_us = 0;  ///< sample timestamp, microseconds (nuScenes' unit)
};

}  // namespace lcpr
