#pragma once
#include <array>
#include <cstdint>

#include "synth/Headlights.hpp"
#include "synth/Hit.hpp"
#include "synth/Lighting.hpp"
#include "synth/Ray.hpp"
#include "synth/SurfaceModel.hpp"
#include "synth/World.hpp"

namespace lcpr::synth {

/// Turns a camera ray's hit into a colour: Lambertian surfaces lit by the sky and the sun, with
/// hard shadows if Lighting::shadows (one more ray towards the sun) (day), or by street lamps, the ego
/// vehicle's low beams (falling off with distance and outside the beam) and a faint ambient (night); emissive
/// windows, signs and lamps at night; aerial haze towards the horizon colour; a sky with a sun halo and
/// drifting clouds. Then the camera: exposure, white balance, a soft shoulder, sRGB gamma, noise.
class Shader {
 public:
  Shader(const World& world, const Lighting& lighting);

  /// Linear radiance along `ray` given its hit (or sky if !hit.valid()). `footprint`: metres
  /// a pixel covers at the hit. `lights`: the ego's headlights, or nullptr.
  Vec3 radiance(const Ray& ray, const Hit& hit, double footprint, const Headlights* lights) const;

  /// Radiance of the sky in direction `dir` (unit).
  Vec3 sky(const Vec3& dir) const;

  /// The camera's response before noise: linear radiance -> 8-bit sRGB levels (0..255, not rounded).
  std::array<double, 3> toLevels(const Vec3& radiance) const;

  /// The final pixel: toLevels plus deterministic noise keyed by `noise_key`, rounded and clamped.
  std::array<std::uint8_t, 3> toPixel(const Vec3& radiance, std::uint64_t noise_key) const;

  const Lighting& lighting() const { return lighting_; }
  const SurfaceModel& surfaces() const { return surfaces_; }

 private:
  Vec3 irradiance(const Vec3& p, const Vec3& n, const Headlights* lights) const;
  double curve(double x) const;  // exposure-scaled linear -> 0..255 levels

  const World& world_;
  Lighting lighting_;
  SurfaceModel surfaces_;
  std::array<float, 4097> gamma_lut_{};  // 8-bit levels of exposure-scaled radiance 4 (i / 4096)^2
};

}  // namespace lcpr::synth
