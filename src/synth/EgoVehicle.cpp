#include "synth/EgoVehicle.hpp"

#include <algorithm>
#include <cmath>

#include "synth/Primitive.hpp"

namespace lcpr::synth {
namespace {

Primitive bodyBox(double x0, double x1, double hy, double z0, double z1) {
  Primitive p;
  p.shape = Shape::Box;
  p.cx = 0.5 * (x0 + x1);
  p.hx = 0.5 * (x1 - x0);
  p.hy = hy;
  p.z0 = z0;
  p.z1 = z1;
  p.reflectivity = 0.3;
  return p;
}

// The roof around the LiDAR's mount and the body below it, as far as the LiDAR sees it: in real
// nuScenes sweeps the body shows within about 1.5 m of the sensor (the reference's 2 m crop
// removes it); the bonnet further ahead lies below the lowest beam's reach past the roof.
const Primitive kCabin = bodyBox(0.3, 1.6, 0.62, 0.25, 1.56);
const Primitive kBonnet = bodyBox(-0.6, 2.3, 0.87, 0.25, 1.05);

}  // namespace

bool EgoVehicle::intersect(const Ray& ego_ray, double t_max, Hit& hit) {
  bool any = false;
  for (const Primitive* p : {&kCabin, &kBonnet})
    if (p->intersect(ego_ray, 1e-6, any ? hit.t : t_max, hit)) any = true;
  return any;
}

bool EgoVehicle::near(const Vec3& p, double margin) {
  const bool inside = p.x > -0.6 && p.x < 2.3 && std::abs(p.y) < 0.87 && p.z > 0.25 && p.z < 1.56;
  return inside || std::min(kCabin.distance(p), kBonnet.distance(p)) < margin;
}

}  // namespace lcpr::synth
