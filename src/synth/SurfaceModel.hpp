#pragma once
#include "synth/Hit.hpp"
#include "synth/SurfaceSample.hpp"
#include "synth/World.hpp"

namespace lcpr::synth {

/// The surface appearance of the world: facades (window grids by floor, frames, pilasters, string
/// courses, ground-floor shop fronts with a coloured band; lit windows at night), roofs, sign
/// boards with letter-like patterns (lit at night), striped awnings, car paint, foliage (turning
/// towards autumn colours over the year), bark, poles, lamps (lit at night) and the ground
/// (RoadIndex). Detail finer than the pixel footprint fades to its area average, so that far
/// facades do not alias.
class SurfaceModel {
 public:
  /// `autumn` in [0, 1] shifts foliage colours; `night` switches the lights on.
  SurfaceModel(const World& world, bool night, double autumn)
      : world_(world), night_(night), autumn_(autumn) {}

  /// The surface at a hit. `footprint`: metres one pixel covers there (0: exact, for the LiDAR).
  SurfaceSample at(const Hit& hit, double footprint) const;

  /// LiDAR reflectivity only (cheaper than at()).
  double reflectivity(const Hit& hit) const;

 private:
  SurfaceSample facade(const Primitive& p, const Hit& hit, double footprint) const;
  SurfaceSample shopFront(const FacadeStyle& f, const Primitive& p, double z, double u) const;
  SurfaceSample object(const Primitive& p, const Hit& hit, double footprint) const;

  const World& world_;
  bool night_;
  double autumn_;
};

}  // namespace lcpr::synth
