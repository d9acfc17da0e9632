#pragma once
#include <cstddef>
#include <vector>

namespace lcpr {

/// A LiDAR range image: height x width float32, row-major; pixel (row, col) is
/// data[row * width + col], the range in metres of the closest point there, or -1 where empty.
struct RangeImage {
  int height = 0;
  int width = 0;
  std::vector<float> data;  ///< height * width values

  RangeImage() = default;
  RangeImage(int h, int w, float fill = -1.0f)
      : height(h), width(w), data(static_cast<std::size_t>(h) * w, fill) {}
  float& at(int row, int col) { return data[static_cast<std::size_t>(row) * width + col]; }
  float at(int row, int col) const { return data[static_cast<std::size_t>(row) * width + col]; }
};

}  // namespace lcpr
