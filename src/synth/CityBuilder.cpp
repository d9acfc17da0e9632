#include "synth/CityBuilder.hpp"

#include <algorithm>
#include <cmath>

#include "synth/Rng.hpp"
#include "synth/RoadIndex.hpp"

namespace lcpr::synth {
namespace {

constexpr double kPi = 3.141592653589793;

// Saturated colours of sign boards, awnings and shop fronts.
const Vec3 kSignColours[] = {{0.80, 0.04, 0.04}, {0.90, 0.65, 0.03}, {0.04, 0.18, 0.75}, {0.04, 0.55, 0.12},
                             {0.85, 0.30, 0.02}, {0.65, 0.05, 0.50}, {0.85, 0.85, 0.82}, {0.05, 0.50, 0.60}};
const Vec3 kCarColours[] = {{0.80, 0.80, 0.80}, {0.03, 0.03, 0.03}, {0.45, 0.46, 0.48}, {0.55, 0.04, 0.03},
                            {0.05, 0.12, 0.40}, {0.20, 0.20, 0.21}, {0.05, 0.22, 0.10}, {0.70, 0.60, 0.40}};

// An upright rectangle on the ground: centre, unit local x axis, half extents.
struct Rect {
  Vec2 c, ax;
  double hx, hy;
  Vec2 ay() const { return ax.left(); }
};

// A 1 m raster of what is taken (streets, solids), for placing solids apart.
class Occupancy {
 public:
  explicit Occupancy(double size)
      : n_(static_cast<int>(std::ceil(size))), cells_(static_cast<std::size_t>(n_) * n_, 0) {}

  void blockStreets(const RoadIndex& roads, double margin) {
    for (int j = 0; j < n_; ++j)
      for (int i = 0; i < n_; ++i)
        if (roads.onStreet(i + 0.5, j + 0.5, margin)) cells_[static_cast<std::size_t>(j) * n_ + i] = 1;
  }
  bool taken(double x, double y) const {
    const int i = static_cast<int>(std::floor(x)), j = static_cast<int>(std::floor(y));
    return i < 0 || j < 0 || i >= n_ || j >= n_ || cells_[static_cast<std::size_t>(j) * n_ + i] != 0;
  }
  bool free(const Rect& r) const {
    return visit(r, [&](std::size_t c) { return cells_[c] == 0; });
  }
  void mark(const Rect& r) {
    visit(r, [&](std::size_t c) {
      cells_[c] = 1;
      return true;
    });
  }

