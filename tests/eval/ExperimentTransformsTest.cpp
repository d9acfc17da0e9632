// The robustness and invariance experiments as frame transforms (paper Sections IV-D, IV-E):
// camera blackout, LiDAR occlusion, brightness (against PIL itself), yaw rotation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/Error.hpp"
#include "core/RangeProjection.hpp"
#include "eval/Brightness.hpp"
#include "eval/CameraBlackout.hpp"
#include "eval/Experiment.hpp"
#include "eval/ExperimentSelection.hpp"
#include "eval/RangeOcclusion.hpp"
#include "eval/YawRotation.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

ImageU8 randomImage(int h, int w, unsigned seed) {
  ImageU8 im(h, w, 3);
  std::mt19937 rng(seed);
  for (auto& v : im.data) v = static_cast<std::uint8_t>(rng() & 0xFF);
  return im;
}

Frame randomFrame() {
  Frame f;
  for (std::size_t c = 0; c < kNumCameras; ++c)
    f.cameras[c] = randomImage(8, 12, 100 + static_cast<unsigned>(c));
  f.lidar.data = {1.0f, 2.0f, 0.5f, 7.0f, 3.0f, -4.0f, 6.0f, -1.0f, 9.0f, 12.0f};
  return f;
}

TEST(CameraBlackout, BlacksOutOneCameraAndLeavesTheOthersUntouched) {
  for (std::size_t c = 0; c < kNumCameras; ++c) {
    const Frame original = randomFrame();
    Frame f = original;
    blackoutCamera(f, c);
    for (std::size_t k = 0; k < kNumCameras; ++k) {
      if (k == c) {
        EXPECT_EQ(f.cameras[k].height, original.cameras[k].height);
        for (std::uint8_t v : f.cameras[k].data) ASSERT_EQ(v, 0);
      } else {
        EXPECT_EQ(f.cameras[k].data, original.cameras[k].data) << "camera " << k << " changed";
      }
    }
    EXPECT_EQ(f.lidar.data, original.lidar.data);
  }
  Frame f = randomFrame();
  EXPECT_THROW(blackoutCamera(f, 6), Error);
}

TEST(RangeOcclusion, OccludesOneContiguousQuarterOfTheRows) {
  RangeImage im(32, 16);
  for (std::size_t i = 0; i < im.data.size(); ++i) im.data[i] = 1.0f + static_cast<float>(i);
  for (int q = 0; q < 4; ++q) {
    RangeImage r = im;
    occludeRange(r, {q, -1.0f});
    for (int row = 0; row < 32; ++row) {
      const bool occluded = row >= 8 * q && row < 8 * (q + 1);
      for (int col = 0; col < 16; ++col) {
        ASSERT_EQ(r.at(row, col), occluded ? -1.0f : im.at(row, col)) << "quarter " << q << " row " << row;
      }
    }
  }
  // The reduced test size: 8 rows, the top 2; another fill value.
  RangeImage small(8, 4, 5.0f);
  occludeRange(small, {0, 0.0f});
  for (int row = 0; row < 8; ++row) EXPECT_EQ(small.at(row, 0), row < 2 ? 0.0f : 5.0f);
  EXPECT_EQ(occludedRows(32, {}).first, 0);
  EXPECT_EQ(occludedRows(32, {}).last, 8);
  RangeImage bad(8, 4);
  EXPECT_THROW(occludeRange(bad, {4, -1.0f}), Error);
}

