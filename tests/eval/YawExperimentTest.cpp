// The yaw experiment end to end on the real keyframe: with circular padding the network's
// descriptor is (nearly) unchanged by a 180-degree rotation of the query, which rolls the cameras
// by three whole slots and rotates the sweep before projection.
#include <gtest/gtest.h>

#include "data/NuScenesDataset.hpp"
#include "eval/Experiment.hpp"
#include "pipeline/DescriptorPipeline.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

double rotationChange(bool circular, double degrees, double* other_frame) {
  NuScenesOptions opts;
  opts.dataroot = test::sharedDir() / "data/nuscenes-keyframe";
  const SampleRecord rec = NuScenesDataset::load(opts).samples.at(0);
  torch::manual_seed(11);
  ModelConfig config;
  config.circular_padding = circular;
  DescriptorPipelineSettings s;
  s.frames.loader.cameras.height = 64;
  s.frames.loader.cameras.width = 192;
  s.frames.range.height = 8;
  s.frames.range.width = 288;
  DescriptorPipeline pipeline(LcprNet(config), s);
  const Frame frame = pipeline.preparer().loader().load(rec);
  const torch::Tensor base = pipeline.describeOne(pipeline.preparer().prepare(frame));
  const torch::Tensor turned =
      pipeline.describeOne(pipeline.preparer().prepare(frame, Experiment::yaw(degrees).transforms()));
  // A different place for scale: the sweep lifted by 2 m and the cameras darkened.
  Frame moved = frame;
  for (std::size_t i = 0; i < moved.lidar.size(); ++i) moved.lidar.point(i)[2] += 2.0f;
  const torch::Tensor other =
      pipeline.describeOne(pipeline.preparer().prepare(moved, Experiment::brightness(0.3).transforms()));
  *other_frame = (other - base).norm().item<double>();
  return (turned - base).norm().item<double>();
}

TEST(YawExperiment, CircularPaddingMakesA180DegreeTurnNearlyInvisible) {
  double other = 0.0;
  const double circular = rotationChange(true, 180.0, &other);
  double other_zero = 0.0;
  const double zero = rotationChange(false, 180.0, &other_zero);
  std::cout << "L2 change of the descriptor by a 180-degree turn: circular padding " << circular
            << ", zero padding " << zero << "; another frame: " << other << "\n";
  // Whole-slot roll of the cameras is exact; the sweep's 180-degree rotation moves a few points
  // across a column boundary (float rounding of the rotated coordinates), nothing more.
  EXPECT_LT(circular, 0.02);
  EXPECT_GT(other, 10.0 * circular);
}

TEST(YawExperiment, ThreeSixtyDegreesLeavesTheDescriptorUnchanged) {
  double other = 0.0;
  EXPECT_LT(rotationChange(false, 360.0, &other), 1e-3);
}

}  // namespace
}  // namespace lcpr
