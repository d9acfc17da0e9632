// Yaw rotation by whole camera slots: the cameras rolled by k slots and the range image by the
// matching k * 176 columns (paper size). With circular width padding the descriptor must not
// change; with the reference's zero padding the change is measured and printed.
#include <gtest/gtest.h>

#include "model/LcprNet.hpp"
#include "support/ParityFixtures.hpp"

namespace lcpr {
namespace {

struct YawChange {
  float max_abs = 0.0f;  ///< over k = 1..5 of max |d(k) - d(0)|
  std::vector<float> per_k;
};

YawChange measure(bool circular, bool optimised = false) {
  ModelConfig config;
  config.circular_padding = circular;
  LcprNet net(config);
  test::makeParityWeights(*net, 7);
  net->eval();
  if (optimised) net->optimiseForInference();
  torch::manual_seed(3);
  const torch::Tensor images = torch::randn({1, 6, 3, 256, 704});
  const torch::Tensor lidar = torch::randn({1, 1, 32, 1056});
  const int64_t columns_per_slot = lidar.size(3) / 6;  // 176
  torch::InferenceMode guard;
  const torch::Tensor d0 = net->forward(images, lidar);
  YawChange change;
  for (int64_t k = 1; k <= 5; ++k) {
    const torch::Tensor dk =
        net->forward(torch::roll(images, {k}, {1}), torch::roll(lidar, {k * columns_per_slot}, {3}));
    const float diff = (dk - d0).abs().max().item<float>();
    change.per_k.push_back(diff);
    change.max_abs = std::max(change.max_abs, diff);
    std::printf("[yaw] %s padding%s, k = %ld (%ld degrees): max |change| = %.3g\n",
                circular ? "circular" : "zero", optimised ? " (inference optimisations)" : "",
                static_cast<long>(k), static_cast<long>(k * 60), diff);
  }
  return change;
}

TEST(YawInvariance, CircularPaddingIsInvariantForEveryWholeSlotRotation) {
  const YawChange c = measure(true);
  ASSERT_EQ(c.per_k.size(), 5u);
  for (std::size_t i = 0; i < c.per_k.size(); ++i) EXPECT_LT(c.per_k[i], 1e-5f) << "k = " << i + 1;
}

TEST(YawInvariance, CircularPaddingStaysInvariantWithTheInferenceOptimisations) {
  const YawChange c = measure(true, true);
  EXPECT_LT(c.max_abs, 1e-5f);
}

TEST(YawInvariance, ZeroPaddingChangeIsMeasured) {
  // Not asserted (the reference is not exactly invariant); BENCHMARKS.md quotes these numbers.
  const YawChange c = measure(false);
  EXPECT_EQ(c.per_k.size(), 5u);
  std::printf("[yaw] zero padding: largest change over k = 1..5: %.3g\n", c.max_abs);
}

}  // namespace
}  // namespace lcpr
