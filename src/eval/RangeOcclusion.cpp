#include "eval/RangeOcclusion.hpp"

#include <algorithm>
#include <string>

#include "core/Error.hpp"

namespace lcpr {

RowRange occludedRows(int height, const RangeOcclusionSettings& settings) {
  if (settings.quarter < 0 || settings.quarter > 3) {
    throw Error("LiDAR occlusion: quarter " + std::to_string(settings.quarter) + " is not in 0..3");
  }
  if (height < 1) throw Error("LiDAR occlusion: the range image is empty");
  const int rows = std::max(1, height / 4);
  RowRange r;
  r.first = std::min(settings.quarter * rows, height - rows);
  r.last = r.first + rows;
  return r;
}

void occludeRange(RangeImage& image, const RangeOcclusionSettings& settings) {
  const RowRange r = occludedRows(image.height, settings);
  const auto begin = image.data.begin() + static_cast<std::ptrdiff_t>(r.first) * image.width;
  const auto end = image.data.begin() + static_cast<std::ptrdiff_t>(r.last) * image.width;
  std::fill(begin, end, settings.fill);
}

}  // namespace lcpr
