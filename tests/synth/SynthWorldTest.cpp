// Unit tests of the world model and the sensors: the grid ray caster against brute force, the
// primitives, the camera and LiDAR models, the road cross-section, the map mask, calendar
// conversions, tokens and settings validation.
#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <regex>

#include "core/Error.hpp"
#include "support/TestEnv.hpp"
#include "synth/CameraModel.hpp"
#include "synth/CityBuilder.hpp"
#include "synth/CivilTime.hpp"
#include "synth/DrivePlanner.hpp"
#include "synth/LidarModel.hpp"
#include "synth/MapMask.hpp"
#include "synth/Rigid.hpp"
#include "synth/Rng.hpp"
#include "synth/Shader.hpp"
#include "synth/SynthTestSupport.hpp"
#include "synth/Token.hpp"

namespace lcpr::synth {
namespace {

CityLayout testCity() {
  return CityBuilder::build(CityStyle::preset(0, 500.0), 12345);
}

// The closest hit over all primitives and the ground, by testing every one.
bool bruteForce(const World& w, const Ray& ray, double t_max, Hit& best) {
  best = Hit{};
  best.t = t_max;
  Hit h;
  for (int k = 0; k < static_cast<int>(w.primitives().size()); ++k)
    if (w.primitives()[k].intersect(ray, 1e-6, best.t, h)) {
      best = h;
      best.primitive = k;
    }
  if (ray.dir.z < 0.0 && ray.origin.z > 0.0) {
    const double tg = -ray.origin.z / ray.dir.z;
    if (tg < best.t) {
      best.t = tg;
      best.primitive = Hit::kGround;
    }
  }
  return best.primitive != Hit::kNone;
}

TEST(SynthWorld, GridRayCastingEqualsBruteForce) {
  const CityLayout city = testCity();
  const auto world = CityBuilder::world(city, 3);
  ASSERT_GT(world->primitives().size(), 1000u);
  Rng rng(99);
  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    // Street-level and elevated origins, all directions (some from outside the city).
    const Vec3 o{rng.uniform(-50.0, 550.0), rng.uniform(-50.0, 550.0),
                 i % 3 == 0 ? rng.uniform(0.5, 120.0) : 1.6};
    const double az = rng.uniform(0.0, 6.283185307179586), el = rng.uniform(-0.6, 0.6);
    const Ray ray{o, Vec3{std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)}};
    Hit fast, slow;
    const bool a = world->intersect(ray, 800.0, fast), b = bruteForce(*world, ray, 800.0, slow);
    ASSERT_EQ(a, b) << "ray " << i;
    if (!a) continue;
    ++hits;
    ASSERT_NEAR(fast.t, slow.t, 1e-9) << "ray " << i;
    if (std::abs(fast.t - slow.t) < 1e-12 && fast.primitive != slow.primitive)
      continue;  // coincident surfaces
    EXPECT_EQ(fast.primitive, slow.primitive) << "ray " << i;
  }
  EXPECT_GT(hits, 2000);
}

TEST(SynthWorld, HitPointsAreOnTheSurfaceAndNormalsPointOutwards) {
  Primitive box;
  box.cx = 10;
  box.cy = 5;
  box.hx = 3;
  box.hy = 1;
  box.cos_yaw = std::cos(0.4);
  box.sin_yaw = std::sin(0.4);
  box.z0 = 0;
  box.z1 = 7;
  Primitive cyl = box, sph = box;
  cyl.shape = Shape::Cylinder;
  cyl.radius = 2;
  sph.shape = Shape::Sphere;
  sph.radius = 2.5;
  Rng rng(5);
  for (const Primitive& p : {box, cyl, sph}) {
    int n = 0;
    for (int i = 0; i < 2000; ++i) {
      const Vec3 o{rng.uniform(-10, 30), rng.uniform(-15, 25), rng.uniform(-2, 12)};
      const Vec3 target{p.cx + rng.uniform(-2, 2), p.cy + rng.uniform(-2, 2), rng.uniform(0, 7)};
      const Ray ray{o, (target - o).normalized()};
      Hit h;
      if (p.distance(o) < 1e-9 || !p.intersect(ray, 0.0, 1e9, h)) continue;
      ++n;
      EXPECT_LT(p.distance(h.point), 1e-9);
      EXPECT_LT(h.normal.dot(ray.dir), 1e-12) << "the ray enters through the front face";
      EXPECT_NEAR(h.normal.norm(), 1.0, 1e-12);
      EXPECT_GT(p.distance(h.point + h.normal * 0.01), 0.0099);
    }
    EXPECT_GT(n, 300);
  }
}

