#pragma once
#include <cstdint>

#include "core/ImageU8.hpp"
#include "core/Pose.hpp"
#include "synth/CameraModel.hpp"
#include "synth/Headlights.hpp"
#include "synth/Shader.hpp"
#include "synth/World.hpp"

namespace lcpr::synth {

/// Renders a camera image by casting one ray through every pixel (CameraModel's convention) into
/// the world and shading the first surface it meets. Camera rays reach at most kMaxDistance.
struct CameraRenderer {
  static constexpr double kMaxDistance = 900.0;  ///< metres (the haze hides what is farther)

  /// The RGB image (camera.height x camera.width) for ego pose `ego` (ego -> global).
  /// `lights`: the ego's headlights at night, or nullptr. `noise_key` seeds the pixel noise.
  static ImageU8 render(const World& world, const Shader& shader, const CameraModel& camera, const Pose& ego,
                        const Headlights* lights, std::uint64_t noise_key);

  /// The linear radiance one pixel ray sees, before the camera's response (for tests and tools).
  static Vec3 pixelRadiance(const World& world, const Shader& shader, const CameraModel& camera,
                            const Pose& ego, const Headlights* lights, double u, double v,
                            Hit* hit_out = nullptr);
};

}  // namespace lcpr::synth
