#include "synth/World.hpp"

#include <algorithm>

namespace lcpr::synth {

World::World(const CityStyle& style, std::uint64_t seed, const StreetNetwork& network,
             std::vector<Primitive> primitives, std::vector<FacadeStyle> facades,
             std::vector<LampLight> lamps)
    : style_(style),
      seed_(seed),
      ground_(network, style, seed),
      prims_(std::move(primitives)),
      facades_(std::move(facades)),
      lamps_(std::move(lamps)),
      grid_(prims_, style.size) {
  lamp_n_ = static_cast<int>(std::ceil(style.size / kLampCell));
  lamp_cells_.assign(static_cast<std::size_t>(lamp_n_) * lamp_n_, {});
  for (int k = 0; k < static_cast<int>(lamps_.size()); ++k) {
    const int i = std::clamp(static_cast<int>(lamps_[k].position.x / kLampCell), 0, lamp_n_ - 1);
    const int j = std::clamp(static_cast<int>(lamps_[k].position.y / kLampCell), 0, lamp_n_ - 1);
    lamp_cells_[static_cast<std::size_t>(j) * lamp_n_ + i].push_back(k);
  }
}

bool World::intersect(const Ray& ray, double t_max, Hit& hit) const {
  double t_ground = 1e300;
  if (ray.dir.z < 0.0 && ray.origin.z > 0.0) t_ground = -ray.origin.z / ray.dir.z;
  const double t_end = std::min(t_max, t_ground);
  if (grid_.intersect(ray, 1e-6, t_end, hit)) return true;
  if (t_ground >= t_max) return false;
  hit = Hit{};
  hit.t = t_ground;
  hit.primitive = Hit::kGround;
  hit.face = 4;
  hit.point = ray.at(t_ground);
  hit.point.z = 0.0;
  hit.normal = {0.0, 0.0, 1.0};
  return true;
}

double World::distanceToSurface(const Vec3& p, double search) const {
  double best = std::min(std::abs(p.z), search);
  grid_.forEachNear(p.x, p.y, search, [&](int k) { best = std::min(best, prims_[k].distance(p)); });
  return best;
}

}  // namespace lcpr::synth