 private:
  // Calls f(cell) for every cell whose centre is inside r; false if f says so or r leaves the raster.
  template <typename F>
  bool visit(const Rect& r, F&& f) const {
    const double ex = std::abs(r.ax.x) * r.hx + std::abs(r.ax.y) * r.hy;
    const double ey = std::abs(r.ax.y) * r.hx + std::abs(r.ax.x) * r.hy;
    const int i0 = static_cast<int>(std::floor(r.c.x - ex)), i1 = static_cast<int>(std::floor(r.c.x + ex));
    const int j0 = static_cast<int>(std::floor(r.c.y - ey)), j1 = static_cast<int>(std::floor(r.c.y + ey));
    if (i0 < 1 || j0 < 1 || i1 >= n_ - 1 || j1 >= n_ - 1) return false;
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const Vec2 q = Vec2{i + 0.5, j + 0.5} - r.c;
        if (std::abs(q.dot(r.ax)) > r.hx || std::abs(q.dot(r.ay())) > r.hy) continue;
        if (!f(static_cast<std::size_t>(j) * n_ + i)) return false;
      }
    return true;
  }
  int n_;
  std::vector<std::uint8_t> cells_;
};

Primitive box(const Rect& r, double z0, double z1, Material m, Vec3 albedo, double refl, std::uint32_t seed) {
  Primitive p;
  p.shape = Shape::Box;
  p.material = m;
  p.cx = r.c.x;
  p.cy = r.c.y;
  p.hx = r.hx;
  p.hy = r.hy;
  p.cos_yaw = r.ax.x;
  p.sin_yaw = r.ax.y;
  p.z0 = z0;
  p.z1 = z1;
  p.albedo = albedo;
  p.reflectivity = refl;
  p.seed = seed;
  return p;
}

Primitive cylinder(Vec2 c, double radius, double z0, double z1, Material m, Vec3 albedo, double refl) {
  Primitive p;
  p.shape = Shape::Cylinder;
  p.material = m;
  p.cx = c.x;
  p.cy = c.y;
  p.radius = radius;
  p.z0 = z0;
  p.z1 = z1;
  p.albedo = albedo;
  p.reflectivity = refl;
  return p;
}

Primitive sphere(Vec2 c, double zc, double radius, Material m, Vec3 albedo, double refl, std::uint32_t seed) {
  Primitive p;
  p.shape = Shape::Sphere;
  p.material = m;
  p.cx = c.x;
  p.cy = c.y;
  p.radius = radius;
  p.z0 = zc - radius;
  p.z1 = zc + radius;
  p.albedo = albedo;
  p.reflectivity = refl;
  p.seed = seed;
  return p;
}

Vec3 jitter(const Vec3& c, Rng& rng, double spread) {
  const double b = rng.uniform(1.0 - spread, 1.0 + spread);
  return Vec3{c.x * rng.uniform(0.92, 1.08), c.y * rng.uniform(0.92, 1.08), c.z * rng.uniform(0.92, 1.08)} *
         b;
}

// Lays out one city. Members are the state shared by the placement passes.
class Builder {
 public:
  Builder(const CityStyle& style, std::uint64_t seed, CityLayout& out)
      : style_(style),
        rng_(hashOf(seed, 0xB111Dull)),
        out_(out),
        roads_(out.network, style, seed),
        occ_(style.size) {
    occ_.blockStreets(roads_, 0.3);
  }

  void run() {
    streetFurniture();
    frontageBuildings();
    interiorBuildings();
    parkTrees();
    trafficLights();
  }

 private:
  double sampleFloors(Vec2 p) {
    const Vec2 centre{0.5 * style_.size, 0.5 * style_.size};
    const double rel = std::min(1.0, (p - centre).norm() / (0.5 * style_.size));
    const double boost = 1.0 + (style_.centre_boost - 1.0) * std::pow(1.0 - rel, 1.5);
    const double f = style_.floors_median * std::exp(0.55 * rng_.normal()) * boost;
    return std::round(std::clamp(f, style_.floors_min, style_.floors_max));
  }

  int makeFacade(bool shop, bool curtain) {
    FacadeStyle f;
    f.wall = jitter(style_.wall_palette[rng_.integer(0, 5)], rng_, 0.15);
    f.trim = rng_.chance(0.3) ? Vec3{0.65, 0.64, 0.6} : f.wall * 0.55;
    f.glass = jitter(style_.glass, rng_, 0.25);
    f.roof = jitter(style_.roof_palette[rng_.integer(0, 2)], rng_, 0.15);
    f.shop = kSignColours[rng_.integer(0, 7)];
    f.floor_height = rng_.uniform(3.0, 3.8);
    f.window_width = rng_.uniform(0.9, 2.0);
    f.window_spacing = f.window_width + rng_.uniform(0.8, 2.2);
    f.window_fill = rng_.uniform(0.4, 0.65);
    f.columns = rng_.chance(0.3);
    f.lit_fraction = rng_.uniform(0.12, 0.5);
    if (curtain) {
      f.window_spacing = rng_.uniform(1.4, 2.0);
      f.window_width = f.window_spacing - 0.15;
      f.window_fill = 0.8;
      f.columns = false;
    }
    if (shop) f.shop_height = rng_.uniform(3.6, 4.6);
    f.seed = static_cast<std::uint32_t>(rng_.next());
    out_.facades.push_back(f);
    return static_cast<int>(out_.facades.size()) - 1;
  }

