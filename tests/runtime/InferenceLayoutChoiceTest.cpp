// The measured choice of the inference layout (--layout measured): every candidate timed, the
// fastest applied and cached, a cached entry used without timing, the descriptors unchanged.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "data/LayoutCache.hpp"
#include "model/InputBatch.hpp"
#include "pipeline/DescriptorPipeline.hpp"
#include "runtime/InferenceLayoutChoice.hpp"
#include "support/ErrorMatchers.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

/// A reduced input size (the camera width a multiple of 32, range width 6 x 96 / 4).
InputResolution smallInput() {
  InputResolution r;
  r.image_height = 32;
  r.image_width = 96;
  r.range_height = 8;
  r.range_width = 144;
  return r;
}

LcprNet randomNet() {
  torch::manual_seed(3);
  LcprNet net(ModelConfig{});
  net->eval();
  return net;
}

std::pair<torch::Tensor, torch::Tensor> someFrames(int64_t n) {
  torch::manual_seed(5);
  const InputResolution r = smallInput();
  return {torch::randn({n, 6, 3, r.image_height, r.image_width}),
          torch::rand({n, 1, r.range_height, r.range_width}) * 40.0};
}

torch::Tensor describe(LcprNet& net, const std::pair<torch::Tensor, torch::Tensor>& frames) {
  torch::NoGradGuard no_grad;
  return net->forward(frames.first, frames.second);
}

TEST(InferenceLayoutChoice, TimesEveryCandidateAppliesTheFastestAndCachesIt) {
  test::TempDir dir;
  const auto cache = dir / "layouts.json";
  LcprNet net = randomNet();
  const auto frames = someFrames(2);
  const torch::Tensor plain = describe(net, frames);

  const InferenceLayoutChoice c = InferenceLayoutChoice::choose(net, smallInput(), 2, cache, 0, 2);
  EXPECT_FALSE(c.from_cache);
  ASSERT_EQ(c.ms.size(), InferenceLayout::candidates().size());  // float32: all four, "none" too
  for (const InferenceLayout& l : InferenceLayout::candidates()) {
    ASSERT_TRUE(c.ms.count(l.name())) << l.name();
    EXPECT_GT(c.ms.at(l.name()), 0.0);
    EXPECT_LE(c.ms.at(c.layout.name()), c.ms.at(l.name()));  // the fastest was chosen
  }
  std::cout << "measured: " << c.layout.name() << " (" << c.key << ")\n";
  // The network runs it now, and keeps it for every later optimiseForInference().
  EXPECT_EQ(net->inferenceLayout().name(), c.layout.name());
  EXPECT_EQ(net->batchNormFolded(), c.layout.fold_batchnorm);
  EXPECT_EQ(net->channelsLast(), c.layout.channels_last);
  EXPECT_EQ(net->fastAttention(), c.layout.fast_attention);
  EXPECT_LT((describe(net, frames) - plain).abs().max().item<double>(), 1e-4);

  // In the file under its key; the next choice reads it instead of timing.
  const LayoutCache file = LayoutCache::read(cache, InferenceLayoutChoice::cacheKind());
  ASSERT_EQ(file.entries.count(c.key), 1u);
  EXPECT_EQ(file.entries.at(c.key).layout, c.layout.name());
  LcprNet again = randomNet();
  const InferenceLayoutChoice cached = InferenceLayoutChoice::choose(again, smallInput(), 2, cache, 0, 2);
  EXPECT_TRUE(cached.from_cache);
  EXPECT_EQ(cached.layout.name(), c.layout.name());
  EXPECT_EQ(cached.ms, file.entries.at(c.key).ms);
  EXPECT_EQ(again->inferenceLayout().name(), c.layout.name());
}

TEST(InferenceLayoutChoice, ACachedEntryDecidesWithoutTimingAndThePipelineKeepsIt) {
  test::TempDir dir;
  const auto cache = dir / "layouts.json";
  LcprNet net = randomNet();
  // A cache that says the plain network is the fastest here (what it would say on a CPU where
  // no speed-up pays): the choice follows it, and so does the descriptor pipeline.
  LayoutCache forced;
  forced.entries[InferenceLayoutChoice::keyOf(net, smallInput(), 1)] = {"none",
                                                                        {{"none", 1.0}, {"BN folded", 2.0}}};
  forced.write(cache);
  const InferenceLayoutChoice c = InferenceLayoutChoice::choose(net, smallInput(), 1, cache);
  EXPECT_TRUE(c.from_cache);
  EXPECT_EQ(c.layout.name(), "none");
  EXPECT_FALSE(net->batchNormFolded());
  EXPECT_FALSE(net->channelsLast());

  DescriptorPipelineSettings s;
  s.frames.loader.cameras.height = smallInput().image_height;
  s.frames.loader.cameras.width = smallInput().image_width;
  s.frames.range.height = smallInput().range_height;
  s.frames.range.width = smallInput().range_width;
  DescriptorPipeline pipeline(net, s);
  pipeline.prepareNetwork();  // the optimise step re-applies the network's layout
  EXPECT_FALSE(net->batchNormFolded());
  EXPECT_FALSE(net->channelsLast());
  EXPECT_FALSE(net->fastAttention());

  // Another input size, batch or thread count is another key: measured, not read.
  const InferenceLayoutChoice other = InferenceLayoutChoice::choose(net, smallInput(), 2, cache, 0, 1);
  EXPECT_FALSE(other.from_cache);
  EXPECT_NE(other.key, c.key);
  EXPECT_EQ(LayoutCache::read(cache, InferenceLayoutChoice::cacheKind()).entries.size(), 2u);
}

TEST(InferenceLayoutChoice, AtInt8OnlyTheFoldedCandidatesAreTimed) {
  LcprNet net = randomNet();
  const auto frames = someFrames(1);
  {
    torch::NoGradGuard no_grad;
    net->optimiseForInference(Precision::Fp32);
    net->setCalibrating(true);
    net->forward(frames.first, frames.second);
    net->setCalibrating(false);
    net->optimiseForInference(Precision::Int8);
  }
  const torch::Tensor before = describe(net, frames);
  const InferenceLayoutChoice c = InferenceLayoutChoice::choose(net, smallInput(), 1, "", 0, 1);
  EXPECT_FALSE(c.from_cache);
  EXPECT_NE(c.key.find(" int8 "), std::string::npos) << c.key;
  // int8 runs on the folded path only: an unfolded candidate would time float32.
  EXPECT_EQ(c.ms.count("none"), 0u);
  EXPECT_EQ(c.ms.size(), InferenceLayout::candidates().size() - 1);
  EXPECT_TRUE(c.layout.fold_batchnorm);
  EXPECT_EQ(net->precision(), Precision::Int8);
  const torch::Tensor after = describe(net, frames);
  const double cosine = (before * after).sum().item<double>();
  std::cout << "int8 descriptor before / after the choice: cosine " << cosine << "\n";
  EXPECT_GT(cosine, 0.999);
}

TEST(InferenceLayoutChoice, ACorruptCacheFailsBeforeAnyTiming) {
  test::TempDir dir;
  const auto cache = dir / "layouts.json";
  test::writeText(cache, "{\"format\": \"lcpr-layout-cache\", \"version\": 1, \"entries\": []}");
  LcprNet net = randomNet();
  test::expectError([&] { InferenceLayoutChoice::choose(net, smallInput(), 1, cache); },
                    {cache.string(), "\"entries\"", "remove it to measure"});
  EXPECT_FALSE(net->batchNormFolded());  // untouched
}

}  // namespace
}  // namespace lcpr
