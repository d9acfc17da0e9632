// Geometric verification: two sweeps of the synthetic city cast from known poses (the same place
// seen again a few metres on, in the same and in the opposite direction) are registered to
// their true relative pose; a sweep of another place is rejected.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "loop/SweepRegistration.hpp"
#include "synth/CityBuilder.hpp"
#include "synth/CityStyle.hpp"
#include "synth/LidarModel.hpp"
#include "synth/SensorRig.hpp"
#include "synth/SurfaceModel.hpp"
#include "synth/World.hpp"

namespace lcpr {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// A city, its world on day 0 and the synthetic vehicle's LiDAR.
struct ScanRig {
  synth::CityLayout city = synth::CityBuilder::build(synth::CityStyle::preset(0, 600.0), 7);
  std::unique_ptr<synth::World> world = synth::CityBuilder::world(city, 0);
  synth::SurfaceModel surfaces{*world, false, 0.0};
  synth::SensorRig rig = synth::SensorRig::make(64, 36, 1);
  synth::LidarModel lidar{rig.lidar, rig.lidar_to_ego};

  /// An ego pose on road `road` at the middle of its centreline, heading along it.
  Pose onRoad(std::size_t road) const {
    const auto& pts = city.network.roads.at(road).points;
    const std::size_t i = pts.size() / 2;
    const auto& a = pts[i - 1];
    const auto& b = pts[i];
    return Pose::fromYaw(std::atan2(b.y - a.y, b.x - a.x), {a.x, a.y, 0.0});
  }
  PointCloud scan(const Pose& ego, std::uint64_t key) const { return lidar.scan(*world, surfaces, ego, key); }
  Pose sensor(const Pose& ego) const { return ego * rig.lidar_to_ego; }
};

const ScanRig& scanRig() {
  static const ScanRig rig;
  return rig;
}

/// Registers the sweep from `ego * offset` onto the sweep from `ego`; returns the result and
/// prints the errors against the true relative pose.
RegistrationResult alignOffset(const Pose& ego, const Pose& offset, double* t_err, double* r_err_deg) {
  const ScanRig& r = scanRig();
  const Pose moved = ego * offset;
  const PointCloud target = r.scan(ego, 1), source = r.scan(moved, 2);
  const Pose truth = r.sensor(ego).inverse() * r.sensor(moved);  // p_target = truth(p_source)
  const RegistrationResult res = SweepRegistration().align(source, target);
  const Pose err = truth.inverse() * res.relative;
  *t_err = std::hypot(err.translation[0], err.translation[1], err.translation[2]);
  *r_err_deg = err.angle() / kDeg;
  std::printf(
      "[registration] offset (%.1f m, %.1f m, yaw %.0f deg): fitness %.3f, RMSE %.3f m, error %.3f m / "
      "%.3f deg, %zu / %zu points, %.0f ms%s\n",
      offset.translation[0], offset.translation[1], offset.yaw() / kDeg, res.fitness, res.rmse_m, *t_err,
      *r_err_deg, res.source_points, res.target_points, res.milliseconds, res.accepted ? "" : " (rejected)");
  return res;
}

TEST(SweepRegistration, RecoversAKnownRelativePoseInBothDirections) {
  const Pose ego = scanRig().onRoad(3);
  for (const Pose& offset :
       {Pose::fromYaw(8 * kDeg, {2.5, 0.6, 0.0}), Pose::fromYaw(183 * kDeg, {-3.0, 0.4, 0.0}),
        Pose::fromYaw(-95 * kDeg, {1.0, -1.0, 0.0})}) {
    double t_err = 0, r_err = 0;
    const RegistrationResult res = alignOffset(ego, offset, &t_err, &r_err);
    EXPECT_TRUE(res.accepted);
    EXPECT_LT(t_err, 0.15) << "translation error, metres";
    EXPECT_LT(r_err, 1.0) << "rotation error, degrees";
    EXPECT_GT(res.information[0], 0.0);   // t_x information
    EXPECT_GT(res.information[35], 0.0);  // r_z information
  }
}

TEST(SweepRegistration, RejectsASweepOfAnotherPlace) {
  const ScanRig& r = scanRig();
  const Pose a = r.onRoad(3);
  int rejected = 0, tried = 0;
  for (std::size_t road = 10; road < r.city.network.roads.size() && tried < 3; road += 7) {
    const Pose b = r.onRoad(road);
    if (std::hypot(a.translation[0] - b.translation[0], a.translation[1] - b.translation[1]) < 80.0) continue;
    ++tried;
    const RegistrationResult res = SweepRegistration().align(r.scan(b, 3), r.scan(a, 1));
    std::printf("[registration] another place %.0f m away: fitness %.3f, RMSE %.3f m%s\n",
                std::hypot(a.translation[0] - b.translation[0], a.translation[1] - b.translation[1]),
                res.fitness, res.rmse_m, res.accepted ? " (ACCEPTED)" : " (rejected)");
    rejected += res.accepted ? 0 : 1;
  }
  ASSERT_EQ(tried, 3);
  EXPECT_EQ(rejected, tried);
}

TEST(SweepRegistration, TooFewPointsIsNoMatch) {
  PointCloud few;
  few.data = {5.0f, 0.0f, 0.0f, 10.0f, 0.0f};
  const RegistrationResult res = SweepRegistration().align(few, scanRig().scan(scanRig().onRoad(3), 1));
  EXPECT_FALSE(res.accepted);
  EXPECT_EQ(res.fitness, 0.0);
}

}  // namespace
}  // namespace lcpr