  void addFacadeBox(const Rect& r, double z0, double z1, int facade) {
    const auto seed = static_cast<std::uint32_t>(rng_.next());
    const double roughness = rng_.uniform(0.3, 0.5);
    Primitive p = box(r, z0, z1, Material::Facade, out_.facades[facade].wall, roughness, seed);
    p.facade = facade;
    out_.primitives.push_back(p);
  }

  void roofStructures(const Rect& r, double top) {
    const int n = rng_.chance(0.55) ? rng_.integer(1, 3) : 0;
    for (int k = 0; k < n; ++k) {
      const double hx = std::min(r.hx * 0.4, rng_.uniform(0.8, 2.5)),
                   hy = std::min(r.hy * 0.4, rng_.uniform(0.8, 2.5));
      const double along_y = rng_.uniform(-(r.hy - hy), r.hy - hy);
      const double along_x = rng_.uniform(-(r.hx - hx), r.hx - hx);
      const Vec2 c = r.c + r.ax * along_x + r.ay() * along_y;
      const Vec3 grey = Vec3{0.4, 0.4, 0.4} * rng_.uniform(0.6, 1.3);
      if (rng_.chance(0.25))
        out_.primitives.push_back(cylinder(c, std::min(hx, hy), top, top + rng_.uniform(2.0, 4.0),
                                           Material::RoofStructure, grey, 0.35));
      else
        out_.primitives.push_back(box({c, r.ax, hx, hy}, top, top + rng_.uniform(1.0, 3.5),
                                      Material::RoofStructure, grey, 0.35, 0));
    }
  }

  // Sign board, optional awning and blade sign on the street face of a shop.
  void shopFront(const Rect& r, Vec2 front, int facade) {
    const FacadeStyle& f = out_.facades[facade];
    const Vec2 face = r.c + front * r.hy;
    const double shade = rng_.uniform(0.85, 1.1);
    const Vec3 colour = kSignColours[rng_.integer(0, 7)] * shade;
    const double w = r.hx * rng_.uniform(0.5, 0.85);
    out_.primitives.push_back(box({face + front * 0.13, r.ax, w, 0.12}, f.shop_height - 0.95,
                                  f.shop_height - 0.15, Material::ShopSign, colour, 0.85,
                                  static_cast<std::uint32_t>(rng_.next())));
    if (rng_.chance(0.35))
      out_.primitives.push_back(box({face + front * 0.75, r.ax, r.hx * 0.8, 0.7}, f.shop_height - 1.2,
                                    f.shop_height - 1.05, Material::Awning, f.shop * 0.8, 0.4,
                                    static_cast<std::uint32_t>(rng_.next())));
    if (rng_.chance(0.3) && r.hx > 2.0) {
      const Vec2 c = face + front * 0.6 + r.ax * ((rng_.chance(0.5) ? 1 : -1) * (r.hx - 1.0));
      const auto seed = static_cast<std::uint32_t>(rng_.next());
      const Vec3& blade = kSignColours[rng_.integer(0, 7)];
      out_.primitives.push_back(box({c, front, 0.5, 0.05}, f.shop_height + 0.3, f.shop_height + 1.3,
                                    Material::ShopSign, blade, 0.85, seed));
    }
  }

  void roundTower(const Rect& r, double floors) {
    const int facade = makeFacade(false, rng_.chance(0.5));
    const double h = floors * out_.facades[facade].floor_height * 1.2;
    Primitive p =
        cylinder(r.c, std::min(r.hx, r.hy) * 0.95, 0.0, h, Material::Facade, out_.facades[facade].wall, 0.4);
    p.facade = facade;
    p.seed = static_cast<std::uint32_t>(rng_.next());
    out_.primitives.push_back(p);
  }

