// The data are geometrically true: LiDAR points, transformed with the tables' calibrated_sensor
// and ego_pose, lie on the generator's surfaces; a camera pixel's colour is the colour of the
// surface its ray (built from calibrated_sensor, camera_intrinsic and ego_pose) hits; known world
// points project into the camera at the pixel that shows them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "data/JpegCodec.hpp"
#include "data/PcdBin.hpp"
#include "support/TestEnv.hpp"
#include "synth/CameraRenderer.hpp"
#include "synth/CityBuilder.hpp"
#include "synth/DrivePlanner.hpp"
#include "synth/EgoVehicle.hpp"
#include "synth/Rigid.hpp"
#include "synth/SynthTestSupport.hpp"

namespace lcpr::synth {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class SynthGeometry : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new lcpr::test::TempDir();
    settings_ = test::smallSettings(dir_->path() / "root");
    settings_.locations = {"synth-city-a"};
    settings_.logs = 2;
    settings_.frames = 2;
    settings_.night_every = 0;
    settings_.width = 192;
    settings_.height = 108;
    SynthGenerator::run(settings_);
    tables_ = new test::Tables(settings_.out / settings_.version);
    plan_ = new SynthPlan(DrivePlanner::plan(settings_));
    city_ = new CityLayout(CityBuilder::build(plan_->locations[0].style, plan_->locations[0].seed));
  }
  static void TearDownTestSuite() {
    delete city_;
    delete plan_;
    delete tables_;
    delete dir_;
  }

  // The planned log a sample belongs to (matched by logfile name, read from the tables).
  static const SynthLog& logOf(const json& sample) {
    const json& scene = tables_->row("scene", sample["scene_token"]);
    const std::string logfile = tables_->row("log", scene["log_token"])["logfile"];
    for (const SynthLog& log : plan_->locations[0].logs)
      if (log.logfile == logfile) return log;
    throw std::runtime_error("no planned log " + logfile);
  }
  // sample_data row of `channel` for a sample.
  static const json& sampleData(const json& sample, const std::string& channel) {
    for (const json& d : tables_->table.at("sample_data"))
      if (d["sample_token"] == sample["token"] && tables_->channelOf(d) == channel) return d;
    throw std::runtime_error("no " + channel + " row");
  }
  // A camera model made only from the tables' rows.
  static CameraModel cameraFromTables(const json& sd) {
    const json& cs = tables_->row("calibrated_sensor", sd["calibrated_sensor_token"]);
    CameraModel cam;
    cam.channel = tables_->channelOf(sd);
    cam.to_ego = test::poseOf(cs);
    cam.fx = cs["camera_intrinsic"][0][0];
    cam.fy = cs["camera_intrinsic"][1][1];
    cam.cx = cs["camera_intrinsic"][0][2];
    cam.cy = cs["camera_intrinsic"][1][2];
    cam.width = sd["width"];
    cam.height = sd["height"];
    return cam;
  }

  static lcpr::test::TempDir* dir_;
  static SynthSettings settings_;
  static test::Tables* tables_;
  static SynthPlan* plan_;
  static CityLayout* city_;
};
lcpr::test::TempDir* SynthGeometry::dir_ = nullptr;
SynthSettings SynthGeometry::settings_;
test::Tables* SynthGeometry::tables_ = nullptr;
SynthPlan* SynthGeometry::plan_ = nullptr;
CityLayout* SynthGeometry::city_ = nullptr;

struct OnSurface {
  std::size_t returns = 0, ego_body = 0, world = 0, within_10cm = 0;
  double median = 0.0;
};

// Transforms a sweep with the given LIDAR_TOP pose and the ego pose into the world and measures
// how far its points are from the world's surfaces.
OnSurface measure(const PointCloud& cloud, const Pose& lidar_to_ego, const Pose& ego, const World& world) {
  OnSurface r;
  std::vector<double> d;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float* p = cloud.point(i);
    if (p[0] == 0.0f && p[1] == 0.0f && p[2] == 0.0f) continue;  // no return
    ++r.returns;
    const Vec3 e = apply(lidar_to_ego, Vec3{p[0], p[1], p[2]});
    if (EgoVehicle::near(e, 0.1)) {
      ++r.ego_body;
      continue;
    }
    const double dist = world.distanceToSurface(apply(ego, e), 1.0);
    d.push_back(dist);
    if (dist < 0.1) ++r.within_10cm;
  }
  r.world = d.size();
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  r.median = d.empty() ? 1e9 : d[d.size() / 2];
  return r;
}

