#include "synth/SurfaceModel.hpp"

#include <algorithm>
#include <cmath>

#include "synth/Hash.hpp"

namespace lcpr::synth {
namespace {

const Vec3 kWarmLight{1.0, 0.78, 0.45};
const Vec3 kAutumn{0.32, 0.17, 0.04};
const Vec3 kLetterLight{0.85, 0.85, 0.8};
const Vec3 kLetterDark{0.03, 0.03, 0.03};

std::uint64_t cellHash(std::uint64_t seed, const Vec3& p, double scale) {
  const auto ix = static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(p.x / scale)));
  const auto iy = static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(p.y / scale)));
  const auto iz = static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(p.z / scale)));
  return hashOf(seed, ix, iy, iz);
}

// Value noise in [-1, 1] on a cubic lattice of `scale` metres, faded where pixels are larger.
double noise3(std::uint64_t seed, const Vec3& p, double scale, double footprint) {
  const double fade = std::clamp(1.0 - footprint / scale, 0.0, 1.0);
  if (fade <= 0.0) return 0.0;
  return (2.0 * unitFromHash(cellHash(seed, p, scale)) - 1.0) * fade;
}

// Weight of the area average against the detailed pattern: 0 while a pixel is under a quarter
// of the pattern's period, 1 from half of it.
double averageWeight(double footprint, double period) {
  return std::clamp((footprint - 0.25 * period) / (0.25 * period), 0.0, 1.0);
}

}  // namespace

SurfaceSample SurfaceModel::at(const Hit& hit, double footprint) const {
  if (hit.primitive == Hit::kGround) {
    const GroundSample g = world_.ground().at(hit.point.x, hit.point.y, footprint);
    return {g.albedo, {}, g.reflectivity};
  }
  const Primitive& p = world_.primitives()[hit.primitive];
  if (p.material == Material::Facade) return facade(p, hit, footprint);
  return object(p, hit, footprint);
}

double SurfaceModel::reflectivity(const Hit& hit) const {
  if (hit.primitive == Hit::kGround) return world_.ground().at(hit.point.x, hit.point.y, 0.0).reflectivity;
  const Primitive& p = world_.primitives()[hit.primitive];
  if (p.material == Material::Facade) return facade(p, hit, 0.0).reflectivity;
  return p.reflectivity;
}

SurfaceSample SurfaceModel::facade(const Primitive& p, const Hit& hit, double footprint) const {
  const FacadeStyle& f = world_.facades()[p.facade];
  SurfaceSample s;
  s.reflectivity = p.reflectivity;
  if (hit.face == 4) {
    s.albedo = f.roof * (1.0 + 0.08 * noise3(f.seed, hit.point, 0.7, footprint));
    return s;
  }
  if (hit.face == 5) {
    s.albedo = f.wall * 0.5;
    return s;
  }
  const double z = hit.point.z, u = hit.u;
  if (f.shop_height > 0.0 && z < f.shop_height) return shopFront(f, p, z, u);
  const double fh = f.floor_height, sp = f.window_spacing, ww = f.window_width;
  const double level = std::floor(z / fh), vz = z - level * fh;
  const double col = std::floor(u / sp), cu = u - col * sp - 0.5 * sp;
  const double sill = (1.0 - f.window_fill) * fh * 0.6, top = sill + f.window_fill * fh;
  // The detailed pattern.
  Vec3 albedo = f.wall, emission{};
  double refl = p.reflectivity;
  const bool in_window = std::abs(cu) < 0.5 * ww && vz > sill && vz < top;
  if (in_window) {
    const bool frame = std::abs(cu) > 0.5 * ww - 0.08 || vz < sill + 0.08 || vz > top - 0.08;
    const std::uint64_t h = hashOf(f.seed, static_cast<std::uint64_t>(level), static_cast<std::uint64_t>(col),
                                   static_cast<std::uint64_t>(hit.face));
    if (frame) {
      albedo = f.trim;
    } else {
      albedo = f.glass * (0.6 + 0.9 * unitFromHash(h));
      refl = 0.08;
      if (night_ && unitFromHash(mix64(h)) < f.lit_fraction)
        emission = kWarmLight * (0.12 + 0.3 * unitFromHash(mix64(h + 1)));
    }
  } else if (f.columns && std::abs(cu) > 0.5 * sp - 0.25) {
    albedo = f.trim;
  } else if (vz < 0.15) {
    albedo = f.trim * 1.1;
  } else {
    albedo = f.wall * (1.0 + 0.05 * noise3(f.seed, hit.point, 0.5, footprint));
  }
  // Blend towards the area average where a pixel covers several windows.
  const double w = averageWeight(footprint, std::min(sp, fh));
  if (w > 0.0) {
    const double a = (ww / sp) * f.window_fill;
    const Vec3 avg = f.wall * (1.0 - a) + f.glass * (1.05 * a);
    const Vec3 avg_emission = night_ ? kWarmLight * (0.27 * f.lit_fraction * a) : Vec3{};
    albedo = lerp(albedo, avg, w);
    emission = lerp(emission, avg_emission, w);
  }
  s.albedo = albedo;
  s.emission = emission;
  s.reflectivity = refl;
  return s;
}