  // A tower on a podium: the podium fills the lot, the tower stands back from the street.
  void towerOnPodium(const Rect& r, Vec2 front, double floors, bool shop) {
    const bool street = front.norm() > 0.5;
    const int podium = makeFacade(shop, false), tower = makeFacade(false, rng_.chance(0.6));
    const double hp = out_.facades[podium].floor_height * rng_.integer(1, 3);
    const double ht = hp + std::max(floors, 6.0) * out_.facades[tower].floor_height * 1.3;
    addFacadeBox(r, 0.0, hp, podium);
    const double sx = rng_.uniform(0.55, 0.8), sy = rng_.uniform(0.55, 0.8);
    const Vec2 back = street ? front * (-(1.0 - sy) * r.hy) : Vec2{};
    const Rect t{r.c + back, r.ax, r.hx * sx, r.hy * sy};
    addFacadeBox(t, hp, ht, tower);
    roofStructures(t, ht);
    if (shop) shopFront(r, front, podium);
  }

  // An L: a street wing across the frontage and a side wing reaching back, of another height.
  void lShape(const Rect& r, Vec2 front, int facade, double h) {
    const double fh = out_.facades[facade].floor_height;
    const Vec2 toward = front.norm() > 0.5 ? front : r.ay();
    const Rect a{r.c + toward * (0.5 * r.hy), r.ax, r.hx, 0.5 * r.hy};
    const double side = rng_.chance(0.5) ? 1.0 : -1.0;
    const double wx = r.hx * rng_.uniform(0.3, 0.5);
    const Rect b{r.c - toward * (0.5 * r.hy) + r.ax * (side * (r.hx - wx)), r.ax, wx, 0.5 * r.hy};
    const double hb = std::max(fh, h + fh * rng_.integer(-3, 3));
    addFacadeBox(a, 0.0, h, facade);
    addFacadeBox(b, 0.0, hb, facade);
    roofStructures(a, h);
  }

  // One building on the lot r; `front` is the unit normal towards the street (zero inside blocks).
  void addBuilding(const Rect& r, Vec2 front, double floor_scale) {
    ++out_.buildings;
    const double floors = std::max(1.0, std::round(sampleFloors(r.c) * floor_scale));
    const double roll = rng_.uniform();
    if (roll < style_.round_chance && std::min(r.hx, r.hy) > 6.0) return roundTower(r, floors);
    const bool shop = front.norm() > 0.5 && rng_.chance(style_.shop_chance);
    if (roll < style_.round_chance + style_.tower_chance && r.hx > 5.0 && r.hy > 5.0)
      return towerOnPodium(r, front, floors, shop);
    const int facade = makeFacade(shop, false);
    const double h = floors * out_.facades[facade].floor_height + rng_.uniform(0.2, 0.8);
    if (roll < style_.round_chance + style_.tower_chance + style_.lshape_chance && r.hy > 6.0) {
      lShape(r, front, facade, h);
    } else {
      addFacadeBox(r, 0.0, h, facade);
      roofStructures(r, h);
    }
    if (shop) shopFront(r, front, facade);
  }

  void frontageBuildings() {
    const auto& roads = out_.network.roads;
    for (int ri = 0; ri < static_cast<int>(roads.size()); ++ri) {
      const Road& road = roads[ri];
      for (int side : {1, -1}) {
        double s = roads_.clearanceAtStart(ri) + road.sidewalk + 1.0;
        const double end = road.length() - roads_.clearanceAtEnd(ri) - road.sidewalk - 1.0;
        while (s < end) {
          double w = rng_.uniform(style_.lot_min, style_.lot_max);
          if (s + w > end) w = end - s;
          if (w < 0.6 * style_.lot_min) break;
          const double sc = s + 0.5 * w;
          s += w;
          if (rng_.chance(style_.gap_chance)) continue;
          const Vec2 p = road.pointAt(sc), t = road.tangentAt(sc);
          const Vec2 n = t.left() * side;  // away from the street
          const double front = road.outerHalfWidth() + rng_.uniform(0.0, style_.setback_max) + 0.4;
          double depth = rng_.uniform(style_.depth_min, style_.depth_max);
          for (int attempt = 0; attempt < 2; ++attempt, depth *= 0.6) {
            const Rect r{p + n * (front + 0.5 * depth), t, 0.5 * w - 0.15, 0.5 * depth};
            if (!occ_.free(r)) continue;
            occ_.mark(r);
            addBuilding(r, -n, 1.0);
            break;
          }
        }
      }
    }
  }

