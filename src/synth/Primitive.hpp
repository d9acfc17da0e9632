#pragma once
#include <cmath>
#include <cstdint>

#include "synth/Hit.hpp"
#include "synth/Ray.hpp"
#include "synth/Vec3.hpp"

namespace lcpr::synth {

/// Solid shapes of the world. Everything stands upright: boxes turn about z only.
enum class Shape : std::uint8_t {
  Box,       ///< oriented box: centre (cx, cy), half extents (hx, hy) along its yawed axes, z0..z1
  Cylinder,  ///< vertical cylinder: axis through (cx, cy), `radius`, z0..z1, closed by flat caps
  Sphere,    ///< sphere: centre (cx, cy, (z0 + z1) / 2), `radius`
};

/// What a primitive is made of; the shader and the LiDAR model read it.
enum class Material : std::uint8_t {
  Facade,         ///< building: walls with windows and shop fronts (FacadeStyle), roof on top
  RoofStructure,  ///< roof-top plant, stair houses, water tanks
  ShopSign,       ///< a shop's sign board: saturated colour, lit at night
  Awning,         ///< a shop's awning
  RoadSign,       ///< a traffic sign board (retro-reflective)
  CarBody,        ///< a parked car's body
  CarCabin,       ///< a parked car's cabin (glass)
  Trunk,          ///< a tree trunk
  Foliage,        ///< a tree crown
  Pole,           ///< lamp posts, sign posts, traffic-light posts
  LampHead,       ///< a street lamp (a light source at night)
  Shelter,        ///< a bus shelter
};

/// One solid of the world. Lengths in metres, global frame (x east, y north, z up).
struct Primitive {
  Shape shape = Shape::Box;
  Material material = Material::Facade;
  std::int32_t facade = -1;             ///< index of the FacadeStyle for Material::Facade, else -1
  double cx = 0.0, cy = 0.0;            ///< centre on the ground plane
  double z0 = 0.0, z1 = 0.0;            ///< vertical extent (bottom, top)
  double hx = 0.0, hy = 0.0;            ///< box half extents along its local x and y axes
  double cos_yaw = 1.0, sin_yaw = 0.0;  ///< direction of the box's local x axis
  double radius = 0.0;                  ///< cylinder and sphere radius
  Vec3 albedo{0.5, 0.5, 0.5};           ///< linear RGB, 0..1
  double reflectivity = 0.3;            ///< LiDAR reflectivity, 0..1
  std::uint32_t seed = 0;               ///< per-object variation

  /// Half size of the primitive's footprint's bounding box, for the grid.
  double boundX() const;
  double boundY() const;

  /// The first intersection with t in (t_min, t_max): fills `hit` (t, face, point, normal, u) and
  /// returns true. A ray that starts inside the solid does not hit it.
  bool intersect(const Ray& ray, double t_min, double t_max, Hit& hit) const;

  /// Euclidean distance from p to the primitive's surface (0 on it), metres.
  double distance(const Vec3& p) const;
};

inline double Primitive::boundX() const {
  if (shape != Shape::Box) return radius;
  return std::abs(cos_yaw) * hx + std::abs(sin_yaw) * hy;
}
inline double Primitive::boundY() const {
  if (shape != Shape::Box) return radius;
  return std::abs(sin_yaw) * hx + std::abs(cos_yaw) * hy;
}

}  // namespace lcpr::synth
