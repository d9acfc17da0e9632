// A few minutes of training on a small synthetic world at reduced resolution raise validation
// Recall@1 well above the untrained network's (BENCHMARKS.md "Training").
#include <gtest/gtest.h>

#include <cstdio>
#include <regex>
#include <string>

#include "support/TestEnv.hpp"
#include "train/TrainTestWorld.hpp"

namespace lcpr::test {
namespace {

double recallAfter(const std::string& output, const std::string& label) {
  const std::regex re(label + ": ([0-9.]+)");
  std::smatch m;
  if (!std::regex_search(output, m, re)) {
    ADD_FAILURE() << "no '" << label << "' in:\n" << output;
    return -1.0;
  }
  return std::stod(m[1]);
}

TEST(TrainLearns, ValidationRecallRisesWellAboveTheUntrainedNetwork) {
  const TrainWorld w = learningWorld();
  TempDir dir;
  // One epoch of the reference protocol (37 steps of 1 query, 1 positive, <= 6 negatives) with a
  // learning rate 30x the reference's 1e-5, so that one epoch shows it.
  const CommandResult r =
      runLcpr(trainArgs(w, dir / "run", "--epochs 1 --lr 3e-4 --seed 1 --validate-initial"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const double before = recallAfter(r.output, "validation Recall@1 before training");
  const double after = recallAfter(r.output, "validation Recall@1 after epoch 1");
  std::printf("validation Recall@1 (18 queries): untrained %.2f %%, after 1 epoch %.2f %%\n", before, after);
  EXPECT_GE(after, before + 15.0) << r.output;
}

// The fastest training mode learns as float32 does: the same epoch with --train-precision auto
// (bfloat16 autocast where the CPU has AVX512_BF16, float32 elsewhere; the test says which it
// ran) raises validation Recall@1 by as much as the float32 floor above.
TEST(TrainLearns, TheFastestTrainingModeLearnsToo) {
  const TrainWorld w = learningWorld();
  TempDir dir;
  const CommandResult r = runLcpr(
      trainArgs(w, dir / "run", "--epochs 1 --lr 3e-4 --seed 1 --validate-initial --train-precision auto"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::smatch mode;
  ASSERT_TRUE(std::regex_search(r.output, mode, std::regex("training step: ([^\n]*)"))) << r.output;
  const double before = recallAfter(r.output, "validation Recall@1 before training");
  const double after = recallAfter(r.output, "validation Recall@1 after epoch 1");
  std::printf("training step %s: validation Recall@1 (18 queries) untrained %.2f %%, after 1 epoch %.2f %%\n",
              mode[1].str().c_str(), before, after);
  EXPECT_GE(after, before + 15.0) << r.output;
}

// The negative control, so that the learning tests can fail: Recall@1 on the training queries
// themselves (are the places trained on recognised?) after three epochs of the reference recipe,
// against the same training with the positions permuted before mining (shuffled_places: triplets
// of random places, no place signal). Measured on an AMD EPYC Zen 5 (AVX-512): untrained 70.27,
// real 83.78, shuffled places 43.24 (37 training queries; docs/LEARNING.md).
TEST(TrainLearns, TrainedPlacesAreRecognisedButAShuffledPlacesControlLearnsNothing) {
  const TrainWorld w = learningWorld();
  TempDir dir;
  writeText(dir / "shuffled.yaml", "shuffled_places: true\n");
  const std::string common = "--epochs 3 --lr 3e-4 --seed 1 --no-validate";
  const CommandResult real =
      runLcpr(trainArgs(w, dir / "real", common + " --validate-initial"));  // + the epoch-0 checkpoint
  ASSERT_EQ(real.exit_code, 0) << real.output;
  const CommandResult control = runLcpr(
      trainArgs(w, dir / "control", common + " --config " + shellQuote((dir / "shuffled.yaml").string())));
  ASSERT_EQ(control.exit_code, 0) << control.output;
  const auto trainingRecall = [&](const std::filesystem::path& checkpoint) {
    const CommandResult r =
        runLcpr("eval --checkpoint " + shellQuote(checkpoint.string()) + " --dataroot " +
                shellQuote(w.dataroot.string()) + " --splits " + shellQuote(w.splits.string()) +
                " --image-size 32x64 --range-size 8x96 --threads 1 --experiments none "
                "--queries train --quiet --out " +
                shellQuote((checkpoint.parent_path() / "eval").string()));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    std::smatch m;
    if (!std::regex_search(r.output, m, std::regex("Recall@1 ([0-9.]+) %"))) {
      ADD_FAILURE() << "no Recall@1 in:\n" << r.output;
      return -1.0;
    }
    return std::stod(m[1]);
  };
  const double untrained = trainingRecall(dir / "real/checkpoints/LCPR_epoch_0.pth.tar");
  const double trained = trainingRecall(dir / "real/last.pth.tar");
  const double shuffled = trainingRecall(dir / "control/last.pth.tar");
  std::printf(
      "Recall@1 on the 37 training queries: untrained %.2f %%, trained %.2f %%, shuffled places %.2f %%\n",
      untrained, trained, shuffled);
  EXPECT_GT(trained, untrained);
  EXPECT_GE(trained, shuffled + 20.0);
}

}  // namespace
}  // namespace lcpr::test
