#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include "synth/CityStyle.hpp"
#include "synth/FacadeStyle.hpp"
#include "synth/Hit.hpp"
#include "synth/LampLight.hpp"
#include "synth/Primitive.hpp"
#include "synth/PrimitiveGrid.hpp"
#include "synth/Ray.hpp"
#include "synth/RoadIndex.hpp"
#include "synth/StreetNetwork.hpp"

namespace lcpr::synth {

/// One city on one day, ready for ray casting: the flat ground (z = 0, with roads, markings,
/// sidewalks and lots from RoadIndex) and the solids standing on it (buildings, trees, poles,
/// signs, parked cars), indexed by a PrimitiveGrid. The global frame is x east, y north, z up, in
/// metres; the city covers [0, size]^2. Both sensors cast their rays into the same World, and
/// the tests query it to check that points and pixels land on its surfaces. Immutable after
/// construction and safe to share between threads. Not copyable or movable (the grid refers to
/// the primitives); hold it by pointer.
class World {
 public:
  World(const CityStyle& style, std::uint64_t seed, const StreetNetwork& network,
        std::vector<Primitive> primitives, std::vector<FacadeStyle> facades, std::vector<LampLight> lamps);
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// The closest surface (primitive or ground) along the ray with 0 < t < t_max; false for sky.
  bool intersect(const Ray& ray, double t_max, Hit& hit) const;

  /// Distance from p to the closest surface (ground plane included), metres, searching
  /// primitives within `search` metres; capped at `search` beyond that (if the ground is farther).
  double distanceToSurface(const Vec3& p, double search = 2.0) const;

  /// Calls f(const LampLight&) for every street lamp within 16 m of p (and some farther ones).
  template <typename F>
  void forEachLampNear(const Vec3& p, F&& f) const {
    const int i = static_cast<int>(std::floor(p.x / kLampCell)),
              j = static_cast<int>(std::floor(p.y / kLampCell));
    for (int jj = j - 1; jj <= j + 1; ++jj)
      for (int ii = i - 1; ii <= i + 1; ++ii) {
        if (ii < 0 || jj < 0 || ii >= lamp_n_ || jj >= lamp_n_) continue;
        for (int k : lamp_cells_[static_cast<std::size_t>(jj) * lamp_n_ + ii]) f(lamps_[k]);
      }
  }

  const RoadIndex& ground() const { return ground_; }
  const StreetNetwork& network() const { return ground_.network(); }
  const CityStyle& style() const { return style_; }
  std::uint64_t seed() const { return seed_; }
  double size() const { return style_.size; }
  const std::vector<Primitive>& primitives() const { return prims_; }
  const std::vector<FacadeStyle>& facades() const { return facades_; }
  const std::vector<LampLight>& lamps() const { return lamps_; }
  /// Tallest primitive top, metres.
  double maxHeight() const { return grid_.maxHeight(); }

 private:
  static constexpr double kLampCell = 16.0;
  CityStyle style_;
  std::uint64_t seed_;
  RoadIndex ground_;
  std::vector<Primitive> prims_;
  std::vector<FacadeStyle> facades_;
  std::vector<LampLight> lamps_;
  PrimitiveGrid grid_;
  int lamp_n_ = 0;
  std::vector<std::vector<int>> lamp_cells_;
};

}  // namespace lcpr::synth
