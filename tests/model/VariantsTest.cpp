// The ablations LCPR-I and LCPR-L: one branch, no fusion, one NetVLAD widened to 256.
#include <gtest/gtest.h>

#include "core/Error.hpp"
#include "model/LcprNet.hpp"
#include "model/StateDictEntry.hpp"

namespace lcpr {
namespace {

std::map<std::string, std::vector<int64_t>> shapes(const torch::nn::Module& m) {
  std::map<std::string, std::vector<int64_t>> out;
  for (const auto& e : stateDictEntries(m)) out[e.key] = e.value.sizes().vec();
  return out;
}

void expectUnitRows(const torch::Tensor& d, int64_t batch) {
  ASSERT_EQ(d.sizes(), (std::vector<int64_t>{batch, 256}));
  EXPECT_LT((d.norm(2, 1) - 1).abs().max().item<float>(), 1e-5f);
  EXPECT_TRUE(torch::isfinite(d).all().item<bool>());
}

TEST(Variants, NamesParseAndPrint) {
  for (Variant v : {Variant::Lcpr, Variant::LcprI, Variant::LcprL})
    EXPECT_EQ(parseVariant(variantName(v)), v);
  EXPECT_THROW(parseVariant("lcpr-x"), Error);
}

TEST(Variants, ImageOnlyKeepsTheImageBranchNamesAndWidensNetVLAD) {
  ModelConfig config;
  config.variant = Variant::LcprI;
  LcprNet net(config);
  const auto s = shapes(*net);
  for (const auto& [key, shape] : s) {
    const bool image = key.rfind("conv1_i.", 0) == 0 || key.rfind("bn1_i.", 0) == 0 ||
                       key.rfind("layer", 0) == 0 || key.rfind("v_conv_i.", 0) == 0 ||
                       key.rfind("netvlad_i.", 0) == 0 || key.rfind("eca.", 0) == 0;
    EXPECT_TRUE(image) << key;
    EXPECT_EQ(key.find("_l."), std::string::npos) << key;
  }
  EXPECT_EQ(s.at("netvlad_i.hidden1_weights"), (std::vector<int64_t>{8192, 256}));
  EXPECT_EQ(s.at("netvlad_i.context_gating.gating_weights"), (std::vector<int64_t>{256, 256}));
  EXPECT_EQ(s.at("netvlad_i.bn2.weight"), (std::vector<int64_t>{256}));
  EXPECT_EQ(s.count("fusion1.atten.w_q.weight"), 0u);
}

TEST(Variants, LidarOnlyKeepsTheLidarBranchNamesAndWidensNetVLAD) {
  ModelConfig config;
  config.variant = Variant::LcprL;
  LcprNet net(config);
  const auto s = shapes(*net);
  for (const auto& [key, shape] : s) {
    const bool lidar = key.rfind("conv_l.", 0) == 0 || key.rfind("layer2_l.", 0) == 0 ||
                       key.rfind("layer3_l.", 0) == 0 || key.rfind("layer4_l.", 0) == 0 ||
                       key.rfind("v_conv_l.", 0) == 0 || key.rfind("netvlad_l.", 0) == 0 ||
                       key.rfind("eca.", 0) == 0;
    EXPECT_TRUE(lidar) << key;
  }
  EXPECT_EQ(s.at("netvlad_l.hidden1_weights"), (std::vector<int64_t>{8192, 256}));
  EXPECT_EQ(s.count("conv1_i.weight"), 0u);
}

TEST(Variants, AblationsGiveUnitNorm256DOutputsFromTheirOwnInputOnly) {
  torch::manual_seed(9);
  const torch::Tensor images = torch::randn({2, 6, 3, 64, 128});
  const torch::Tensor lidar = torch::randn({2, 1, 16, 192});
  ModelConfig ci, cl;
  ci.variant = Variant::LcprI;
  cl.variant = Variant::LcprL;
  LcprNet net_i(ci), net_l(cl);
  net_i->eval();
  net_l->eval();
  torch::InferenceMode guard;
  const torch::Tensor di = net_i->forward(images, torch::Tensor());
  const torch::Tensor dl = net_l->forward(torch::Tensor(), lidar);
  expectUnitRows(di, 2);
  expectUnitRows(dl, 2);
  // The other modality is ignored.
  EXPECT_TRUE(torch::equal(net_i->forward(images, lidar * 3), di));
  EXPECT_TRUE(torch::equal(net_l->forward(images * 3, lidar), dl));
  // The lidar-only network has no alignment constraint with the (absent) images.
  expectUnitRows(net_l->forward(torch::Tensor(), torch::randn({1, 1, 8, 64})), 1);
}

TEST(Variants, FullModelAtReducedSizeGivesUnitRows) {
  torch::manual_seed(10);
  LcprNet net;
  net->eval();
  torch::InferenceMode guard;
  expectUnitRows(net->forward(torch::randn({3, 6, 3, 64, 128}), torch::randn({3, 1, 16, 192})), 3);
}

}  // namespace
}  // namespace lcpr
