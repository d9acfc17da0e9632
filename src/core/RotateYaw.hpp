#pragma once
#include "core/PointCloud.hpp"

namespace lcpr {

/// The cloud rotated by `degrees` about +z (counter-clockwise seen from above): x' = cos * x -
/// sin * y, y' = sin * x + cos * y, z, intensity and ring unchanged. The paper's yaw-invariance
/// experiment rotates the query sweep this way before the range projection. Computed in float64,
/// stored as float32; non-finite points stay non-finite (the projection drops and counts them).
PointCloud rotateYaw(const PointCloud& cloud, double degrees);

}  // namespace lcpr
