// A few minutes of training on a small synthetic world at reduced resolution raise validation
// Recall@1 well above the untrained network's (issue 8 acceptance; BENCHMARKS.md "Training").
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

}  // namespace
}  // namespace lcpr::test