TEST(Brightness, EqualsPilImageEnhanceBrightness) {
  // Every value 0..255 in every channel, plus random pixels.
  ImageU8 im(24, 32, 3);
  std::mt19937 rng(7);
  for (std::size_t i = 0; i < im.data.size(); ++i)
    im.data[i] = i < 768 ? static_cast<std::uint8_t>(i % 256) : rng() & 0xFF;
  test::TempDir dir;
  test::writeBytes(dir / "in.rgb", im.data.data(), im.data.size());
  const std::vector<double> factors = {1.0, 0.8, 0.6, 0.4, 0.2, 0.55, 0.1, 0.0, 1.3, 2.5};
  std::string list;
  for (double f : factors) list += (list.empty() ? "" : ",") + std::to_string(f);
  const test::CommandResult py = test::runPython(R"PY(
import sys
from PIL import Image, ImageEnhance
folder, w, h, factors = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4].split(',')
img = Image.frombytes('RGB', (w, h), open(folder + '/in.rgb', 'rb').read())
for i, f in enumerate(factors):
    open(folder + '/out%d.rgb' % i, 'wb').write(ImageEnhance.Brightness(img).enhance(float(f)).tobytes())
print('ok')
)PY",
                                                 {dir.path().string(), "32", "24", list});
  ASSERT_EQ(py.exit_code, 0) << py.output;
  for (std::size_t i = 0; i < factors.size(); ++i) {
    ImageU8 ours = im;
    adjustBrightness(ours, factors[i]);
    const std::vector<char> pil = test::readBytes(dir / ("out" + std::to_string(i) + ".rgb"));
    ASSERT_EQ(pil.size(), ours.data.size());
    std::size_t differ = 0;
    for (std::size_t k = 0; k < pil.size(); ++k) differ += static_cast<std::uint8_t>(pil[k]) != ours.data[k];
    EXPECT_EQ(differ, 0u) << "factor " << factors[i];
  }
  EXPECT_THROW(adjustBrightness(im, -0.5), Error);
  EXPECT_THROW(adjustBrightness(im, std::nan("")), Error);
}

TEST(YawRotation, CameraSlotsAreTheNearestWholeSlots) {
  EXPECT_EQ(yawCameraSlots(0), 0);
  EXPECT_EQ(yawCameraSlots(55), 1);
  EXPECT_EQ(yawCameraSlots(110), 2);
  EXPECT_EQ(yawCameraSlots(180), 3);
  EXPECT_EQ(yawCameraSlots(250), 4);
  EXPECT_EQ(yawCameraSlots(305), 5);
  EXPECT_EQ(yawCameraSlots(360), 0);
  EXPECT_EQ(yawCameraSlots(-60), 5);
  EXPECT_EQ(yawCameraSlots(420), 1);
  EXPECT_THROW(yawCameraSlots(std::nan("")), Error);
}

TEST(YawRotation, RollsTheCamerasToTheRightSlots) {
  for (double deg : {55.0, 110.0, 180.0, 250.0, 305.0, -60.0}) {
    Frame f;
    for (std::size_t c = 0; c < kNumCameras; ++c) {
      f.cameras[c] = ImageU8(2, 2, 3, static_cast<std::uint8_t>(c));
      f.camera_substituted[c] = c == 2;
    }
    rotateFrameYaw(f, deg);
    const int k = yawCameraSlots(deg);
    for (std::size_t j = 0; j < kNumCameras; ++j) {
      const std::size_t from = (j + static_cast<std::size_t>(k)) % kNumCameras;
      EXPECT_EQ(f.cameras[j].data[0], from) << deg << " deg: slot " << j;
      EXPECT_EQ(f.camera_substituted[j], from == 2);
    }
  }
}

TEST(YawRotation, CamerasAndSweepTurnTheSameWay) {
  // A point 60 degrees to the right of the heading (nuScenes LIDAR_TOP: x right, y forward) and the
  // camera that looks there (CAM_FRONT_RIGHT) both come to the front after a 60-degree rotation.
  Frame f;
  for (std::size_t c = 0; c < kNumCameras; ++c) f.cameras[c] = ImageU8(2, 2, 3, static_cast<std::uint8_t>(c));
  const double a = 60.0 * M_PI / 180.0;
  f.lidar.data = {static_cast<float>(10 * std::sin(a)), static_cast<float>(10 * std::cos(a)), 0.0f, 1.0f,
                  0.0f};
  rotateFrameYaw(f, 60.0);
  EXPECT_NEAR(f.lidar.point(0)[0], 0.0, 1e-5);
  EXPECT_NEAR(f.lidar.point(0)[1], 10.0, 1e-5);
  EXPECT_EQ(f.cameras[0].data[0], 1) << "CAM_FRONT should now show what CAM_FRONT_RIGHT saw";
  // In the range image the point lands in the straight-ahead column.
  RangeProjectionSettings rs;
  PointCloud ahead;
  ahead.data = {0.0f, 10.0f, 0.0f, 1.0f, 0.0f};
  auto pixelOf = [&](const PointCloud& cloud) {
    const RangeImage im = RangeProjection(rs).project(cloud).image;
    for (int row = 0; row < im.height; ++row)
      for (int col = 0; col < im.width; ++col)
        if (im.at(row, col) > 0.0f) return std::make_pair(row, col);
    return std::make_pair(-1, -1);
  };
  const auto rotated = pixelOf(f.lidar), straight = pixelOf(ahead);
  ASSERT_GE(straight.first, 0);
  EXPECT_EQ(rotated.first, straight.first);
  EXPECT_LE(std::abs(rotated.second - straight.second), 1);  // ahead is a column boundary
}

