// The training step's loss goes down: Adam steps on one fixed batch (query, a positive that is
// the query slightly changed, six unrelated negatives) reduce the reference's triplet loss for
// each variant, and every branch receives gradients. A broken backward pass (a detached branch,
// a wrong sign, frozen parameters) fails here in seconds, before any learning run.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "model/LcprNet.hpp"
#include "train/TripletLoss.hpp"

namespace lcpr {
namespace {

/// A batch in the reference's layout: 6 negatives, the positive, the query (8 frames at 32x32 /
/// 8x48). The positive is the query with a little noise, the negatives are other scenes.
std::pair<torch::Tensor, torch::Tensor> fixedBatch() {
  torch::manual_seed(11);
  torch::Tensor images = torch::randn({8, 6, 3, 32, 32});
  torch::Tensor lidar = torch::rand({8, 1, 8, 48}) * 40;
  images[6] = images[7] + 0.05 * torch::randn({6, 3, 32, 32});
  lidar[6] = lidar[7] + 0.2 * torch::randn({1, 8, 48});
  return {images, lidar};
}

double gradientNorm(LcprNetImpl& net, const std::string& prefix) {
  double sum = 0.0;
  for (const auto& p : net.named_parameters())
    if (p.key().rfind(prefix, 0) == 0 && p.value().grad().defined())
      sum += p.value().grad().pow(2).sum().item<double>();
  return std::sqrt(sum);
}

// Margin 1 instead of the reference's 0.5: with random weights a LiDAR-only descriptor may
// already separate random negatives by 0.5, leaving nothing to reduce.
constexpr double kMargin = 1.0;

TEST(TripletStep, AdamStepsReduceTheLossOnAFixedBatch) {
  const auto [images, lidar] = fixedBatch();
  for (Variant v : {Variant::Lcpr, Variant::LcprI, Variant::LcprL}) {
    ModelConfig config;
    config.variant = v;
    torch::manual_seed(3);
    LcprNet net(config);
    net->train();
    torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-4));
    double first = 0.0, last = 0.0;
    for (int step = 0; step < 8; ++step) {
      adam.zero_grad();
      const torch::Tensor loss = tripletLoss(net->forward(images, lidar), kMargin);
      last = loss.item<double>();
      if (step == 0) {
        first = last;
        loss.backward();
        if (v != Variant::LcprL) {
          EXPECT_GT(gradientNorm(*net, "layer1_i."), 0.0) << variantName(v);
        }
        if (v != Variant::LcprI) {
          EXPECT_GT(gradientNorm(*net, "layer2_l."), 0.0) << variantName(v);
        }
        if (v == Variant::Lcpr) {
          EXPECT_GT(gradientNorm(*net, "fusion1."), 0.0);
        }
        EXPECT_GT(gradientNorm(*net, "eca."), 0.0) << variantName(v);
      } else {
        loss.backward();
      }
      adam.step();
    }
    std::printf("[triplet step] %s: loss %.4f -> %.4f after 7 Adam steps (lr 1e-4, margin 1)\n",
                variantName(v).c_str(), first, last);
    EXPECT_GT(first, 0.05) << variantName(v) << ": nothing to learn from the batch";
    EXPECT_LT(last, 0.5 * first) << variantName(v);
  }
}

}  // namespace
}  // namespace lcpr
