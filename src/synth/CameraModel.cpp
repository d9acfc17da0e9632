#include "synth/CameraModel.hpp"

#include <cmath>

namespace lcpr::synth {

CameraModel CameraModel::make(const std::string& channel, const Vec3& translation, double yaw_deg,
                              double pitch_deg, double fov_deg, int width, int height, double cx_shift) {
  constexpr double kDeg = 3.141592653589793 / 180.0;
  const double yaw = yaw_deg * kDeg, pitch = pitch_deg * kDeg;
  // Columns of camera -> ego: the images of the camera's x (right), y (down), z (optical axis).
  const Vec3 zc{std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), -std::sin(pitch)};
  const Vec3 xc{std::sin(yaw), -std::cos(yaw), 0.0};
  const Vec3 yc = zc.cross(xc);
  const Mat3 m{xc.x, yc.x, zc.x, xc.y, yc.y, zc.y, xc.z, yc.z, zc.z};
  CameraModel cam;
  cam.channel = channel;
  cam.to_ego.translation = {translation.x, translation.y, translation.z};
  cam.to_ego.rotation = quaternionFromMatrix(m);
  cam.width = width;
  cam.height = height;
  cam.fx = cam.fy = 0.5 * width / std::tan(0.5 * fov_deg * kDeg);
  cam.cx = 0.5 * (width - 1) + cx_shift;
  cam.cy = 0.5 * (height - 1);
  return cam;
}

Ray CameraModel::ray(double u, double v, const Pose& ego) const {
  const Mat3 r = multiply(ego.matrix(), to_ego.matrix());
  const Vec3 origin = apply(ego, Vec3{to_ego.translation[0], to_ego.translation[1], to_ego.translation[2]});
  return {origin, rotate(r, directionCamera(u, v))};
}

bool CameraModel::project(const Vec3& global, const Pose& ego, double& u, double& v) const {
  const Vec3 te{ego.translation[0], ego.translation[1], ego.translation[2]};
  const Vec3 in_ego = rotateTransposed(ego.matrix(), global - te);
  const Vec3 tc{to_ego.translation[0], to_ego.translation[1], to_ego.translation[2]};
  const Vec3 in_cam = rotateTransposed(to_ego.matrix(), in_ego - tc);
  if (in_cam.z <= 1e-9) return false;
  u = fx * in_cam.x / in_cam.z + cx;
  v = fy * in_cam.y / in_cam.z + cy;
  return true;
}

}  // namespace lcpr::synth
