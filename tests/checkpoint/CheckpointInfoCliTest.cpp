// lcpr checkpoint-info on files written by PyTorch, and on forged ones.
#include <gtest/gtest.h>

#include "CheckpointTestUtil.hpp"

namespace lcpr {
namespace {

TEST(CheckpointInfoCli, PrintsTheEntriesAndTheStateDict) {
  const auto r =
      test::runLcpr("checkpoint-info --checkpoint " +
                    test::shellQuote((test::pytorchFiles() / "small_reference_legacy.pth").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("format: legacy"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("'epoch': 2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("'net': OrderedDict of 21 entries"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("state dict ('net'): 21 tensors"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("float32  [64, 3, 7, 7]"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bn1_i.num_batches_tracked"), std::string::npos) << r.output;
}

TEST(CheckpointInfoCli, ForgedFilesExitOneWithTheFileAndTheProblem) {
  const std::string evil = (test::pytorchFiles() / "evil.pth").string();
  const auto r = test::runLcpr("checkpoint-info --checkpoint " + test::shellQuote(evil));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("lcpr: error: " + evil), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("'posix.system' is not on the allow-list"), std::string::npos) << r.output;
  test::TempDir dir;
  test::writeText(dir / "empty.pth", "");
  const auto e =
      test::runLcpr("checkpoint-info --checkpoint " + test::shellQuote((dir / "empty.pth").string()));
  EXPECT_EQ(e.exit_code, 1) << e.output;
  EXPECT_NE(e.output.find("empty.pth: empty file"), std::string::npos) << e.output;
}

}  // namespace
}  // namespace lcpr