TEST(YawRotation, ThreeSixtyDegreesIsTheIdentity) {
  const Frame original = randomFrame();
  Frame f = original;
  rotateFrameYaw(f, 360.0);
  for (std::size_t c = 0; c < kNumCameras; ++c) EXPECT_EQ(f.cameras[c].data, original.cameras[c].data);
  ASSERT_EQ(f.lidar.data.size(), original.lidar.data.size());
  for (std::size_t i = 0; i < f.lidar.data.size(); ++i)
    EXPECT_NEAR(f.lidar.data[i], original.lidar.data[i], 1e-5);
}

TEST(ExperimentSelection, ThePapersExperimentsByDefault) {
  const std::vector<Experiment> all = ExperimentSelection::parse("all").experiments();
  std::vector<std::string> ids;
  for (const Experiment& e : all) ids.push_back(e.id);
  const std::vector<std::string> want = {"baseline",
                                         "blackout-CAM_FRONT",
                                         "blackout-CAM_FRONT_RIGHT",
                                         "blackout-CAM_BACK_RIGHT",
                                         "blackout-CAM_BACK",
                                         "blackout-CAM_BACK_LEFT",
                                         "blackout-CAM_FRONT_LEFT",
                                         "lidar-occlusion",
                                         "brightness-1",
                                         "brightness-0.8",
                                         "brightness-0.6",
                                         "brightness-0.4",
                                         "brightness-0.2",
                                         "yaw-55",
                                         "yaw-110",
                                         "yaw-180",
                                         "yaw-250",
                                         "yaw-305",
                                         "yaw-360"};
  EXPECT_EQ(ids, want);
  EXPECT_EQ(ExperimentSelection::parse("none").experiments().size(), 1u);
  const ExperimentSelection yaw_only = ExperimentSelection::parse("yaw, day-night");
  EXPECT_TRUE(yaw_only.yaw && yaw_only.day_night && !yaw_only.brightness && !yaw_only.camera_blackout);
  EXPECT_THROW(ExperimentSelection::parse("yaw,rain"), Error);
  ExperimentSelection twice;
  twice.yaw_degrees = {55, 55};
  EXPECT_THROW(twice.experiments(), Error);
}

TEST(Experiment, IdentityAndWhichVariantsItConcerns) {
  EXPECT_TRUE(Experiment::brightness(1.0).isIdentity());
  EXPECT_FALSE(Experiment::brightness(0.8).isIdentity());
  EXPECT_FALSE(Experiment::yaw(360).isIdentity());  // the sweep is rotated (float rounding)
  EXPECT_FALSE(Experiment::cameraBlackout(0).appliesTo(Variant::LcprL));
  EXPECT_TRUE(Experiment::cameraBlackout(0).appliesTo(Variant::LcprI));
  EXPECT_FALSE(Experiment::lidarOcclusion({}).appliesTo(Variant::LcprI));
  EXPECT_TRUE(Experiment::yaw(55).appliesTo(Variant::LcprL));
  // The transform of an experiment does what its function does.
  Frame f = randomFrame();
  Experiment::cameraBlackout(3).transforms().frame(f);
  for (std::uint8_t v : f.cameras[3].data) ASSERT_EQ(v, 0);
  RangeImage r(8, 4, 2.0f);
  Experiment::lidarOcclusion({}).transforms().range(r);
  EXPECT_EQ(r.at(0, 0), -1.0f);
  EXPECT_EQ(r.at(2, 0), 2.0f);
  EXPECT_TRUE(Experiment::baseline().transforms().empty());
}

}  // namespace
}  // namespace lcpr