SurfaceSample SurfaceModel::shopFront(const FacadeStyle& f, const Primitive& p, double z, double u) const {
  SurfaceSample s;
  s.reflectivity = p.reflectivity;
  if (z >= f.shop_height - 1.0) {  // the coloured band above the windows
    s.albedo = f.shop;
    if (night_) s.emission = f.shop * 0.25;
    return s;
  }
  if (std::fmod(u, 4.5) < 0.45 || z < 0.4) {  // pillars every 4.5 m and the base
    s.albedo = f.trim;
    return s;
  }
  s.albedo = f.glass * 1.6 + Vec3{0.02, 0.02, 0.02};
  s.reflectivity = 0.1;
  if (night_ && unitFromHash(hashOf(f.seed, 0x5409ull)) < 0.7) s.emission = kWarmLight * 0.25;
  return s;
}

SurfaceSample SurfaceModel::object(const Primitive& p, const Hit& hit, double footprint) const {
  SurfaceSample s;
  s.albedo = p.albedo;
  s.reflectivity = p.reflectivity;
  const double height = std::max(p.z1 - p.z0, 1e-6);
  switch (p.material) {
    case Material::ShopSign: {
      // Letters across the middle of the board's two large faces.
      const bool large = hit.face == 2 || hit.face == 3;
      const double zr = (hit.point.z - p.z0) / height;
      if (large && zr > 0.25 && zr < 0.75 && averageWeight(footprint, 0.45) < 0.5) {
        const double cell = std::floor(hit.u / 0.45), frac = hit.u / 0.45 - cell;
        const std::uint64_t h = hashOf(p.seed, static_cast<std::uint64_t>(cell));
        if (unitFromHash(h) < 0.7 && std::abs(frac - 0.5) < 0.35)
          s.albedo = p.albedo.x + p.albedo.y + p.albedo.z > 1.6 ? kLetterDark : kLetterLight;
      }
      if (night_) s.emission = s.albedo * 0.6;
      break;
    }
    case Material::RoadSign: {
      const bool face = hit.face == 0 || hit.face == 1;
      const double zr = (hit.point.z - p.z0) / height;
      if (face && (hit.u < 0.06 || hit.u > 2.0 * p.hy - 0.06 || zr < 0.08 || zr > 0.92))
        s.albedo = {0.8, 0.8, 0.78};
      break;
    }
    case Material::Awning:
      if (static_cast<std::int64_t>(std::floor(hit.u / 0.4)) % 2 == 0) s.albedo = {0.75, 0.72, 0.65};
      break;
    case Material::Foliage: {
      const double n = noise3(p.seed, hit.point, 0.35, footprint);
      const double turn = std::clamp(autumn_ * (0.4 + unitFromHash(mix64(p.seed))), 0.0, 1.0);
      s.albedo = lerp(p.albedo, kAutumn, turn) * (1.0 + 0.3 * n);
      break;
    }
    case Material::LampHead:
      if (hit.face == 5 && night_) s.emission = Vec3{1.0, 0.85, 0.6} * 3.0;
      break;
    case Material::RoofStructure:
    case Material::Trunk:
      s.albedo = p.albedo * (1.0 + 0.1 * noise3(p.seed, hit.point, 0.3, footprint));
      break;
    default:
      break;
  }
  return s;
}

}  // namespace lcpr::synth