TEST(SynthWorld, CameraRayAndProjectionAreInverse) {
  const CameraModel cam =
      CameraModel::make("CAM_FRONT_LEFT", {1.5, 0.5, 1.5}, 55.0, 0.7, 70.0, 320, 180, 2.5);
  const Pose ego = yawPose(100.0, 200.0, 0.0, 1.1);
  for (double u : {0.0, 13.5, 159.5, 319.0})
    for (double v : {0.0, 90.0, 179.0}) {
      const Ray r = cam.ray(u, v, ego);
      double pu, pv;
      ASSERT_TRUE(cam.project(r.at(17.0), ego, pu, pv));
      EXPECT_NEAR(pu, u, 1e-9);
      EXPECT_NEAR(pv, v, 1e-9);
    }
  // The optical axis looks 55 degrees left of the vehicle's heading, 0.7 degrees down.
  const Ray axis = cam.ray(cam.cx, cam.cy, yawPose(0, 0, 0, 0));
  EXPECT_NEAR(std::atan2(axis.dir.y, axis.dir.x) * 180.0 / 3.141592653589793, 55.0, 1e-9);
  EXPECT_NEAR(std::asin(-axis.dir.z) * 180.0 / 3.141592653589793, 0.7, 1e-9);
  EXPECT_NEAR(2.0 * std::atan(160.0 / cam.fx) * 180.0 / 3.141592653589793, 70.0, 1e-9);
}

TEST(SynthWorld, QuaternionsRoundTrip) {
  Rng rng(3);
  for (int i = 0; i < 200; ++i) {
    Pose p;
    const double q[4] = {rng.normal(), rng.normal(), rng.normal(), rng.normal()};
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    const double s = q[0] < 0 ? -1.0 : 1.0;
    p.rotation = {s * q[0] / n, s * q[1] / n, s * q[2] / n, s * q[3] / n};
    const auto back = quaternionFromMatrix(p.matrix());
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(back[k], p.rotation[k], 1e-9);
  }
}

TEST(SynthWorld, LidarBeamsHaveTheHdl32eGeometry) {
  // An empty, flat world: every beam that points down meets the ground, the others give nothing.
  CityStyle style = CityStyle::preset(0, 400.0);
  const StreetNetwork net = StreetNetwork::generate(style, 1);
  const World world(style, 1, net, {}, {}, {});
  const SurfaceModel surfaces(world, false, 0.0);
  LidarSpec spec;
  const Pose mount = yawPose(0.94, 0.0, 1.84, -3.141592653589793 / 2);
  const LidarModel lidar(spec, mount);
  const Pose ego = yawPose(200.0, 200.0, 0.0, 0.3);
  const PointCloud cloud = lidar.scan(world, surfaces, ego, 77);
  ASSERT_EQ(cloud.size(), 34688u);
  double last_az = 1e9;
  int returns = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float* p = cloud.point(i);
    const int ring = static_cast<int>(i % 32);
    ASSERT_EQ(p[4], static_cast<float>(ring));
    const double r = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    if (r == 0.0) continue;
    ++returns;
    EXPECT_NEAR(std::asin(p[2] / r) * 180.0 / 3.141592653589793, lidar.elevationDeg(ring), 1e-3);
    if (std::hypot(p[0], p[1]) > 2.5) {
      EXPECT_NEAR(p[2], -1.84, 0.1) << "on the ground below the sensor";
    } else {
      EXPECT_GT(p[2], -1.7) << "on the ego body";
    }
    EXPECT_GE(p[3], 0.0f);
    EXPECT_LE(p[3], 255.0f);
    EXPECT_EQ(p[3], std::round(p[3]));
    if (ring == 0) {
      const double az = std::atan2(p[1], p[0]);
      if (last_az < 1e8 && std::abs(az - last_az) < 1.0) {
        EXPECT_LT(az, last_az) << "turning clockwise";
      }
      last_az = az;
    }
  }
  // Beams at or above the horizon see no ground; the ego roof takes some low beams.
  EXPECT_GT(returns, 20000);
  EXPECT_LT(returns, 24 * 1084);
}

