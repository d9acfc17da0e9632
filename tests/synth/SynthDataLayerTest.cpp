// The data layer reads a generated dataset unchanged: tables,
// frames and the split protocol, through the same code paths nuScenes takes.
#include <gtest/gtest.h>

#include <set>

#include "data/FrameLoader.hpp"
#include "data/NuScenesDataset.hpp"
#include "data/SplitsFile.hpp"
#include "support/TestEnv.hpp"
#include "synth/SynthTestSupport.hpp"

namespace lcpr {
namespace {

TEST(SynthDataLayer, NuScenesReaderLoadsEverySampleWithSixImagesASweepAndAPose) {
  lcpr::test::TempDir dir;
  synth::SynthSettings s = synth::test::smallSettings(dir.path());
  synth::SynthGenerator::run(s);

  NuScenesOptions opts;
  opts.dataroot = dir.path();
  opts.require_files = true;
  const NuScenesDataset ds = NuScenesDataset::load(opts);
  ASSERT_EQ(static_cast<std::int64_t>(ds.samples.size()), s.samples());
  EXPECT_EQ(ds.scenes.size(), s.locations.size() * static_cast<std::size_t>(s.logs * s.scenes));
  const auto locs = ds.locations();
  EXPECT_EQ(std::set<std::string>(locs.begin(), locs.end()),
            std::set<std::string>(s.locations.begin(), s.locations.end()));

  FrameLoaderSettings fs;
  fs.cameras.height = 32;
  fs.cameras.width = 64;
  const FrameLoader loader(fs);
  for (const SampleRecord& rec : ds.samples) {
    const Frame f = loader.load(rec);
    ASSERT_EQ(f.lidar.size(), 34688u) << rec.token;
    for (std::size_t c = 0; c < kNumCameras; ++c) {
      ASSERT_EQ(f.cameras[c].height, 32);
      ASSERT_FALSE(f.camera_substituted[c]);
      ASSERT_EQ(rec.cameras[c].width, s.width);
      ASSERT_EQ(rec.cameras[c].height, s.height);
    }
    // The pose of the frame is the sample's LIDAR_TOP ego pose; the car drives on the ground.
    EXPECT_NEAR(f.ego_pose.translation[2], 0.0, 1e-6);
    EXPECT_EQ(f.ego_pose.translation[0], rec.x);
  }

  // The reference split protocol gives every role on the training city.
  const SplitsFile splits = SplitsFile::make(ds, s.locations[0], SplitSettings{});
  EXPECT_GT(splits.counts.database, 0u);
  EXPECT_GT(splits.counts.train, 0u);
  EXPECT_GT(splits.counts.validation, 0u);
  EXPECT_GT(splits.counts.test, 0u);
}

}  // namespace
}  // namespace lcpr
