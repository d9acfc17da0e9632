// torchvision's ResNet-18 state dict as the initialisation of LCPR's two ResNet branches.
#include <gtest/gtest.h>

#include "CheckpointTestUtil.hpp"
#include "checkpoint/CheckpointReader.hpp"
#include "checkpoint/ResNetInit.hpp"
#include "checkpoint/StateDict.hpp"
#include "core/Error.hpp"

namespace lcpr {
namespace {

std::string resnetKeyOf(const std::string& key) {
  for (const char* head : {"conv1", "bn1", "layer1", "layer2", "layer3", "layer4"})
    for (const char* suffix : {"_i.", "_l."})
      if (key.rfind(std::string(head) + suffix, 0) == 0)
        return head + key.substr(std::string(head).size() + 2);
  return "";
}

TEST(ResNetInit, CopiesTheImageBranchAndStages2To4IntoTheLidarBranch) {
  auto net = test::keyedModule(test::lcprKeys(), 12);
  const PyValue before = StateDict::of(*net);
  std::map<std::string, at::Tensor> kept;
  for (const auto& [k, v] : before.asDict().items) kept[k.asString()] = v.asTensor().clone();

  const auto report = ResNetInit::applyFile(*net, test::pytorchFiles() / "resnet18.pth");
  EXPECT_EQ(report.image_keys, 120u);  // conv1 1 + bn1 5 + layer1 24 + layer2..4 3 x 30
  EXPECT_EQ(report.lidar_keys, 90u);
  EXPECT_EQ(report.initialised.size(), 210u);
  EXPECT_EQ(report.untouched_keys, 573u - 210u);
  EXPECT_EQ(report.ignored, (std::vector<std::string>{"fc.weight", "fc.bias"}));
  EXPECT_TRUE(report.defaulted.empty());

  const PyValue resnet = CheckpointReader::read(test::pytorchFiles() / "resnet18.pth").root;
  const PyValue after = StateDict::of(*net);
  for (const auto& [k, v] : after.asDict().items) {
    const std::string key = k.asString();
    const std::string src = resnetKeyOf(key);
    if (src.empty())
      EXPECT_TRUE(torch::equal(v.asTensor(), kept[key])) << key << " changed";
    else
      EXPECT_TRUE(torch::equal(v.asTensor(), resnet.at(src).asTensor())) << key << " from " << src;
  }
}

TEST(ResNetInit, OldTorchvisionFilesWithoutCountersGetZeroCounters) {
  auto net = test::keyedModule(test::lcprKeys(), 13);
  const auto report = ResNetInit::applyFile(*net, test::pytorchFiles() / "resnet18_old.pth");
  EXPECT_EQ(report.initialised.size(), 210u);
  EXPECT_EQ(report.defaulted.size(), 20u + 15u);  // BatchNorms: 20 in the image branch, 15 in the LiDAR one
  EXPECT_EQ(
      StateDict::of(*net).at("layer3_l.0.downsample.1.num_batches_tracked").asTensor().item<std::int64_t>(),
      0);
}

TEST(ResNetInit, AnImageOnlyNetworkGetsOnlyTheImageBranch) {
  std::vector<test::KeyRow> rows;
  for (const auto& r : test::lcprKeys())
    if (r.key.find("_l.") == std::string::npos) rows.push_back(r);
  auto net = test::keyedModule(rows, 14);
  const auto report = ResNetInit::applyFile(*net, test::pytorchFiles() / "resnet18.pth");
  EXPECT_EQ(report.image_keys, 120u);
  EXPECT_EQ(report.lidar_keys, 0u);
}

TEST(ResNetInit, ForeignKeysAndMissingKeysAreErrors) {
  auto net = test::keyedModule(test::lcprKeys(), 15);
  try {
    ResNetInit::applyFile(*net, test::pytorchFiles() / "resnet_foreign_keys.pth");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("resnet_foreign_keys.pth"), std::string::npos) << m;
    EXPECT_NE(m.find("layer1.0.conv3.weight (no layer1_i.0.conv3.weight in the network)"), std::string::npos)
        << m;
    EXPECT_NE(m.find("head.bias"), std::string::npos) << m;
  }
  try {  // without layer4 the branches are not covered
    ResNetInit::applyFile(*net, test::pytorchFiles() / "resnet18_no_layer4.pth");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    // The 10 BatchNorm counters of the 60 keys are not missing: the file has no _metadata, so
    // PyTorch's rule fills them in.
    EXPECT_NE(m.find("50 missing: layer4_i.0.conv1.weight [512, 256, 3, 3]"), std::string::npos) << m;
    EXPECT_NE(m.find("layer4_l.1.bn2.running_var [512]"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace lcpr
