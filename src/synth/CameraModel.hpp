#pragma once
#include <array>
#include <string>

#include "core/Pose.hpp"
#include "synth/Ray.hpp"
#include "synth/Rigid.hpp"

namespace lcpr::synth {

/// A pinhole camera as nuScenes describes it: calibrated_sensor gives the camera-to-ego pose (the
/// camera frame is x right, y down, z along the optical axis) and camera_intrinsic the 3 x 3
/// matrix K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]. A camera-frame point (x, y, z), z > 0,
/// lands at image point (fx x / z + cx, fy y / z + cy); pixel (column i, row j) shows the ray
/// through image point (i, j) (pixel centres at integer coordinates, as OpenCV and the nuScenes
/// devkit's projections use).
struct CameraModel {
  std::string channel;                            ///< CAM_FRONT, ...
  Pose to_ego;                                    ///< camera -> ego
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  ///< pixels
  int width = 0, height = 0;                      ///< pixels

  /// A camera at `translation` (ego frame, metres) looking along `yaw_deg` (0 forward, +90 left)
  /// tilted down by `pitch_deg`, with a horizontal field of view `fov_deg` across the width and
  /// the principal point `cx_shift` pixels right of the image centre.
  static CameraModel make(const std::string& channel, const Vec3& translation, double yaw_deg,
                          double pitch_deg, double fov_deg, int width, int height, double cx_shift = 0.0);

  /// The 3 x 3 intrinsic matrix, row-major rows as nuScenes writes them.
  std::array<std::array<double, 3>, 3> intrinsic() const {
    return {{{fx, 0.0, cx}, {0.0, fy, cy}, {0.0, 0.0, 1.0}}};
  }

  /// Unit direction in the camera frame of the ray through image point (u, v).
  Vec3 directionCamera(double u, double v) const {
    return Vec3{(u - cx) / fx, (v - cy) / fy, 1.0}.normalized();
  }

  /// The global-frame ray through image point (u, v) for the ego pose `ego` (ego -> global).
  Ray ray(double u, double v, const Pose& ego) const;

  /// Projects a global point for ego pose `ego`; false if it is behind the camera.
  bool project(const Vec3& global, const Pose& ego, double& u, double& v) const;
};

}  // namespace lcpr::synth
