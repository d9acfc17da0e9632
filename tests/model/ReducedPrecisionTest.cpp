// bfloat16 inference: the descriptor within cosine 0.999 of the float32 reference on
// every parity case and on the real keyframe; float32 paths untouched by the precision setting.
#include <gtest/gtest.h>

#include "core/Error.hpp"
#include "model/InputBatch.hpp"
#include "model/LcprNet.hpp"
#include "support/ParityFixtures.hpp"

namespace lcpr {
namespace {

constexpr double kMinCosine = 0.999;

TEST(ReducedPrecision, NamesParseAndPrint) {
  for (Precision p : {Precision::Fp32, Precision::Bf16, Precision::Auto})
    EXPECT_EQ(parsePrecision(precisionName(p)), p);
  EXPECT_THROW(parsePrecision("fp16"), Error);
  EXPECT_THROW(parsePrecision("BF16"), Error);
  EXPECT_EQ(resolvePrecision(Precision::Fp32), Precision::Fp32);
  EXPECT_EQ(resolvePrecision(Precision::Bf16), Precision::Bf16);
  EXPECT_EQ(resolvePrecision(Precision::Auto), cpuHasAvx512Bf16() ? Precision::Bf16 : Precision::Fp32);
  if (cpuHasAvx512Bf16()) {
    EXPECT_TRUE(cpuRunsBf16());
  }
}

TEST(ReducedPrecision, Bf16WithinCosine0999OnEveryParityCase) {
  for (const auto& c : test::loadParityCases()) {
    LcprNet net;
    test::makeParityWeights(*net, c.weight_seed);
    net->eval();
    if (!cpuRunsBf16()) {
      // Without AVX-512 LibTorch has no bf16 convolutions: the option is refused, clearly.
      EXPECT_THROW(net->optimiseForInference(Precision::Bf16), Error);
      continue;
    }
    net->optimiseForInference(Precision::Bf16);
    ASSERT_EQ(net->precision(), Precision::Bf16);
    const auto in = test::makeParityInputs(c);
    torch::InferenceMode guard;
    const torch::Tensor d = net->forward(in.images, in.lidar);
    ASSERT_EQ(d.scalar_type(), torch::kFloat32);
    ASSERT_EQ(d.sizes(), c.descriptor.sizes());
    EXPECT_LT((d.norm(2, 1) - 1).abs().max().item<float>(), 1e-5f);
    test::expectCosineToReference("bf16", "case " + c.name, d, c.descriptor, kMinCosine);
    EXPECT_GT(test::maxAbsDiff(d, c.descriptor), 0.0f) << c.name << ": bf16 changed nothing (not running?)";
  }
}

TEST(ReducedPrecision, Bf16WithinCosine0999OnTheRealKeyframe) {
  const auto s = test::loadParitySample();
  const InputBatch batch = test::paritySampleBatch(s);
  LcprNet net;
  test::makeParityWeights(*net, s.weight_seed);
  net->eval();
  if (!cpuRunsBf16()) {
    EXPECT_THROW(net->optimiseForInference(Precision::Bf16), Error);
    return;
  }
  net->optimiseForInference(Precision::Bf16);
  torch::InferenceMode guard;
  const torch::Tensor d = net->forward(batch.images, batch.lidar);
  test::expectCosineToReference("bf16", "real keyframe", d, s.descriptor, kMinCosine);
}

TEST(ReducedPrecision, BackToFp32AndUnfoldedPathsStayWithinParity) {
  const auto cases = test::loadParityCases();
  ASSERT_FALSE(cases.empty());
  const auto& c = cases.front();
  LcprNet net;
  test::makeParityWeights(*net, c.weight_seed);
  net->eval();
  const auto in = test::makeParityInputs(c);
  torch::InferenceMode guard;
  if (cpuRunsBf16()) {
    std::printf("[bf16] this CPU runs bf16: optimised in bf16, then back to fp32\n");
    net->setPrecision(Precision::Bf16);  // not folded yet: the plain path ignores it
    EXPECT_LT(test::maxAbsDiff(net->forward(in.images, in.lidar), c.descriptor), 1e-5f);
    net->optimiseForInference(Precision::Bf16);
    EXPECT_GT(test::maxAbsDiff(net->forward(in.images, in.lidar), c.descriptor), 1e-6f);
  } else {
    // The AVX2 counterpart: bf16 is refused and leaves the optimised fp32 network as it was.
    std::printf("[bf16] this CPU cannot run bf16 (no AVX-512): optimised in fp32, bf16 refused\n");
    net->optimiseForInference(Precision::Fp32);
    EXPECT_THROW(net->setPrecision(Precision::Bf16), Error);
    EXPECT_THROW(net->optimiseForInference(Precision::Bf16), Error);
    EXPECT_TRUE(net->batchNormFolded());
    EXPECT_EQ(net->precision(), Precision::Fp32);
  }
  net->setPrecision(Precision::Fp32);  // re-folds in float32
  EXPECT_EQ(net->precision(), Precision::Fp32);
  EXPECT_TRUE(net->batchNormFolded());
  const float diff = test::maxAbsDiff(net->forward(in.images, in.lidar), c.descriptor);
  std::printf("[bf16] back to fp32, all inference optimisations: max abs difference %.3g\n", diff);
  EXPECT_LT(diff, 1e-4f);
}

TEST(ReducedPrecision, Bf16AblationsGiveUnitDescriptorsCloseToFp32) {
  for (Variant v : {Variant::LcprI, Variant::LcprL}) {
    ModelConfig config;
    config.variant = v;
    torch::manual_seed(3);
    LcprNet net(config);
    net->eval();
    if (!cpuRunsBf16()) {
      EXPECT_THROW(net->setPrecision(Precision::Bf16), Error);
      continue;
    }
    torch::manual_seed(4);
    const torch::Tensor images = torch::randn({1, 6, 3, 64, 128});
    const torch::Tensor lidar = torch::rand({1, 1, 32, 256}) * 50;
    torch::InferenceMode guard;
    net->optimiseForInference(Precision::Fp32);
    const torch::Tensor d32 = net->forward(images, lidar);
    net->optimiseForInference(Precision::Bf16);
    const torch::Tensor d16 = net->forward(images, lidar);
    const double cosine = test::minRowCosine(d32, d16);
    std::printf("[bf16] %s (64x128 images, 32x256 range): cosine to fp32 %.6f\n", variantName(v).c_str(),
                cosine);
    EXPECT_GE(cosine, kMinCosine) << variantName(v);
  }
}

}  // namespace
}  // namespace lcpr
