// Train mode: BatchNorm normalises with the batch statistics and updates the running statistics
// as PyTorch does; gradients flow through the in-place forward.
#include <gtest/gtest.h>

#include "core/Error.hpp"
#include "model/BasicBlock.hpp"
#include "model/LcprNet.hpp"
#include "model/StateDictEntry.hpp"

namespace lcpr {
namespace {

// The smallest aligned resolution: cameras 32 x 64, range image 8 x 96 (NetVLAD: 12 samples).
torch::Tensor smallImages(int64_t batch) {
  return torch::randn({batch, 6, 3, 32, 64});
}
torch::Tensor smallLidar(int64_t batch) {
  return torch::randn({batch, 1, 8, 96});
}

TEST(TrainMode, UpdatesRunningStatisticsLikePyTorch) {
  torch::manual_seed(5);
  LcprNet net;
  net->train();
  const torch::Tensor images = smallImages(2), lidar = smallLidar(2);
  const torch::Tensor old_mean = net->bn1_i->running_mean.clone();
  const torch::Tensor old_var = net->bn1_i->running_var.clone();
  const torch::Tensor d = net->forward(images, lidar);
  ASSERT_EQ(d.sizes(), (std::vector<int64_t>{2, 256}));
  EXPECT_LT((d.norm(2, 1) - 1).abs().max().item<float>(), 1e-5f);

  // bn1_i: running = 0.9 running + 0.1 batch statistic (unbiased variance), over N, H, W.
  torch::NoGradGuard no_grad;
  const torch::Tensor x = net->conv1_i->forward(images.reshape({12, 3, 32, 64}));
  const torch::Tensor batch_mean = x.mean({0, 2, 3});
  const torch::Tensor batch_var = x.var({0, 2, 3}, /*unbiased=*/true);
  EXPECT_TRUE(torch::allclose(net->bn1_i->running_mean, old_mean * 0.9 + batch_mean * 0.1, 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(net->bn1_i->running_var, old_var * 0.9 + batch_var * 0.1, 1e-5, 1e-6));

  // Every BatchNorm counted the batch, except NetVLAD's bn2, which the reference never calls.
  int counters = 0;
  for (const auto& e : stateDictEntries(*net)) {
    if (e.key.size() < 19 || e.key.compare(e.key.size() - 19, 19, "num_batches_tracked") != 0) continue;
    const bool unused =
        e.key == "netvlad_i.bn2.num_batches_tracked" || e.key == "netvlad_l.bn2.num_batches_tracked";
    EXPECT_EQ(e.value.item<int64_t>(), unused ? 0 : 1) << e.key;
    ++counters;
  }
  EXPECT_EQ(counters, 81);
}

TEST(TrainMode, GradientsReachEveryUsedParameter) {
  torch::manual_seed(6);
  LcprNet net;
  net->train();
  const torch::Tensor d = net->forward(smallImages(3), smallLidar(3));
  (d * torch::randn_like(d)).sum().backward();
  for (const auto& p : net->named_parameters()) {
    // bn2 of each NetVLAD is unused by the reference's forward.
    if (p.key().find(".bn2.") != std::string::npos && p.key().rfind("netvlad", 0) == 0) {
      EXPECT_FALSE(p.value().grad().defined()) << p.key();
      continue;
    }
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
    EXPECT_TRUE(torch::isfinite(p.value().grad()).all().item<bool>()) << p.key();
    EXPECT_GT(p.value().grad().abs().sum().item<double>(), 0.0) << p.key();
  }
}

TEST(TrainMode, SwitchingToTrainDropsFoldedBatchNorm) {
  torch::manual_seed(7);
  LcprNet net;
  net->eval();
  net->foldBatchNorm();
  net->train();
  EXPECT_FALSE(net->batchNormFolded());
  const torch::Tensor before = net->layer1_i[0]->as<BasicBlock>()->bn1->running_mean.clone();
  net->forward(smallImages(2), smallLidar(2));
  // The BatchNorm modules ran (their statistics moved), not folded copies.
  EXPECT_FALSE(torch::equal(net->layer1_i[0]->as<BasicBlock>()->bn1->running_mean, before));
}

TEST(TrainMode, SingleFrameBatchIsAClearError) {
  LcprNet net;
  net->train();
  EXPECT_THROW(net->forward(smallImages(1), smallLidar(1)), Error);
  net->eval();
  torch::InferenceMode guard;
  EXPECT_EQ(net->forward(smallImages(1), smallLidar(1)).size(0), 1);
}

}  // namespace
}  // namespace lcpr