  void interiorBuildings() {
    const int attempts = static_cast<int>(style_.interior_fill * style_.size * style_.size / 900.0);
    for (int k = 0; k < attempts; ++k) {
      const Vec2 c{rng_.uniform(0.0, style_.size), rng_.uniform(0.0, style_.size)};
      if (occ_.taken(c.x, c.y)) continue;
      const double base_yaw = rng_.chance(0.5) ? 0.0 : 0.5 * kPi;
      const double yaw = base_yaw + rng_.uniform(-0.06, 0.06);
      const Rect r{c, {std::cos(yaw), std::sin(yaw)}, rng_.uniform(4.0, 11.0), rng_.uniform(4.0, 11.0)};
      const Rect margin{r.c, r.ax, r.hx + 2.0, r.hy + 2.0};
      if (!occ_.free(margin)) continue;
      occ_.mark(r);
      addBuilding(r, {}, 0.7);
    }
  }

  void addTree(Vec2 p, double scale) {
    ++out_.trees;
    const double trunk = rng_.uniform(2.0, 3.5) * scale, crown = rng_.uniform(1.6, 3.0) * scale;
    const Vec3 bark = Vec3{0.18, 0.12, 0.07} * rng_.uniform(0.7, 1.3);
    const Vec3 leaves{rng_.uniform(0.05, 0.14), rng_.uniform(0.15, 0.3), rng_.uniform(0.03, 0.08)};
    out_.primitives.push_back(
        cylinder(p, rng_.uniform(0.14, 0.24) * scale, 0.0, trunk + 0.5 * crown, Material::Trunk, bark, 0.25));
    out_.primitives.push_back(sphere(p, trunk + 0.8 * crown, crown, Material::Foliage, leaves, 0.22,
                                     static_cast<std::uint32_t>(rng_.next())));
  }

  void addLamp(Vec2 p, Vec2 to_street) {
    const double h = rng_.uniform(7.0, 9.0);
    const Vec3 grey{0.22, 0.22, 0.23};
    out_.primitives.push_back(cylinder(p, 0.1, 0.0, h, Material::Pole, grey, 0.35));
    out_.primitives.push_back(
        box({p + to_street * 0.8, to_street, 0.8, 0.06}, h - 0.15, h, Material::Pole, grey, 0.35, 0));
    const Vec2 head = p + to_street * 1.5;
    out_.primitives.push_back(
        box({head, to_street, 0.35, 0.2}, h - 0.4, h - 0.1, Material::LampHead, {0.8, 0.78, 0.7}, 0.5, 0));
    out_.lamps.push_back({{head.x, head.y, h - 0.45}});
  }

  void addRoadSign(Vec2 p, Vec2 facing) {
    const double h = rng_.uniform(2.3, 3.0);
    out_.primitives.push_back(cylinder(p, 0.05, 0.0, h, Material::Pole, {0.5, 0.5, 0.5}, 0.4));
    // The board's face looks along `facing`; its width runs across it.
    const auto seed = static_cast<std::uint32_t>(rng_.next());
    const Vec3& board = kSignColours[rng_.integer(0, 7)];
    out_.primitives.push_back(
        box({p + facing * 0.06, facing, 0.03, 0.35}, h - 0.7, h, Material::RoadSign, board, 0.95, seed));
  }

  void addShelter(const Road& road, double s, int side) {
    const Vec2 t = road.tangentAt(s), n = t.left() * side;
    const Vec2 back = road.pointAt(s) + n * (road.outerHalfWidth() - 0.8);
    out_.primitives.push_back(
        box({back, t, 1.8, 0.05}, 0.1, 2.4, Material::Shelter, {0.55, 0.6, 0.62}, 0.3, 0));
    out_.primitives.push_back(
        box({back - n * 0.7, t, 2.0, 0.8}, 2.4, 2.55, Material::Shelter, {0.25, 0.3, 0.35}, 0.3, 0));
  }

