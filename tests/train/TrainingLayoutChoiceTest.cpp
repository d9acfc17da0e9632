// The measured choice of the training step's layout (lcpr train --layout measured): the candidates
// by precision, every candidate timed and the fastest taken and cached, a cached entry used
// without timing, a corrupt cache refused before any timing, LibTorch's generator left as it was.
#include <gtest/gtest.h>
#include <signal.h>
#include <torch/torch.h>

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "core/StopRequest.hpp"
#include "data/LayoutCache.hpp"
#include "support/ErrorMatchers.hpp"
#include "support/TestEnv.hpp"
#include "train/TrainingLayoutChoice.hpp"

namespace lcpr {
namespace {

/// The trainer's smallest test size (camera width a multiple of 32, range width 6 x 64 / 4).
InputResolution smallInput() {
  InputResolution r;
  r.image_height = 32;
  r.image_width = 64;
  r.range_height = 8;
  r.range_width = 96;
  return r;
}

/// A float32 step with the one-pass Adam (what the trainer's base choice holds besides the layout).
TrainingSpeedups fp32Base() {
  TrainingSpeedups s = TrainingSpeedups::none();
  s.fused_adam = true;
  return s;
}

std::set<std::string> namesOf(const std::vector<TrainingSpeedups>& candidates) {
  std::set<std::string> out;
  for (const TrainingSpeedups& s : candidates) out.insert(TrainingLayoutChoice::layoutName(s));
  return out;
}

TEST(TrainingLayoutChoice, TheCandidatesAreTheLayoutsAndAttentionsThatRunAtThePrecision) {
  const std::set<std::string> four = {"nchw", "channels-last", "nchw + oneDNN attention",
                                      "channels-last + oneDNN attention"};
  const std::set<std::string> two = {"nchw", "channels-last"};
  EXPECT_EQ(namesOf(TrainingLayoutChoice::candidates(fp32Base(), true)), four);
  EXPECT_EQ(namesOf(TrainingLayoutChoice::candidates(fp32Base(), false)), two);  // --torch-attention
  TrainingSpeedups bf16 = fp32Base();
  bf16.bf16_autocast = true;  // the attention runs LibTorch's bfloat16 products under autocast
  EXPECT_EQ(namesOf(TrainingLayoutChoice::candidates(bf16, true)), two);
  for (const TrainingSpeedups& s : TrainingLayoutChoice::candidates(bf16, true)) {
    EXPECT_TRUE(s.bf16_autocast);
    EXPECT_TRUE(s.fused_adam);
  }
  for (const std::string& name : four) EXPECT_TRUE(TrainingLayoutChoice::cacheKind().is_candidate(name));
  EXPECT_FALSE(TrainingLayoutChoice::cacheKind().is_candidate("BN folded"));
  EXPECT_STREQ(TrainingLayoutChoice::cacheKind().file_name, "training-layouts.json");
}

TEST(TrainingLayoutChoice, TimesEveryCandidateTakesTheFastestAndCachesIt) {
  test::TempDir dir;
  const auto cache = dir / "training-layouts.json";
  // LibTorch's default generator: the same draws after the measurement as without it.
  torch::manual_seed(7);
  const torch::Tensor expected = torch::rand({8});
  torch::manual_seed(7);
  const TrainingLayoutChoice c =
      TrainingLayoutChoice::choose(ModelConfig{}, smallInput(), 3, fp32Base(), true, cache, 0, 1);
  EXPECT_TRUE(torch::equal(torch::rand({8}), expected));

  EXPECT_FALSE(c.from_cache);
  ASSERT_EQ(c.ms.size(), 4u);
  for (const TrainingSpeedups& s : TrainingLayoutChoice::candidates(fp32Base(), true)) {
    const std::string name = TrainingLayoutChoice::layoutName(s);
    ASSERT_TRUE(c.ms.count(name)) << name;
    EXPECT_GT(c.ms.at(name), 0.0);
    EXPECT_LE(c.ms.at(TrainingLayoutChoice::layoutName(c.speedups)), c.ms.at(name));  // the fastest
  }
  EXPECT_TRUE(c.speedups.fused_adam);
  EXPECT_FALSE(c.speedups.bf16_autocast);
  std::cout << "measured: " << TrainingLayoutChoice::layoutName(c.speedups) << " (" << c.key << ")\n";
  EXPECT_NE(c.key.find(" fp32 | image 32x64 range 8x96 | frames 3 | threads "), std::string::npos) << c.key;

  // In the file under its key; the next choice reads it instead of timing.
  const LayoutCache file = LayoutCache::read(cache, TrainingLayoutChoice::cacheKind());
  ASSERT_EQ(file.entries.count(c.key), 1u);
  EXPECT_EQ(file.entries.at(c.key).layout, TrainingLayoutChoice::layoutName(c.speedups));
  const TrainingLayoutChoice cached =
      TrainingLayoutChoice::choose(ModelConfig{}, smallInput(), 3, fp32Base(), true, cache, 0, 1);
  EXPECT_TRUE(cached.from_cache);
  EXPECT_EQ(TrainingLayoutChoice::layoutName(cached.speedups), TrainingLayoutChoice::layoutName(c.speedups));
  EXPECT_EQ(cached.ms, c.ms);
}

TEST(TrainingLayoutChoice, ACachedEntryDecidesWithoutTimingAndAnotherKeyIsMeasured) {
  test::TempDir dir;
  const auto cache = dir / "training-layouts.json";
  // A cache that says the plain layout is the fastest here (what it would say on a CPU where
  // neither channels-last nor the attention's convolutions pay): the choice follows it.
  const std::string key = TrainingLayoutChoice::keyOf(ModelConfig{}, smallInput(), 3, fp32Base(), true);
  LayoutCache forced;
  forced.entries[key] = {"nchw", {{"nchw", 1.0}, {"channels-last", 2.0}}};
  forced.write(cache);
  const TrainingLayoutChoice c =
      TrainingLayoutChoice::choose(ModelConfig{}, smallInput(), 3, fp32Base(), true, cache);
  EXPECT_TRUE(c.from_cache);
  EXPECT_FALSE(c.speedups.channels_last);
  EXPECT_FALSE(c.speedups.conv_attention);
  EXPECT_DOUBLE_EQ(c.ms.at("nchw"), 1.0);

  // Without the attention's convolutions (--torch-attention) it is another key, with two candidates.
  const TrainingLayoutChoice other =
      TrainingLayoutChoice::choose(ModelConfig{}, smallInput(), 3, fp32Base(), false, cache, 0, 1);
  EXPECT_FALSE(other.from_cache);
  EXPECT_NE(other.key, key);
  EXPECT_EQ(other.ms.size(), 2u);
  EXPECT_FALSE(other.speedups.conv_attention);
  EXPECT_EQ(LayoutCache::read(cache, TrainingLayoutChoice::cacheKind()).entries.size(), 2u);
}

TEST(TrainingLayoutChoice, WithoutFusionBlocksOnlyTheLayoutsAreTimed) {
  // LCPR-I (and LCPR-L) have no attention: its convolutions would time the same step twice.
  ModelConfig image_only;
  image_only.variant = Variant::LcprI;
  const TrainingLayoutChoice c =
      TrainingLayoutChoice::choose(image_only, smallInput(), 3, fp32Base(), true, "", 0, 1);
  EXPECT_EQ(c.ms.size(), 2u);
  EXPECT_TRUE(c.ms.count("nchw") && c.ms.count("channels-last"));
  EXPECT_FALSE(c.speedups.convAttentionRuns());
  EXPECT_NE(c.key.find(" | lcpr-i fp32 | "), std::string::npos) << c.key;
}

TEST(TrainingLayoutChoice, ASignalStopsTheMeasurementAndNothingIsCached) {
  test::TempDir dir;
  const auto cache = dir / "training-layouts.json";
  requestStop(SIGTERM);
  try {
    TrainingLayoutChoice::choose(ModelConfig{}, smallInput(), 3, fp32Base(), true, cache, 0, 1);
    ADD_FAILURE() << "no Interrupted";
  } catch (const Interrupted& e) {
    EXPECT_EQ(e.signal(), SIGTERM);
    EXPECT_NE(std::string(e.what()).find("while timing the layouts"), std::string::npos) << e.what();
  }
  clearStopRequest();
  EXPECT_FALSE(std::filesystem::exists(cache));
}

TEST(TrainingLayoutChoice, ACorruptCacheFailsBeforeAnyTiming) {
  test::TempDir dir;
  const auto cache = dir / "training-layouts.json";
  const std::string key = TrainingLayoutChoice::keyOf(ModelConfig{}, smallInput(), 3, fp32Base(), true);
  // An inference layout's name is no training layout.
  LayoutCache inference;
  inference.entries[key] = {"BN folded", {{"BN folded", 1.0}}};
  inference.write(cache);
  test::expectError(
      [&] { TrainingLayoutChoice::choose(ModelConfig{}, smallInput(), 3, fp32Base(), true, cache); },
      {cache.string(), "names no training layout (\"BN folded\")", "remove it to measure"});
}

}  // namespace
}  // namespace lcpr