TEST_F(SynthGeometry, LidarPointsLieOnTheWorldsSurfaces) {
  for (const json& sample : tables_->table.at("sample")) {
    const SynthLog& log = logOf(sample);
    const auto world = CityBuilder::world(*city_, log.index);
    const json& sd = sampleData(sample, "LIDAR_TOP");
    const PointCloud cloud = PcdBin::read(settings_.out / sd["filename"].get<std::string>());
    const Pose lidar = test::poseOf(tables_->row("calibrated_sensor", sd["calibrated_sensor_token"]));
    const Pose ego = test::poseOf(tables_->row("ego_pose", sd["ego_pose_token"]));
    const OnSurface r = measure(cloud, lidar, ego, *world);
    SCOPED_TRACE(sd["filename"].get<std::string>());
    EXPECT_GT(r.returns, 30000u) << "about 34k points a sweep";
    EXPECT_LT(r.ego_body, r.returns / 3);
    EXPECT_GE(r.within_10cm, r.world * 995 / 1000) << "range noise is 2 cm";
    EXPECT_LT(r.median, 0.03);
    // Without the -90 degree mounting yaw the same points are off the surfaces: the check sees it.
    Pose unturned = lidar;
    unturned.rotation = {1.0, 0.0, 0.0, 0.0};
    const OnSurface wrong = measure(cloud, unturned, ego, *world);
    std::printf(
        "sweep: %zu returns, %zu on the ego body, %zu within 10 cm of a surface of %zu (median %.4f m); "
        "without the -90 degree yaw %zu of %zu\n",
        r.returns, r.ego_body, r.within_10cm, r.world, r.median, wrong.within_10cm, wrong.world);
    EXPECT_LT(wrong.within_10cm, wrong.world * 8 / 10);
  }
}

