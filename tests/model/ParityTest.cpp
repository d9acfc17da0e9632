// The network against the reference implementation's own outputs (../shared/parity).
#include <gtest/gtest.h>

#include "model/InputBatch.hpp"
#include "model/LcprNet.hpp"
#include "support/ParityFixtures.hpp"

namespace lcpr {
namespace {

TEST(Parity, EveryRandomInputCaseWithin1e5) {
  const auto cases = test::loadParityCases();
  ASSERT_GE(cases.size(), 2u);
  for (const auto& c : cases) {
    LcprNet net;
    test::makeParityWeights(*net, c.weight_seed);
    net->eval();
    const auto in = test::makeParityInputs(c);
    torch::InferenceMode guard;
    const torch::Tensor d = net->forward(in.images, in.lidar);
    ASSERT_EQ(d.sizes(), c.descriptor.sizes()) << c.name;
    const float diff = test::maxAbsDiff(d, c.descriptor);
    std::printf("[parity] case %s: max abs difference %.3g\n", c.name.c_str(), diff);
    EXPECT_LT(diff, 1e-5f) << c.name;
  }
}

TEST(Parity, FoldedBatchNormWithin1e4OnEveryCase) {
  for (const auto& c : test::loadParityCases()) {
    LcprNet net;
    test::makeParityWeights(*net, c.weight_seed);
    net->eval();
    net->foldBatchNorm();
    ASSERT_TRUE(net->batchNormFolded());
    const auto in = test::makeParityInputs(c);
    torch::InferenceMode guard;
    const float diff = test::maxAbsDiff(net->forward(in.images, in.lidar), c.descriptor);
    std::printf("[parity] case %s, BatchNorm folded: max abs difference %.3g\n", c.name.c_str(), diff);
    EXPECT_LT(diff, 1e-4f) << c.name;
  }
}

TEST(Parity, ChannelsLastWithin1e5AndWithFoldingWithin1e4OnEveryCase) {
  for (const auto& c : test::loadParityCases()) {
    LcprNet net;
    test::makeParityWeights(*net, c.weight_seed);
    net->eval();
    net->setChannelsLast(true);
    const auto in = test::makeParityInputs(c);
    torch::InferenceMode guard;
    const float diff = test::maxAbsDiff(net->forward(in.images, in.lidar), c.descriptor);
    net->foldBatchNorm();
    const float diff_folded = test::maxAbsDiff(net->forward(in.images, in.lidar), c.descriptor);
    std::printf("[parity] case %s, channels-last: max abs difference %.3g, and BatchNorm folded: %.3g\n",
                c.name.c_str(), diff, diff_folded);
    EXPECT_LT(diff, 1e-5f) << c.name;
    EXPECT_LT(diff_folded, 1e-4f) << c.name;
  }
}

TEST(Parity, EveryCpusInferenceLayoutWithin1e4OnEveryCase) {
  // Both layouts run on any CPU (only their speed differs), so both are checked on every machine.
  for (const bool avx512 : {true, false}) {
    const InferenceLayout layout = InferenceLayout::forCpu(avx512);
    for (const auto& c : test::loadParityCases()) {
      LcprNet net;
      test::makeParityWeights(*net, c.weight_seed);
      net->eval();
      net->optimiseForInference(layout);
      EXPECT_EQ(net->batchNormFolded(), layout.fold_batchnorm);
      EXPECT_EQ(net->channelsLast(), layout.channels_last);
      EXPECT_EQ(net->fastAttention(), layout.fast_attention);
      const auto in = test::makeParityInputs(c);
      torch::InferenceMode guard;
      const float diff = test::maxAbsDiff(net->forward(in.images, in.lidar), c.descriptor);
      std::printf("[parity] case %s, %s (the %s layout): max abs difference %.3g\n", c.name.c_str(),
                  layout.name().c_str(), avx512 ? "AVX-512" : "AVX2", diff);
      EXPECT_LT(diff, 1e-4f) << c.name << ", " << layout.name();
    }
  }
}

TEST(Parity, OptimiseForInferenceAppliesThisCpusLayout) {
  const InferenceLayout avx512 = InferenceLayout::forCpu(true), avx2 = InferenceLayout::forCpu(false);
  EXPECT_EQ(avx512.name(), "BN folded + channels-last + fast attention");
  EXPECT_EQ(avx2.name(), "BN folded");
  const bool here = cpuRunsBf16();
  std::printf("[layout] this CPU %s AVX-512: %s\n", here ? "has" : "has no",
              InferenceLayout::forThisCpu().name().c_str());
  LcprNet net;
  net->eval();
  net->optimiseForInference();
  const InferenceLayout& want = here ? avx512 : avx2;
  EXPECT_EQ(net->batchNormFolded(), want.fold_batchnorm);
  EXPECT_EQ(net->channelsLast(), want.channels_last);
  EXPECT_EQ(net->fastAttention(), want.fast_attention);
  // Switching back to the plain layout drops every speed-up.
  net->optimiseForInference(InferenceLayout{false, false, false, "plain"});
  EXPECT_FALSE(net->batchNormFolded() || net->channelsLast() || net->fastAttention());
}

TEST(Parity, RealKeyframeFromTheShippedPreprocessedInputs) {
  // The reference's own resized images and range image of the real keyframe, through our input
  // helpers (normalisation) and the network: the reference descriptor of real_sample.json.
  const auto s = test::loadParitySample();
  const InputBatch batch = test::paritySampleBatch(s);

  LcprNet net;
  test::makeParityWeights(*net, s.weight_seed);
  net->eval();
  torch::InferenceMode guard;
  const torch::Tensor d = net->forward(batch.images, batch.lidar);
  const float diff = test::maxAbsDiff(d, s.descriptor);
  std::printf("[parity] real keyframe (preprocessed fixture inputs): max abs difference %.3g\n", diff);
  EXPECT_LT(diff, 1e-5f);
}

TEST(Parity, ChannelsLastInputBatchesGiveTheSameBitsInEitherNetworkLayout) {
  // The input pipeline writes the images in the network's layout (InputBatch channels_last): for a
  // channels-last network that replaces the network's own reorder, for a contiguous one the
  // network reorders them; the descriptors must not change by a bit either way.
  const auto s = test::loadParitySample();
  const InputBatch planar = test::paritySampleBatch(s), interleaved = test::paritySampleBatch(s, true);
  ASSERT_TRUE(interleaved.channelsLast());
  LcprNet net;
  test::makeParityWeights(*net, s.weight_seed);
  net->eval();
  torch::InferenceMode guard;
  for (const bool channels_last : {false, true}) {
    net->setChannelsLast(channels_last);
    const torch::Tensor a = net->forward(planar.images, planar.lidar);
    const torch::Tensor b = net->forward(interleaved.images, interleaved.lidar);
    EXPECT_TRUE(torch::equal(a, b)) << "network channels-last " << channels_last << ": max difference "
                                    << test::maxAbsDiff(a, b);
    EXPECT_LT(test::maxAbsDiff(b, s.descriptor), 1e-5f);
  }
}

}  // namespace
}  // namespace lcpr
