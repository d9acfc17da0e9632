// int8 inference: the ResNet stages through oneDNN's quantised convolutions with calibrated
// activation ranges. Within cosine 0.995 of the float32 reference on every parity case and on
// the real keyframe (calibrated on other frames than those it is measured on), every variant
// and padding, and refused cleanly without a calibration.
#include <gtest/gtest.h>

#include <iostream>
#include <stdexcept>

#include "core/Error.hpp"
#include "model/BasicBlock.hpp"
#include "model/LcprNet.hpp"
#include "support/ErrorMatchers.hpp"
#include "support/ParityFixtures.hpp"

namespace lcpr {
namespace {

constexpr double kInt8MinCosine = 0.995;

/// Another frame of the same kind: the cameras rotated by one slot and the range image by a
/// sixth of its width (the vehicle turned by 60 degrees), plus noise.
std::pair<torch::Tensor, torch::Tensor> otherFrame(const torch::Tensor& images, const torch::Tensor& lidar) {
  torch::manual_seed(99);
  const torch::Tensor im = images.roll(1, 1) + 0.1 * torch::randn_like(images);
  const torch::Tensor li = lidar.roll(lidar.size(3) / 6, 3) + 0.1 * torch::randn_like(lidar);
  return {im, li};
}

/// Calibrates `net` (eval mode) on (images, lidar) and switches it to int8.
void calibrateAndQuantise(LcprNet& net, const torch::Tensor& images, const torch::Tensor& lidar) {
  torch::InferenceMode guard;
  net->optimiseForInference(Precision::Fp32);
  net->setCalibrating(true);
  net->forward(images, lidar);
  net->setCalibrating(false);
  net->optimiseForInference(Precision::Int8);
}

/// The first parity case, an eval-mode network with its weights, and its inputs.
struct FirstCase {
  test::ParityCase c;
  LcprNet net;
  test::ParityInputs in;
};
FirstCase firstCase() {
  const auto cases = test::loadParityCases();
  if (cases.empty()) throw std::runtime_error("no parity cases");
  FirstCase f{cases.front(), LcprNet(), test::makeParityInputs(cases.front())};
  test::makeParityWeights(*f.net, f.c.weight_seed);
  f.net->eval();
  return f;
}

int quantisedBlocks(LcprNet& net) {
  int n = 0;
  for (const auto& m : net->modules(/*include_self=*/false))
    if (const auto* block = m->as<BasicBlock>()) n += block->quantized() ? 1 : 0;
  return n;
}

TEST(Int8, NamesParseAndPrint) {
  EXPECT_EQ(parsePrecision("int8"), Precision::Int8);
  EXPECT_EQ(precisionName(Precision::Int8), "int8");
  EXPECT_EQ(resolvePrecision(Precision::Int8), Precision::Int8);
  // Auto never means int8 for a network alone: int8 needs a calibration.
  EXPECT_NE(resolvePrecision(Precision::Auto), Precision::Int8);
}

TEST(Int8, WithinCosine0995OnEveryParityCase) {
  for (const auto& c : test::loadParityCases()) {
    LcprNet net;
    test::makeParityWeights(*net, c.weight_seed);
    net->eval();
    const auto in = test::makeParityInputs(c);
    const auto [cal_images, cal_lidar] = otherFrame(in.images, in.lidar);
    calibrateAndQuantise(net, cal_images, cal_lidar);
    ASSERT_EQ(net->precision(), Precision::Int8);
    EXPECT_EQ(quantisedBlocks(net), 12);  // 4 image + 2 LiDAR stages (layer2_l stays fp32), two blocks each
    torch::InferenceMode guard;
    const torch::Tensor d = net->forward(in.images, in.lidar);
    ASSERT_EQ(d.scalar_type(), torch::kFloat32);
    ASSERT_EQ(d.sizes(), c.descriptor.sizes());
    EXPECT_LT((d.norm(2, 1) - 1).abs().max().item<float>(), 1e-5f);
    test::expectCosineToReference("int8", "case " + c.name, d, c.descriptor, kInt8MinCosine);
    EXPECT_GT(test::maxAbsDiff(d, c.descriptor), 1e-6f) << c.name << ": int8 changed nothing (not running?)";
  }
}

TEST(Int8, RefinedRangesLieWithinTheRecordedOnesAndStayWithinCosine0995) {
  FirstCase first = firstCase();
  const test::ParityCase& c = first.c;
  LcprNet& net = first.net;
  const test::ParityInputs& in = first.in;
  const auto [cal_images, cal_lidar] = otherFrame(in.images, in.lidar);
  torch::InferenceMode guard;
  net->optimiseForInference(Precision::Fp32);
  test::expectError([&] { net->setRefiningRanges(true); }, {"no recorded ranges to refine"});
  net->setCalibrating(true);
  net->forward(cal_images, cal_lidar);
  net->setCalibrating(false);
  const ActivationRanges recorded = net->activationRanges();
  net->setRefiningRanges(true);
  net->forward(cal_images, cal_lidar);
  net->setRefiningRanges(false);
  const ActivationRanges refined = net->activationRanges();
  ASSERT_EQ(refined.size(), recorded.size());
  int narrower = 0;
  for (const auto& [name, r] : recorded) {
    const ActivationRange& f = refined.at(name);
    // Within the recorded range widened to contain zero, and containing zero.
    EXPECT_GE(f.min, std::min(r.min, 0.0)) << name;
    EXPECT_LE(f.max, std::max(r.max, 0.0)) << name;
    EXPECT_LE(f.min, 0.0) << name;
    EXPECT_GE(f.max, 0.0) << name;
    narrower += f.max - f.min < (std::max(r.max, 0.0) - std::min(r.min, 0.0)) * (1 - 1e-6) ? 1 : 0;
  }
  std::cout << narrower << " of " << recorded.size() << " ranges narrowed\n";
  EXPECT_GT(narrower, 0);
  net->optimiseForInference(Precision::Int8);
  ASSERT_EQ(net->precision(), Precision::Int8);
  test::expectCosineToReference("int8, refined ranges", "case " + c.name, net->forward(in.images, in.lidar),
                                c.descriptor, kInt8MinCosine);
}

TEST(Int8, WithinCosine0995OnTheRealKeyframe) {
  const auto s = test::loadParitySample();
  const InputBatch batch = test::paritySampleBatch(s);
  LcprNet net;
  test::makeParityWeights(*net, s.weight_seed);
  net->eval();
  const auto [cal_images, cal_lidar] = otherFrame(batch.images, batch.lidar);
  calibrateAndQuantise(net, cal_images, cal_lidar);
  torch::InferenceMode guard;
  const torch::Tensor d = net->forward(batch.images, batch.lidar);
  test::expectCosineToReference("int8", "real keyframe", d, s.descriptor, kInt8MinCosine);
}

TEST(Int8, EveryVariantAndPaddingCloseToFp32) {
  for (Variant v : {Variant::Lcpr, Variant::LcprI, Variant::LcprL}) {
    for (bool circular : {false, true}) {
      ModelConfig config;
      config.variant = v;
      config.circular_padding = circular;
      torch::manual_seed(3);
      LcprNet net(config);
      net->eval();
      torch::manual_seed(4);
      const torch::Tensor images = torch::randn({2, 6, 3, 64, 128});
      const torch::Tensor lidar = torch::rand({2, 1, 16, 192}) * 50;
      const auto [cal_images, cal_lidar] = otherFrame(images, lidar);
      torch::InferenceMode guard;
      net->optimiseForInference(Precision::Fp32);
      const torch::Tensor d32 = net->forward(images, lidar);
      calibrateAndQuantise(net, cal_images, cal_lidar);
      const torch::Tensor d8 = net->forward(images, lidar);
      const double cosine = test::minRowCosine(d32, d8);
      std::printf("[int8] %s%s (64x128 images, 16x192 range): cosine to fp32 %.6f\n", variantName(v).c_str(),
                  circular ? ", circular padding" : "", cosine);
      EXPECT_GE(cosine, kInt8MinCosine) << variantName(v) << " circular " << circular;
      EXPECT_EQ(quantisedBlocks(net), v == Variant::Lcpr ? 12 : v == Variant::LcprI ? 8 : 4);
      // Back to float32: the optimised network again, no int8 left.
      net->optimiseForInference(Precision::Fp32);
      EXPECT_EQ(quantisedBlocks(net), 0);
      EXPECT_LT(test::maxAbsDiff(net->forward(images, lidar), d32), 1e-6f);
    }
  }
}

TEST(Int8, CircularPaddingKeepsYawInvarianceWithinInt8Rounding) {
  // With circular padding the LiDAR branch is exactly yaw-invariant for whole-column shifts of
  // the range image (lcpr-l); int8's circular padding must keep it: the same quantised values
  // rolled give the same descriptor up to the requantisation of the shifted sums.
  ModelConfig config;
  config.variant = Variant::LcprL;
  config.circular_padding = true;
  torch::manual_seed(5);
  LcprNet net(config);
  net->eval();
  torch::manual_seed(6);
  const torch::Tensor lidar = torch::rand({1, 1, 16, 256}) * 50;
  calibrateAndQuantise(net, {}, otherFrame(torch::zeros({1, 6, 3, 32, 32}), lidar).second);
  torch::InferenceMode guard;
  const torch::Tensor d = net->forward({}, lidar);
  const torch::Tensor rotated = net->forward({}, lidar.roll(64, 3));
  const double cosine = test::minRowCosine(d, rotated);
  std::printf("[int8] lcpr-l circular, range image rolled by 64 of 256 columns: cosine %.6f\n", cosine);
  EXPECT_GE(cosine, 0.9999);
}

TEST(Int8, RefusedWithoutACalibrationAndTheNetworkStaysAsItWas) {
  FirstCase first = firstCase();
  const test::ParityCase& c = first.c;
  LcprNet& net = first.net;
  const test::ParityInputs& in = first.in;
  torch::InferenceMode guard;
  net->optimiseForInference(Precision::Fp32);
  test::expectError([&] { net->optimiseForInference(Precision::Int8); },
                    {"activation range layer1_i.0.input: missing"});
  test::expectError([&] { net->setPrecision(Precision::Int8); }, {"calibrate the network first"});
  EXPECT_EQ(net->precision(), Precision::Fp32);
  EXPECT_TRUE(net->batchNormFolded());
  EXPECT_EQ(quantisedBlocks(net), 0);
  EXPECT_LT(test::maxAbsDiff(net->forward(in.images, in.lidar), c.descriptor), 1e-4f);

  // Ranges that name no block of this network, and calibration off the folded fp32 network.
  test::expectError(
      [&] {
        net->setActivationRanges({{"layer9_x.0.conv1", ActivationRange{0, 1}}});
      },
      {"layer9_x.0.conv1"});
  net->foldBatchNorm(false);
  test::expectError([&] { net->setCalibrating(true); }, {"folded float32"});

  // A range that is not finite is refused when quantising, naming it.
  net->optimiseForInference(Precision::Fp32);
  net->setCalibrating(true);
  net->forward(in.images, in.lidar);
  net->setCalibrating(false);
  ActivationRanges ranges = net->activationRanges();
  EXPECT_EQ(ranges.size(), 14u * 4 + 6);  // input, conv1, conv2, output per block; 6 downsamples
  ranges["layer3_l.1.conv2"].max = std::numeric_limits<double>::infinity();
  net->setActivationRanges(ranges);
  test::expectError([&] { net->setPrecision(Precision::Int8); }, {"layer3_l.1.conv2"});
  EXPECT_EQ(net->precision(), Precision::Fp32);
}

}  // namespace
}  // namespace lcpr