  void streetFurniture() {
    const auto& roads = out_.network.roads;
    for (int ri = 0; ri < static_cast<int>(roads.size()); ++ri) {
      const Road& road = roads[ri];
      const double s0 = roads_.clearanceAtStart(ri) + 1.0,
                   s1 = road.length() - roads_.clearanceAtEnd(ri) - 1.0;
      if (s1 <= s0) continue;
      for (int side : {1, -1}) {
        const double hw = road.halfWidth();
        std::vector<double> taken;  // arc positions used on this side
        auto at = [&](double s, double d) { return road.pointAt(s) + road.tangentAt(s).left() * (side * d); };
        if (road.major || rng_.chance(0.8)) {
          for (double s = s0 + (side > 0 ? 0.0 : 0.5 * style_.lamp_spacing); s < s1;
               s += style_.lamp_spacing) {
            addLamp(at(s, hw + 0.5), -road.tangentAt(s).left() * side);
            taken.push_back(s);
          }
        }
        for (double s = s0 + 10.0; s < s1; s += 60.0)
          if (rng_.chance(style_.sign_chance)) {
            // Signs face the traffic that drives on this side: against the road direction on the left.
            addRoadSign(at(s, hw + 0.35), road.tangentAt(s) * (side > 0 ? 1.0 : -1.0));
            taken.push_back(s);
          }
        if (s1 - s0 > 40.0 && rng_.chance(style_.shelter_chance)) {
          const double s = rng_.uniform(s0 + 10.0, s1 - 10.0);
          addShelter(road, s, side);
          taken.push_back(s - 2.0);
          taken.push_back(s + 2.0);
        }
        if (rng_.chance(style_.tree_road_chance)) {
          for (double s = s0 + rng_.uniform(2.0, 8.0); s < s1; s += rng_.uniform(8.0, 13.0)) {
            const bool clash =
                std::any_of(taken.begin(), taken.end(), [&](double u) { return std::abs(u - s) < 3.0; });
            if (!clash) addTree(at(s, hw + 0.6 * road.sidewalk), 1.0);
          }
        }
        if (road.parking) parkingSlots(road, ri, side, s0, s1);
      }
    }
  }

  void parkingSlots(const Road& road, int ri, int side, double s0, double s1) {
    const double d = road.lanes_per_direction * Road::kLaneWidth + 0.5 * Road::kParkingWidth;
    for (double s = std::ceil(s0 / 6.0) * 6.0 + 3.0; s + 3.0 < s1; s += 6.0) {
      const Vec2 t = road.tangentAt(s);
      ParkingSlot slot;
      slot.position = road.pointAt(s) + t.left() * (side * d);
      slot.dir = side > 0 ? -t : t;  // right-hand traffic: the left side faces against the road direction
      slot.id = static_cast<std::uint32_t>(hashOf(static_cast<std::uint64_t>(ri),
                                                  static_cast<std::uint64_t>(side + 1),
                                                  static_cast<std::uint64_t>(s * 10.0)));
      out_.parking.push_back(slot);
    }
  }

  void parkTrees() {
    const int attempts = static_cast<int>(style_.size * style_.size / 600.0);
    for (int k = 0; k < attempts; ++k) {
      const Vec2 c{rng_.uniform(0.0, style_.size), rng_.uniform(0.0, style_.size)};
      if (roads_.at(c.x, c.y).kind != GroundKind::Grass) continue;
      const Rect r{c, {1.0, 0.0}, 3.0, 3.0};
      if (!occ_.free(r)) continue;
      occ_.mark(r);
      addTree(c, rng_.uniform(1.0, 1.5));
    }
  }