TEST_F(SynthGeometry, CameraPixelsShowTheColourOfTheSurfaceTheirRayHits) {
  const json& sample = tables_->table.at("sample")[0];
  const SynthLog& log = logOf(sample);
  const auto world = CityBuilder::world(*city_, log.index);
  const Shader shader(*world, log.lighting);
  for (std::string_view channel : kCameraChannels) {
    const json& sd = sampleData(sample, std::string(channel));
    const CameraModel cam = cameraFromTables(sd);
    const Pose ego = test::poseOf(tables_->row("ego_pose", sd["ego_pose_token"]));
    const ImageU8 img = JpegCodec::decodeFile(settings_.out / sd["filename"].get<std::string>());
    ASSERT_EQ(img.width, cam.width);
    // The ray through pixel (u, v), computed here from K, calibrated_sensor and ego_pose, is the
    // renderer's ray.
    const auto r_ego = ego.matrix(), r_cam = cam.to_ego.matrix();
    for (int v = 0; v < cam.height; v += 7)
      for (int u = 0; u < cam.width; u += 7) {
        const Vec3 dc = Vec3{(u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0}.normalized();
        ASSERT_LT((cam.ray(u, v, ego).dir - rotate(r_ego, rotate(r_cam, dc))).norm(), 1e-9);
      }
    // Each pixel against the colour of the surface that a camera `model` sees through it.
    auto score = [&](const CameraModel& model) {
      int close = 0, total = 0;
      double abs_sum = 0.0;
      for (int v = 0; v < cam.height; ++v)
        for (int u = 0; u < cam.width; ++u) {
          const auto want =
              shader.toLevels(CameraRenderer::pixelRadiance(*world, shader, model, ego, nullptr, u, v));
          const std::uint8_t* got = img.pixel(v, u);
          double worst = 0.0;
          for (int c = 0; c < 3; ++c) {
            worst = std::max(worst, std::abs(want[c] - got[c]));
            abs_sum += std::abs(want[c] - got[c]);
          }
          close += worst <= 24.0;
          ++total;
        }
      return std::make_pair(static_cast<double>(close) / total, abs_sum / (3.0 * total));
    };
    const auto [fraction, mean_abs] = score(cam);
    EXPECT_GT(fraction, 0.9) << channel;
    EXPECT_LT(mean_abs, 6.0) << channel;
    // A camera turned by 4 degrees sees something else: the check notices.
    CameraModel turned = cam;
    turned.to_ego.rotation = quaternionFromMatrix(
        multiply(Mat3{std::cos(0.07), -std::sin(0.07), 0, std::sin(0.07), std::cos(0.07), 0, 0, 0, 1},
                 cam.to_ego.matrix()));
    const auto [wrong_fraction, wrong_mean] = score(turned);
    std::printf("%s: %.3f of pixels within 24 levels (mean error %.2f); turned 4 degrees: %.3f (%.2f)\n",
                std::string(channel).c_str(), fraction, mean_abs, wrong_fraction, wrong_mean);
    EXPECT_GT(wrong_mean, mean_abs + 3.0) << channel;
  }
}

TEST_F(SynthGeometry, KnownWorldPointsProjectToThePixelThatShowsThem) {
  int visible = 0, right_pixel = 0, right_colour = 0;
  for (const json& sample : tables_->table.at("sample")) {
    const SynthLog& log = logOf(sample);
    const auto world = CityBuilder::world(*city_, log.index);
    const Shader shader(*world, log.lighting);
    for (std::string_view channel : kCameraChannels) {
      const json& sd = sampleData(sample, std::string(channel));
      const CameraModel cam = cameraFromTables(sd);
      const Pose ego = test::poseOf(tables_->row("ego_pose", sd["ego_pose_token"]));
      const ImageU8 img = JpegCodec::decodeFile(settings_.out / sd["filename"].get<std::string>());
      const Vec3 origin =
          apply(ego, Vec3{cam.to_ego.translation[0], cam.to_ego.translation[1], cam.to_ego.translation[2]});
      // Known points: on every wall of every building near the camera, at three places along it
      // and three heights.
      for (int k = 0; k < static_cast<int>(world->primitives().size()); ++k) {
        const Primitive& p = world->primitives()[k];
        if (p.material != Material::Facade || p.shape != Shape::Box) continue;
        if (Vec3(p.cx - origin.x, p.cy - origin.y, 0).norm() > 60.0) continue;
        const Vec3 ax{p.cos_yaw, p.sin_yaw, 0}, ay{-p.sin_yaw, p.cos_yaw, 0};
        for (const Vec3& n : {ax, ax * -1.0, ay, ay * -1.0})
          for (const double z : {2.0, 6.0, 12.0})
            for (const double along : {-0.5, 0.0, 0.5}) {
              if (z > p.z1 - 0.3 || z < p.z0 + 0.3) continue;
              const bool x_face = std::abs(n.dot(ax)) > 0.5;
              const double h = x_face ? p.hx : p.hy;
              const Vec3 side = x_face ? ay * (along * p.hy) : ax * (along * p.hx);
              const Vec3 point = Vec3{p.cx, p.cy, z} + n * h + side;
              // Walls facing away, or seen edge-on (one pixel then spans metres of them), are left out.
              if ((point - origin).dot(n) > -0.2 * (point - origin).norm()) continue;
              // Projection, computed here: global -> ego -> camera -> K.
              const Vec3 in_ego =
                  rotateTransposed(ego.matrix(), point - Vec3{ego.translation[0], ego.translation[1], 0.0});
              const Vec3 in_cam = rotateTransposed(
                  cam.to_ego.matrix(), in_ego - Vec3{cam.to_ego.translation[0], cam.to_ego.translation[1],
                                                     cam.to_ego.translation[2]});
              if (in_cam.z <= 0.5) continue;
              const double u = cam.fx * in_cam.x / in_cam.z + cam.cx,
                           v = cam.fy * in_cam.y / in_cam.z + cam.cy;
              const int iu = static_cast<int>(std::lround(u)), iv = static_cast<int>(std::lround(v));
              if (iu < 1 || iv < 1 || iu >= cam.width - 1 || iv >= cam.height - 1) continue;
              // Visible: nothing stands between the camera and the point.
              const double dist = (point - origin).norm();
              Hit direct;
              if (world->intersect({origin, (point - origin) / dist}, dist + 1.0, direct) &&
                  direct.t < dist - 0.05)
                continue;
              ++visible;
              Hit at_pixel;
              CameraRenderer::pixelRadiance(*world, shader, cam, ego, nullptr, iu, iv, &at_pixel);
              const double footprint = dist / cam.fx;
              if (at_pixel.primitive == k &&
                  (at_pixel.point - point).norm() <
                      1.5 * footprint / std::abs(n.dot((point - origin) / dist)) + 0.05)
                ++right_pixel;
              // And the image there has the colour of that point of the wall (the ray through its
              // exact image point hits it).
              const auto want =
                  shader.toLevels(CameraRenderer::pixelRadiance(*world, shader, cam, ego, nullptr, u, v));
              const std::uint8_t* got = img.pixel(iv, iu);
              double worst = 0.0;
              for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(want[c] - got[c]));
              right_colour += worst <= 30.0;
            }
      }
    }
  }
  std::printf("known wall points in view: %d; at the right pixel: %d; right colour: %d\n", visible,
              right_pixel, right_colour);
  ASSERT_GT(visible, 100) << "too few building walls in view to test";
  EXPECT_GE(right_pixel, visible * 97 / 100) << right_pixel << " of " << visible;
  EXPECT_GE(right_colour, visible * 85 / 100) << right_colour << " of " << visible;
}

TEST_F(SynthGeometry, EachCameraHasItsOwnTimestampAndEgoPose) {
  for (const json& sample : tables_->table.at("sample")) {
    const json& lidar = sampleData(sample, "LIDAR_TOP");
    const Pose ego = test::poseOf(tables_->row("ego_pose", lidar["ego_pose_token"]));
    for (std::string_view channel : kCameraChannels) {
      const json& sd = sampleData(sample, std::string(channel));
      const std::int64_t dt = sd["timestamp"].get<std::int64_t>() - lidar["timestamp"].get<std::int64_t>();
      EXPECT_LT(dt, 0);
      EXPECT_GT(dt, -50000) << "within one LiDAR revolution";
      const Pose cam_ego = test::poseOf(tables_->row("ego_pose", sd["ego_pose_token"]));
      const double moved = std::hypot(cam_ego.translation[0] - ego.translation[0],
                                      cam_ego.translation[1] - ego.translation[1]);
      EXPECT_LT(moved, 12.0 * -dt * 1e-6 + 1e-6) << "at most 12 m/s";
      EXPECT_GT(moved, 0.0);
    }
  }
}

}  // namespace
}  // namespace lcpr::synth
