// Raw files -> descriptor, through the data layer and the pipeline (the end-to-end parity
// line), and the pipeline's own guarantees: order, thread/batch independence, failures.
#include <gtest/gtest.h>

#include "core/Error.hpp"
#include "data/NuScenesDataset.hpp"
#include "pipeline/DescriptorPipeline.hpp"
#include "support/ParityFixtures.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

SampleRecord keyframe() {
  NuScenesOptions opts;
  opts.dataroot = test::sharedDir() / "data/nuscenes-keyframe";
  return NuScenesDataset::load(opts).samples.at(0);
}

LcprNet parityNet(int64_t seed) {
  LcprNet net(ModelConfig{});
  test::makeParityWeights(*net, seed);
  return net;
}

TEST(DescriptorPipeline, RealKeyframeFromRawFilesEqualsTheReference) {
  const auto expected = test::loadParitySample();
  const SampleRecord rec = keyframe();
  for (bool optimise : {false, true}) {
    DescriptorPipelineSettings s;
    s.optimise = optimise;
    DescriptorPipeline pipeline(parityNet(expected.weight_seed), s);
    const DescriptorSet set = pipeline.describe({&rec});
    ASSERT_TRUE(set.failures.empty());
    const double diff = (set.descriptors - expected.descriptor).abs().max().item<double>();
    std::cout << "real keyframe, optimise=" << optimise << ": max |diff| to real_sample.json = " << diff << "\n";
    EXPECT_LT(diff, 1e-4);
  }
}

DescriptorPipelineSettings smallSettings() {
  DescriptorPipelineSettings s;
  s.frames.loader.cameras.height = 64;
  s.frames.loader.cameras.width = 192;
  s.frames.range.height = 8;
  s.frames.range.width = 288;
  return s;
}

TEST(DescriptorPipeline, OrderAndValuesDoNotDependOnThreadsOrBatchSize) {
  const SampleRecord rec = keyframe();
  // Eight frames that differ: the sweep rotated by i * 45 degrees.
  std::vector<const SampleRecord*> samples(8, &rec);
  auto run = [&](int threads, int batch) {
    DescriptorPipelineSettings s = smallSettings();
    s.loader_threads = threads;
    s.batch_size = batch;
    s.prefetch = 3;
    DescriptorPipeline p(parityNet(3), s);
    return p.describe(samples.size(), [&](std::size_t i) {
      Frame f = p.preparer().loader().load(rec);
      for (std::size_t k = 0; k < f.lidar.size(); ++k) {  // a cheap, index-dependent change
        f.lidar.point(k)[2] += 0.05f * static_cast<float>(i);
      }
      return p.preparer().prepare(std::move(f));
    });
  };
  const DescriptorSet a = run(1, 1);
  const DescriptorSet b = run(2, 3);
  ASSERT_EQ(a.descriptors.size(0), 8);
  EXPECT_LT((a.descriptors - b.descriptors).abs().max().item<double>(), 1e-5);
  // Rows differ from each other (the frames differ), so the order is really checked.
  EXPECT_GT((a.descriptors[0] - a.descriptors[7]).abs().max().item<double>(), 1e-4);
}

TEST(DescriptorPipeline, UnreadableFramesAreSkippedAndReportedUnlessStrict) {
  SampleRecord good = keyframe();
  SampleRecord bad = good;
  bad.token = "broken-sample";
  bad.lidar.path = "/nonexistent/sweep.pcd.bin";
  std::vector<const SampleRecord*> samples = {&good, &bad, &good};
  {
    DescriptorPipeline p(parityNet(3), smallSettings());
    const DescriptorSet set = p.describe(samples);
    ASSERT_EQ(set.failures.size(), 1u);
    EXPECT_EQ(set.failures[0].index, 1u);
    EXPECT_EQ(set.failures[0].token, "broken-sample");
    EXPECT_NE(set.failures[0].message.find("/nonexistent/sweep.pcd.bin"), std::string::npos);
    EXPECT_EQ(set.valid, (std::vector<std::uint8_t>{1, 0, 1}));
    EXPECT_TRUE(torch::isnan(set.descriptors[1]).all().item<bool>());
    EXPECT_LT((set.descriptors[0] - set.descriptors[2]).abs().max().item<double>(), 1e-6);
  }
  {
    DescriptorPipelineSettings s = smallSettings();
    s.strict = true;
    DescriptorPipeline p(parityNet(3), s);
    EXPECT_THROW(p.describe(samples), Error);
  }
}

TEST(DescriptorPipeline, TransformsRunBeforeAndAfterTheProjection) {
  const SampleRecord rec = keyframe();
  DescriptorPipeline p(parityNet(3), smallSettings());
  FrameTransforms t;
  t.frame = [](Frame& f) { f.cameras[0].data.assign(f.cameras[0].data.size(), 0); };
  t.range = [](RangeImage& r) { r.data.assign(r.data.size(), -1.0f); };
  const PreparedFrame f = p.preparer().prepare(rec, t);
  for (auto v : f.cameras[0].data) ASSERT_EQ(v, 0);
  for (auto v : f.range.data) ASSERT_EQ(v, -1.0f);
  const DescriptorSet plain = p.describe({&rec});
  const DescriptorSet changed = p.describe({&rec}, t);
  EXPECT_GT((plain.descriptors - changed.descriptors).abs().max().item<double>(), 1e-4);
}

}  // namespace
}  // namespace lcpr