  void trafficLights() {
    const auto& net = out_.network;
    for (int ni = 0; ni < static_cast<int>(net.nodes.size()); ++ni) {
      const RoadNode& node = net.nodes[ni];
      if (node.roads.size() < 3) continue;
      const bool major =
          std::any_of(node.roads.begin(), node.roads.end(), [&](int r) { return net.roads[r].major; });
      if (!major) continue;
      for (int ri : node.roads) {
        const Road& road = net.roads[ri];
        const bool starts = road.from == ni;
        const double s = starts ? node.radius + 1.0 : road.length() - node.radius - 1.0;
        const Vec2 out_dir = starts ? road.tangentAt(s) : -road.tangentAt(s);        // away from the junction
        const Vec2 p = road.pointAt(s) - out_dir.left() * (road.halfWidth() + 0.6);  // kerb on the right
        out_.primitives.push_back(cylinder(p, 0.12, 0.0, 5.5, Material::Pole, {0.12, 0.12, 0.12}, 0.3));
        out_.primitives.push_back(box({p + out_dir * 0.2, out_dir, 0.18, 0.18}, 4.4, 5.4, Material::Pole,
                                      {0.05, 0.05, 0.05}, 0.3, 0));
      }
    }
  }

  const CityStyle& style_;
  Rng rng_;
  CityLayout& out_;
  RoadIndex roads_;
  Occupancy occ_;
};

}  // namespace

CityLayout CityBuilder::build(const CityStyle& style, std::uint64_t seed) {
  CityLayout city;
  city.style = style;
  city.seed = seed;
  city.network = StreetNetwork::generate(style, seed);
  Builder(style, seed, city).run();
  return city;
}

std::vector<Primitive> CityBuilder::parkedCars(const CityLayout& city, int day) {
  std::vector<Primitive> cars;
  const auto d = static_cast<std::uint64_t>(static_cast<std::int64_t>(day));
  const double fill = 0.35 + 0.35 * unitFromHash(hashOf(city.seed, 0xCA5ull, d));
  for (const ParkingSlot& slot : city.parking) {
    Rng rng(hashOf(city.seed, 0xCA7ull, slot.id, d));
    if (!rng.chance(fill)) continue;
    const double shade = rng.uniform(0.85, 1.1);
    const Vec3 paint = kCarColours[rng.integer(0, 7)] * shade;
    const double yaw = std::atan2(slot.dir.y, slot.dir.x) + rng.uniform(-0.03, 0.03);
    const Vec2 ax{std::cos(yaw), std::sin(yaw)};
    const double across = rng.uniform(-0.15, 0.15);
    const double along = rng.uniform(-0.6, 0.6);
    const Vec2 c = slot.position + ax * along + ax.left() * across;
    const std::uint32_t seed = static_cast<std::uint32_t>(rng.next());
    if (rng.chance(0.2)) {  // a van
      cars.push_back(
          box({c, ax, 2.5, 1.0}, 0.3, rng.uniform(1.9, 2.4), Material::CarBody, paint, 0.35, seed));
      continue;
    }
    const double len = rng.uniform(1.9, 2.35), width = rng.uniform(0.85, 0.95);
    const double body_top = rng.uniform(0.85, 1.0);
    cars.push_back(box({c, ax, len, width}, 0.3, body_top, Material::CarBody, paint, 0.35, seed));
    cars.push_back(box({c - ax * 0.2, ax, len * 0.55, width - 0.08}, body_top, rng.uniform(1.35, 1.55),
                       Material::CarCabin, paint * 0.5, 0.15, seed));
  }
  return cars;
}

std::unique_ptr<World> CityBuilder::world(const CityLayout& city, int day) {
  std::vector<Primitive> prims = city.primitives;
  const std::vector<Primitive> cars = parkedCars(city, day);
  prims.insert(prims.end(), cars.begin(), cars.end());
  return std::make_unique<World>(city.style, city.seed, city.network, std::move(prims), city.facades,
                                 city.lamps);
}

}  // namespace lcpr::synth
