#pragma once
#include <cstddef>

#include "core/PointCloud.hpp"
#include "core/RangeImage.hpp"

namespace lcpr {

/// The spherical projection of a LiDAR sweep into a range image. The defaults are the reference
/// preprocessing (docs/PROTOCOL.md "Inputs", LCPR's gen_range.py): nuScenes HDL-32E, 32 x 1056.
struct RangeProjectionSettings {
  int height = 32;                ///< image rows
  int width = 1056;               ///< image columns
  double fov_up_deg = 10.0;       ///< elevation of the top image edge, degrees
  double fov_down_deg = -30.0;    ///< elevation of the bottom image edge, degrees (< fov_up_deg)
  double min_range = 0.0;         ///< metres, exclusive: a point is kept if min_range < range
  double max_range = 80.0;        ///< metres, exclusive: ... and range < max_range
  double close_box_half = 2.0;    ///< metres: points with |x| < b AND |y| < b (sensor frame, before
                                  ///< the yaw offset) are dropped; 0 disables the box
  double yaw_offset_deg = -90.0;  ///< rotation about +z applied before projecting, degrees

  /// Throws lcpr::Error naming the field if a value is out of its domain.
  void validate() const;
};

/// What a projection produced and what it dropped. Every input point is counted exactly once:
/// points_in = projected + dropped_non_finite + dropped_close_box + dropped_out_of_range.
struct RangeProjectionResult {
  RangeImage image;                      ///< height x width, metres, -1 where no point fell
  std::size_t points_in = 0;             ///< points in the input cloud
  std::size_t projected = 0;             ///< points that reached a pixel (several may share one)
  std::size_t dropped_non_finite = 0;    ///< x, y or z was NaN or infinite (never projected)
  std::size_t dropped_close_box = 0;     ///< inside the close-point box
  std::size_t dropped_out_of_range = 0;  ///< range <= min_range or range >= max_range
};

/// Range projection with the reference's exact conventions (docs/PROTOCOL.md): rotate by the yaw
/// offset, range r = |p|, column = floor(0.5 * (1 - atan2(y, x) / pi) * W),
/// row = floor((1 - (asin(z / r) - fov_down) / (fov_up - fov_down)) * H), both clamped into the
/// image; the closest point of a pixel wins. Angles and ranges are computed in float64 as the
/// reference computes them, and the image stores float32 ranges.
class RangeProjection {
 public:
  explicit RangeProjection(const RangeProjectionSettings& settings = {});

  /// cloud: N points of float32 x 5 (x, y, z in metres; intensity and ring are ignored).
  RangeProjectionResult project(const PointCloud& cloud) const;

  const RangeProjectionSettings& settings() const { return settings_; }

 private:
  RangeProjectionSettings settings_;
  double cos_yaw_ = 1.0, sin_yaw_ = 0.0;  ///< of the yaw offset
  double fov_down_rad_ = 0.0, fov_rad_ = 0.0;
  double col_margin_ = 0.0, row_margin_ = 0.0;  ///< pixel margins that decide the exact fallback
};

}  // namespace lcpr
