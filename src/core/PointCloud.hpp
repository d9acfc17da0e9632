#pragma once
#include <cstddef>
#include <vector>

namespace lcpr {

/// A LiDAR sweep in the sensor frame, as nuScenes stores it: float32 x 5 per point,
/// (x, y, z, intensity, ring), metres for x, y, z. Point i is data[5 * i .. 5 * i + 4].
struct PointCloud {
  static constexpr std::size_t kFieldsPerPoint = 5;
  std::vector<float> data;  ///< size() * 5 floats

  std::size_t size() const { return data.size() / kFieldsPerPoint; }
  bool empty() const { return data.empty(); }
  const float* point(std::size_t i) const { return data.data() + kFieldsPerPoint * i; }
  float* point(std::size_t i) { return data.data() + kFieldsPerPoint * i; }
};

}  // namespace lcpr
