#include "core/RotateYaw.hpp"

#include <cmath>

#include "core/Error.hpp"

namespace lcpr {

PointCloud rotateYaw(const PointCloud& cloud, double degrees) {
  if (!std::isfinite(degrees)) throw Error("rotateYaw: the angle must be finite");
  const double yaw = degrees * 3.141592653589793 / 180.0;
  const double c = std::cos(yaw), s = std::sin(yaw);
  PointCloud out = cloud;
  for (std::size_t i = 0; i < out.size(); ++i) {
    float* p = out.point(i);
    const double x = p[0], y = p[1];
    p[0] = static_cast<float>(c * x - s * y);
    p[1] = static_cast<float>(s * x + c * y);
  }
  return out;
}

}  // namespace lcpr
