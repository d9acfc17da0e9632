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

TEST(Parity, AllInferenceOptimisationsWithin1e4OnEveryCase) {
  for (const auto& c : test::loadParityCases()) {
    LcprNet net;
    test::makeParityWeights(*net, c.weight_seed);
    net->eval();
    net->optimiseForInference();
    EXPECT_TRUE(net->batchNormFolded() && net->channelsLast() && net->fastAttention());
    const auto in = test::makeParityInputs(c);
    torch::InferenceMode guard;
    const float diff = test::maxAbsDiff(net->forward(in.images, in.lidar), c.descriptor);
    std::printf("[parity] case %s, all inference optimisations: max abs difference %.3g\n", c.name.c_str(),
                diff);
    EXPECT_LT(diff, 1e-4f) << c.name;
  }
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

}  // namespace
}  // namespace lcpr