TEST(SynthWorld, RoadCrossSectionHasLanesMarkingsKerbAndSidewalk) {
  const CityLayout city = testCity();
  const RoadIndex roads(city.network, city.style, city.seed);
  int checked = 0;
  for (int ri = 0; ri < static_cast<int>(city.network.roads.size()); ++ri) {
    const Road& road = city.network.roads[ri];
    if (road.curved || road.length() < 60.0) continue;
    const double s = 0.5 * road.length();
    const Vec2 p = road.pointAt(s), n = road.tangentAt(s).left();
    auto at = [&](double d) { return roads.at(p.x + n.x * d, p.y + n.y * d).kind; };
    const double hw = road.halfWidth();
    EXPECT_EQ(at(Road::kLaneWidth * 0.5), GroundKind::Asphalt);
    EXPECT_EQ(at(hw + 0.1), GroundKind::Kerb);
    EXPECT_EQ(at(-(hw + 0.1)), GroundKind::Kerb);
    EXPECT_EQ(at(hw + 0.5 * road.sidewalk), GroundKind::Sidewalk);
    // The solid edge line.
    EXPECT_EQ(at(road.parking ? road.lanes_per_direction * Road::kLaneWidth : hw - 0.3), GroundKind::Marking);
    if (road.major) {
      EXPECT_EQ(at(0.175), GroundKind::Marking) << "double yellow centre line";
    }
    const RoadFrame f = roads.nearestRoad(p.x + n.x * 1.0, p.y + n.y * 1.0);
    EXPECT_EQ(f.road, ri);
    EXPECT_NEAR(f.d, 1.0, 1e-9);
    EXPECT_NEAR(f.s, s, 1e-6);
    ++checked;
  }
  EXPECT_GT(checked, 5);
  // Retro-reflective paint returns far more LiDAR intensity than asphalt.
  GroundSample paint{}, asphalt{};
  for (const Road& road : city.network.roads) {
    if (road.curved) continue;
    const Vec2 p = road.pointAt(0.5 * road.length()), n = road.tangentAt(0.5 * road.length()).left();
    const double edge = road.parking ? road.lanes_per_direction * Road::kLaneWidth : road.halfWidth() - 0.3;
    paint = roads.at(p.x + n.x * edge, p.y + n.y * edge);
    asphalt = roads.at(p.x + n.x * 1.0, p.y + n.y * 1.0);
    break;
  }
  EXPECT_GT(paint.reflectivity, 4.0 * asphalt.reflectivity);
}

TEST(SynthWorld, MapMaskIsTheDrivableAreaAtTheDevkitsResolution) {
  const CityLayout city = testCity();
  lcpr::test::TempDir dir;
  const auto path = dir / "mask.png";
  MapMask::write(path, city.network, city.style.size);
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_file(&image, path.c_str())) << image.message;
  EXPECT_EQ(image.width, 5000u);
  EXPECT_EQ(image.height, 5000u);
  image.format = PNG_FORMAT_GRAY;
  std::vector<png_byte> px(PNG_IMAGE_SIZE(image));
  ASSERT_TRUE(png_image_finish_read(&image, nullptr, px.data(), 0, nullptr));
  auto at = [&](double x, double y) {  // devkit MapMask: column x / 0.1, row height - y / 0.1
    const int col = static_cast<int>(x / 0.1), row = static_cast<int>(image.height - y / 0.1);
    return px[static_cast<std::size_t>(row) * image.width + col];
  };
  for (const Road& road : city.network.roads) {
    const Vec2 c = road.pointAt(0.5 * road.length()), n = road.tangentAt(0.5 * road.length()).left();
    EXPECT_EQ(at(c.x, c.y), 255);
    EXPECT_EQ(at(c.x + n.x * (road.halfWidth() - 0.3), c.y + n.y * (road.halfWidth() - 0.3)), 255);
    EXPECT_EQ(at(c.x + n.x * (road.outerHalfWidth() - 0.3), c.y + n.y * (road.outerHalfWidth() - 0.3)), 0)
        << "the sidewalk is not drivable";
  }
  std::size_t drivable = 0;
  for (png_byte b : px) drivable += b == 255;
  EXPECT_GT(drivable, px.size() / 20);
  EXPECT_LT(drivable, px.size() / 2);
}

TEST(SynthWorld, CivilTimeAndTokens) {
  EXPECT_EQ(CivilTime::daysFromCivil(1970, 1, 1), 0);
  EXPECT_EQ(CivilTime::daysFromCivil(2019, 3, 4), 17959);
  const CivilTime t =
      CivilTime::fromMicros(1532402927647951);  // the real keyframe: 2018-07-24 11:28:47 +0800
  EXPECT_EQ(t.stamp(), "2018-07-24-03-28-47");
  EXPECT_EQ(t.date(), "2018-07-24");
  const std::regex hex("^[0-9a-f]{32}$");
  EXPECT_TRUE(std::regex_match(makeToken(1, "sample", 0, 1, 2, 3), hex));
  EXPECT_EQ(makeToken(1, "sample", 0, 1, 2, 3), makeToken(1, "sample", 0, 1, 2, 3));
  EXPECT_NE(makeToken(1, "sample", 0, 1, 2, 3), makeToken(1, "sample", 0, 1, 2, 4));
  EXPECT_NE(makeToken(1, "sample", 0, 1, 2, 3), makeToken(2, "sample", 0, 1, 2, 3));
  EXPECT_NE(makeToken(1, "sample", 0, 1, 2, 3), makeToken(1, "scene", 0, 1, 2, 3));
}

