#include "synth/Primitive.hpp"

#include <algorithm>

namespace lcpr::synth {
namespace {

constexpr double kInf = 1e300;

// Slab test of one axis: narrows [t_near, t_far]; `axis_near` records which slab was entered last.
inline bool slab(double o, double d, double lo, double hi, double& t_near, double& t_far, int& entered,
                 int face_lo, int face_hi) {
  if (std::abs(d) < 1e-12) return o >= lo && o <= hi;
  const double inv = 1.0 / d;
  double t0 = (lo - o) * inv, t1 = (hi - o) * inv;
  int f = face_lo;
  if (t0 > t1) {
    std::swap(t0, t1);
    f = face_hi;
  }
  if (t0 > t_near) {
    t_near = t0;
    entered = f;
  }
  t_far = std::min(t_far, t1);
  return t_near <= t_far;
}

bool intersectBox(const Primitive& b, const Ray& ray, double t_min, double t_max, Hit& hit) {
  const double px = ray.origin.x - b.cx, py = ray.origin.y - b.cy;
  const double c = b.cos_yaw, s = b.sin_yaw;
  const double ox = c * px + s * py, oy = -s * px + c * py;
  const double dx = c * ray.dir.x + s * ray.dir.y, dy = -s * ray.dir.x + c * ray.dir.y;
  double t_near = -kInf, t_far = kInf;
  int face = -1;
  // Entering through the low side of an axis means the outward normal is negative: face_lo is
  // the face crossed when d > 0.
  if (!slab(ox, dx, -b.hx, b.hx, t_near, t_far, face, 1, 0)) return false;
  if (!slab(oy, dy, -b.hy, b.hy, t_near, t_far, face, 3, 2)) return false;
  if (!slab(ray.origin.z, ray.dir.z, b.z0, b.z1, t_near, t_far, face, 5, 4)) return false;
  if (t_near <= t_min || t_near >= t_max || face < 0) return false;
  hit.t = t_near;
  hit.face = face;
  hit.point = ray.at(t_near);
  const double lx = ox + dx * t_near, ly = oy + dy * t_near;
  switch (face) {
    case 0:
      hit.normal = {c, s, 0};
      hit.u = b.hy + ly;
      break;
    case 1:
      hit.normal = {-c, -s, 0};
      hit.u = b.hy - ly;
      break;
    case 2:
      hit.normal = {-s, c, 0};
      hit.u = b.hx - lx;
      break;
    case 3:
      hit.normal = {s, -c, 0};
      hit.u = b.hx + lx;
      break;
    case 4:
      hit.normal = {0, 0, 1};
      hit.u = b.hx + lx;
      break;
    default:
      hit.normal = {0, 0, -1};
      hit.u = b.hx + lx;
      break;
  }
  return true;
}

bool intersectCylinder(const Primitive& cyl, const Ray& ray, double t_min, double t_max, Hit& hit) {
  const double ox = ray.origin.x - cyl.cx, oy = ray.origin.y - cyl.cy;
  const double dx = ray.dir.x, dy = ray.dir.y;
  const double a = dx * dx + dy * dy;
  const double r2 = cyl.radius * cyl.radius;
  double best = kInf;
  int face = -1;
  if (a > 1e-18) {
    const double b = ox * dx + oy * dy, c = ox * ox + oy * oy - r2;
    const double disc = b * b - a * c;
    if (disc >= 0.0 && c > 0.0) {  // c <= 0: the origin is inside the infinite cylinder
      const double t = (-b - std::sqrt(disc)) / a;
      const double z = ray.origin.z + ray.dir.z * t;
      if (t > t_min && t < t_max && z >= cyl.z0 && z <= cyl.z1) {
        best = t;
        face = 0;
      }
    }
  }
  // Caps.
  if (std::abs(ray.dir.z) > 1e-12) {
    const double zc = ray.dir.z < 0.0 ? cyl.z1 : cyl.z0;
    const bool outside = ray.dir.z < 0.0 ? ray.origin.z > cyl.z1 : ray.origin.z < cyl.z0;
    if (outside) {
      const double t = (zc - ray.origin.z) / ray.dir.z;
      const double x = ox + dx * t, y = oy + dy * t;
      if (t > t_min && t < t_max && t < best && x * x + y * y <= r2) {
        best = t;
        face = ray.dir.z < 0.0 ? 4 : 5;
      }
    }
  }
  if (face < 0) return false;
  hit.t = best;
  hit.face = face;
  hit.point = ray.at(best);
  if (face == 0) {
    hit.normal = Vec3{hit.point.x - cyl.cx, hit.point.y - cyl.cy, 0.0}.normalized();
    hit.u = (std::atan2(hit.normal.y, hit.normal.x) + 3.141592653589793) * cyl.radius;
  } else {
    hit.normal = {0, 0, face == 4 ? 1.0 : -1.0};
    hit.u = 0.0;
  }
  return true;
}

bool intersectSphere(const Primitive& sp, const Ray& ray, double t_min, double t_max, Hit& hit) {
  const Vec3 centre{sp.cx, sp.cy, 0.5 * (sp.z0 + sp.z1)};
  const Vec3 oc = ray.origin - centre;
  const double b = oc.dot(ray.dir), c = oc.dot(oc) - sp.radius * sp.radius;
  if (c <= 0.0) return false;
  const double disc = b * b - c;
  if (disc < 0.0) return false;
  const double t = -b - std::sqrt(disc);
  if (t <= t_min || t >= t_max) return false;
  hit.t = t;
  hit.face = 0;
  hit.point = ray.at(t);
  hit.normal = (hit.point - centre) / sp.radius;
  hit.u = 0.0;
  return true;
}

}  // namespace

bool Primitive::intersect(const Ray& ray, double t_min, double t_max, Hit& hit) const {
  switch (shape) {
    case Shape::Box:
      return intersectBox(*this, ray, t_min, t_max, hit);
    case Shape::Cylinder:
      return intersectCylinder(*this, ray, t_min, t_max, hit);
    case Shape::Sphere:
      return intersectSphere(*this, ray, t_min, t_max, hit);
  }
  return false;
}

double Primitive::distance(const Vec3& p) const {
  const double px = p.x - cx, py = p.y - cy;
  switch (shape) {
    case Shape::Box: {
      const double lx = cos_yaw * px + sin_yaw * py, ly = -sin_yaw * px + cos_yaw * py;
      const double zc = 0.5 * (z0 + z1), hz = 0.5 * (z1 - z0);
      const double qx = std::abs(lx) - hx, qy = std::abs(ly) - hy, qz = std::abs(p.z - zc) - hz;
      const double outside = Vec3{std::max(qx, 0.0), std::max(qy, 0.0), std::max(qz, 0.0)}.norm();
      return outside > 0.0 ? outside : -std::max(qx, std::max(qy, qz));
    }
    case Shape::Cylinder: {
      const double qr = std::sqrt(px * px + py * py) - radius;
      const double zc = 0.5 * (z0 + z1), hz = 0.5 * (z1 - z0);
      const double qz = std::abs(p.z - zc) - hz;
      const double outside = std::hypot(std::max(qr, 0.0), std::max(qz, 0.0));
      return outside > 0.0 ? outside : -std::max(qr, qz);
    }
    case Shape::Sphere: {
      const double d = Vec3{px, py, p.z - 0.5 * (z0 + z1)}.norm() - radius;
      return std::abs(d);
    }
  }
  return kInf;
}

}  // namespace lcpr::synth
