#include "synth/CameraRenderer.hpp"

#include <algorithm>
#include <cmath>

#include "synth/Hash.hpp"
#include "synth/Rigid.hpp"

namespace lcpr::synth {
namespace {

// Metres one pixel covers at the hit: the distance over the focal length, stretched at grazing
// incidence.
double footprint(const CameraModel& camera, const Ray& ray, const Hit& hit, double cos_axis) {
  if (!hit.valid()) return 0.0;
  const double slant = std::max(std::abs(hit.normal.dot(ray.dir)), 0.2);
  return hit.t / (camera.fx * cos_axis * slant);
}

}  // namespace

Vec3 CameraRenderer::pixelRadiance(const World& world, const Shader& shader, const CameraModel& camera,
                                   const Pose& ego, const Headlights* lights, double u, double v,
                                   Hit* hit_out) {
  const Ray ray = camera.ray(u, v, ego);
  const double cos_axis = camera.directionCamera(u, v).z;
  Hit hit;
  if (!world.intersect(ray, kMaxDistance, hit)) hit = Hit{};
  if (hit_out != nullptr) *hit_out = hit;
  return shader.radiance(ray, hit, footprint(camera, ray, hit, cos_axis), lights);
}

ImageU8 CameraRenderer::render(const World& world, const Shader& shader, const CameraModel& camera,
                               const Pose& ego, const Headlights* lights, std::uint64_t noise_key) {
  ImageU8 image(camera.height, camera.width, 3);
  const Mat3 r = multiply(ego.matrix(), camera.to_ego.matrix());
  const Vec3 origin = apply(
      ego, Vec3{camera.to_ego.translation[0], camera.to_ego.translation[1], camera.to_ego.translation[2]});
  const double inv_fx = 1.0 / camera.fx, inv_fy = 1.0 / camera.fy;
  for (int v = 0; v < camera.height; ++v) {
    const double y = (v - camera.cy) * inv_fy;
    for (int u = 0; u < camera.width; ++u) {
      const double x = (u - camera.cx) * inv_fx;
      const double inv_norm = 1.0 / std::sqrt(x * x + y * y + 1.0);
      const Ray ray{origin, rotate(r, Vec3{x * inv_norm, y * inv_norm, inv_norm})};
      Hit hit;
      if (!world.intersect(ray, kMaxDistance, hit)) hit = Hit{};
      const Vec3 radiance = shader.radiance(ray, hit, footprint(camera, ray, hit, inv_norm), lights);
      const auto px =
          shader.toPixel(radiance, hashOf(noise_key, static_cast<std::uint64_t>(v) * camera.width + u));
      std::uint8_t* dst = image.pixel(v, u);
      dst[0] = px[0];
      dst[1] = px[1];
      dst[2] = px[2];
    }
  }
  return image;
}

}  // namespace lcpr::synth