TEST(SynthWorld, BadSettingsAreErrorsNamingTheSetting) {
  SynthSettings ok = test::smallSettings("/tmp/x");
  EXPECT_NO_THROW(ok.validate());
  auto fails = [&](auto change, const std::string& words) {
    SynthSettings s = ok;
    change(s);
    try {
      s.validate();
      ADD_FAILURE() << "no error for " << words;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  fails([](SynthSettings& s) { s.out.clear(); }, "--out");
  fails([](SynthSettings& s) { s.locations.clear(); }, "--locations");
  fails([](SynthSettings& s) { s.locations = {"a", "a"}; }, "twice");
  fails([](SynthSettings& s) { s.locations = {"a/b"}; }, "slashes");
  fails([](SynthSettings& s) { s.frames = 0; }, "--frames");
  fails([](SynthSettings& s) { s.logs = -1; }, "--logs");
  fails([](SynthSettings& s) { s.width = 4; }, "--image-size");
  fails([](SynthSettings& s) { s.city_size = 50.0; }, "--city-size");
  fails([](SynthSettings& s) { s.city_size = std::nan(""); }, "--city-size");
  fails([](SynthSettings& s) { s.speed_min = 20.0; }, "speeds");
  fails([](SynthSettings& s) { s.version = "mini"; }, "--version");
}

TEST(SynthWorld, PlannedDrivesStayOnTheCarriageway) {
  SynthSettings s = test::smallSettings("/tmp/x");
  s.scenes = 6;
  s.frames = 20;
  const SynthPlan plan = DrivePlanner::plan(s);
  for (const SynthLocation& loc : plan.locations) {
    const CityLayout city = CityBuilder::build(loc.style, loc.seed);
    const RoadIndex roads(city.network, city.style, city.seed);
    int on_road = 0, total = 0;
    for (const SynthLog& log : loc.logs)
      for (const SynthScene& scene : log.scenes)
        for (const SynthFrame& f : scene.frames) {
          const double x = f.ego.translation[0], y = f.ego.translation[1];
          const RoadFrame rf = roads.nearestRoad(x, y);
          on_road += roads.inJunction(x, y) || (rf.road >= 0 && rf.inside < -0.8);
          ++total;
        }
    EXPECT_GE(on_road, total * 99 / 100) << loc.name;
  }
}

}  // namespace
}  // namespace lcpr::synth

namespace lcpr::synth {
namespace {

TEST(SynthWorld, SunShadowsDarkenTheGroundBehindABuilding) {
  CityStyle style = CityStyle::preset(0, 400.0);
  const StreetNetwork net = StreetNetwork::generate(style, 1);
  Primitive tower;
  tower.cx = 200;
  tower.cy = 200;
  tower.hx = tower.hy = 5;
  tower.z0 = 0;
  tower.z1 = 30;
  tower.material = Material::RoofStructure;
  const World world(style, 1, net, {tower}, {}, {});
  Lighting l = Lighting::forDrive(false, 12.0, 0.0, 172.0, 4);
  l.sun_dir = Vec3{-1.0, 0.0, 1.0}.normalized();  // the sun in the west-ish, 45 degrees up
  Hit behind, open;
  ASSERT_TRUE(world.intersect({{210.0, 200.0, 10.0}, Vec3{0.5, 0.0, -1.0}.normalized()}, 100.0, behind));
  ASSERT_TRUE(world.intersect({{190.0, 230.0, 10.0}, Vec3{0.0, 0.0, -1.0}}, 100.0, open));
  ASSERT_EQ(behind.primitive, Hit::kGround);
  const Ray down{{0, 0, 10}, {0, 0, -1}};
  for (const bool shadows : {false, true}) {
    l.shadows = shadows;
    const Shader shader(world, l);
    const double in_shade = shader.radiance(down, behind, 0.0, nullptr).y;
    const double in_sun = shader.radiance(down, open, 0.0, nullptr).y;
    const GroundSample a = world.ground().at(behind.point.x, behind.point.y);
    const GroundSample b = world.ground().at(open.point.x, open.point.y);
    const double ratio = (in_shade / a.albedo.y) / (in_sun / b.albedo.y);  // irradiance ratio
    if (shadows) {
      EXPECT_LT(ratio, 0.5) << "sunlight blocked";
    } else {
      EXPECT_NEAR(ratio, 1.0, 0.1);  // up to the haze over slightly different distances
    }
  }
}

}  // namespace
}  // namespace lcpr::synth
