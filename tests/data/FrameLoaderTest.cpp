#include <gtest/gtest.h>

#include "data/FrameLoader.hpp"
#include "data/NuScenesDataset.hpp"
#include "support/ErrorMatchers.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

namespace fs = std::filesystem;

NuScenesDataset keyframeDataset() {
  NuScenesOptions opts;
  opts.dataroot = test::sharedDir() / "data/nuscenes-keyframe";
  return NuScenesDataset::load(opts);
}

TEST(FrameLoader, RealKeyframeEqualsTheReferenceImages) {
  const auto ds = keyframeDataset();
  ASSERT_EQ(ds.samples.size(), 1u);
  const Frame frame = FrameLoader().load(ds.samples[0]);
  EXPECT_EQ(frame.token, "ca9a282c9e77460f8360f564131a8af5");
  EXPECT_EQ(frame.timestamp, 1532402927647951);
  EXPECT_NEAR(frame.ego_pose.translation[0], 411.30393, 1e-4);
  EXPECT_EQ(frame.lidar.size(), 34688u);
  EXPECT_FALSE(frame.lidar_substituted);
  // The six images, as the reference resizes them (parity fixture: u8 RGB HWC, camera order).
  const auto expected = test::readBytes(test::sharedDir() / "parity/images_6x256x704x3.u8");
  const std::size_t per = 256u * 704u * 3u;
  ASSERT_EQ(expected.size(), 6 * per);
  for (std::size_t c = 0; c < kNumCameras; ++c) {
    ASSERT_EQ(frame.cameras[c].height, 256);
    ASSERT_EQ(frame.cameras[c].width, 704);
    EXPECT_FALSE(frame.camera_substituted[c]);
    std::size_t differing = 0;
    for (std::size_t i = 0; i < per; ++i)
      differing += frame.cameras[c].data[i] != static_cast<std::uint8_t>(expected[c * per + i]);
    EXPECT_EQ(differing, 0u) << kCameraChannels[c];
  }
}

TEST(FrameLoader, MissingFilesAreErrorsUnlessSubstitutionIsAskedFor) {
  auto ds = keyframeDataset();
  SampleRecord rec = ds.samples[0];
  rec.cameras[2].path = "/nonexistent/CAM_BACK_RIGHT.jpg";
  rec.lidar.path = "/nonexistent/LIDAR_TOP.pcd.bin";
  test::expectError([&] { FrameLoader().load(rec); }, {"/nonexistent/LIDAR_TOP.pcd.bin"});
  FrameLoaderSettings s;
  s.substitute_missing_lidar = true;
  test::expectError([&] { FrameLoader(s).load(rec); }, {"/nonexistent/CAM_BACK_RIGHT.jpg"});
  s.cameras.substitute_missing = true;
  s.cameras.height = 64;
  s.cameras.width = 192;
  const Frame f = FrameLoader(s).load(rec);
  EXPECT_TRUE(f.lidar_substituted);
  EXPECT_TRUE(f.lidar.empty());
  EXPECT_TRUE(f.camera_substituted[2]);
  EXPECT_FALSE(f.camera_substituted[0]);
  for (auto v : f.cameras[2].data) ASSERT_EQ(v, 0);
  EXPECT_EQ(f.cameras[0].height, 64);
}

}  // namespace
}  // namespace lcpr
