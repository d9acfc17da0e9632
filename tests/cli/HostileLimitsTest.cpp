// Count and size options out of bounds, and malformed options: one line "lcpr: error: ..." and
// exit code 1, before any work starts (no process spawned, no thread started, nothing allocated).
// The bounds are docs/LIMITS.md's.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "support/TestEnv.hpp"

namespace lcpr::test {
namespace {

/// Exit code 1, exactly one line of output, starting "lcpr: error: " and containing every piece.
void expectOneErrorLine(const CommandResult& r, const std::vector<std::string>& pieces,
                        const std::string& args) {
  EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.output;
  EXPECT_EQ(r.output.rfind("lcpr: error: ", 0), 0u) << args << "\n" << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << args << "\n" << r.output;
  for (const auto& p : pieces)
    EXPECT_NE(r.output.find(p), std::string::npos) << "'" << p << "' not in: " << r.output;
}

// Small sizes so that the memory estimate of a training process fits on any machine: the count
// is what is refused.
const std::string kTrainArgs =
    "train --dataroot /nonexistent --splits /nonexistent.json --out /nonexistent-out --image-size 32x64 "
    "--range-size 8x96 ";

TEST(HostileLimitsCli, NprocIsBoundedBeforeAnyProcessStarts) {
  const auto t0 = std::chrono::steady_clock::now();
  const CommandResult r = runLcpr(kTrainArgs + "--nproc 100000");
  expectOneErrorLine(r, {"--nproc 100000: above the limit of", "one process per core"}, "--nproc 100000");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 60.0)
      << "the refusal must come before any rank is started";
  // Bounded to one core, two processes are already too many: the bound follows the affinity mask.
  const CommandResult one =
      run("taskset -c 0 " + shellQuote(lcprBinary().string()) + " " + kTrainArgs + "--nproc 2");
  expectOneErrorLine(one, {"--nproc 2: above the limit of 1", "one process per core (1)"},
                     "taskset --nproc 2");
}

TEST(HostileLimitsCli, ThreadCountsAreBoundedByTheCores) {
  for (const std::string& args : {kTrainArgs + "--threads 100000", kTrainArgs + "--loader-threads 100000"}) {
    expectOneErrorLine(runLcpr(args), {"100000: above the limit of", "cores this process may use"}, args);
  }
  for (const std::string& args :
       {std::string("describe --checkpoint /nonexistent.pth --dataroot /nonexistent --out /nonexistent.npy "
                    "--threads 100000"),
        std::string("eval --checkpoint /nonexistent.pth --dataroot /x --splits /y --loader-threads 100000"),
        std::string("synth --out /nonexistent-synth --threads 100000"),
        std::string("images --cameras a b c d e f --out /nonexistent.u8 --threads 100000")}) {
    expectOneErrorLine(runLcpr(args), {"100000 is above the limit of", "cores this process may use"}, args);
  }
}

TEST(HostileLimitsCli, SizesThatCannotFitAreRefusedNamingTheOption) {
  // Beyond any machine: each side is at most 16384.
  expectOneErrorLine(
      runLcpr("project --lidar /nonexistent.pcd.bin --out /nonexistent.f32 --range-size 65536x65536"),
      {"--range-size", "each side 1..16384", "65536x65536"}, "project 65536x65536");
  // Within the sides but not within memory: 6 x 16384 x 16384 pixels a frame, batch 4.
  expectOneErrorLine(runLcpr("describe --checkpoint /nonexistent.pth --dataroot /nonexistent --out /x.npy "
                             "--image-size 16384x16384 --range-size 32x1056"),
                     {"--image-size 16384x16384", "would need about", "TiB", "this process may use"},
                     "describe 16384x16384");
  expectOneErrorLine(
      runLcpr("eval --checkpoint /nonexistent.pth --dataroot /x --splits /y --out /z --batch-size 4096"),
      {"--batch-size 4096", "the network's forward pass would need about"}, "eval --batch-size 4096");
  // A budget of the user's own lowers every bound: a 16384 x 16384 range image (4 GiB) in 1 GiB.
  const CommandResult budget =
      run("LCPR_MAX_MEMORY=1G " + shellQuote(lcprBinary().string()) +
          " project --lidar /nonexistent.pcd.bin --out /nonexistent.f32 --range-size 16384x16384");
  expectOneErrorLine(budget,
                     {"--range-size 16384x16384", "the range image would need about 4.0 GiB", "1.0 GiB"},
                     "LCPR_MAX_MEMORY=1G project");
  expectOneErrorLine(run("LCPR_MAX_MEMORY=1G " + shellQuote(lcprBinary().string()) +
                         " images --cameras a b c d e f --out /x.u8 --size 8192x8192"),
                     {"--size 8192x8192", "would need about"}, "LCPR_MAX_MEMORY=1G images");
  expectOneErrorLine(
      run("LCPR_MAX_MEMORY=lots " + shellQuote(lcprBinary().string()) + " project --lidar /x --out /y"),
      {"LCPR_MAX_MEMORY 'lots'", "expected bytes"}, "LCPR_MAX_MEMORY=lots");
  // Training at the paper's size within 2 GiB: refused before anything is read.
  const CommandResult train =
      run("LCPR_MAX_MEMORY=2G " + shellQuote(lcprBinary().string()) +
          " train --dataroot /nonexistent --splits /nonexistent.json --out /nonexistent-out");
  expectOneErrorLine(train, {"training at 256x704 / 32x1056", "one training step would need about"},
                     "train in 2G");
}

TEST(HostileLimitsCli, ParseErrorsAreOneLineAndExitOne) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"eval --dataroot /x --splits /y", "eval: --checkpoint is required"},
      {"query --db /x --descriptors /y -k 0", "-k"},
      {"eval --checkpoint /x --dataroot /x --splits /y --batch-size abc", "--batch-size"},
      {kTrainArgs + "--lr fast", "--lr"},
      {"query --db /x --descriptors /y --no-such-flag", "--no-such-flag"},
      {"", "A subcommand is required"},
  };
  for (const auto& [args, piece] : cases)
    expectOneErrorLine(runLcpr(args), {piece, "--help lists the options"}, args);
  expectOneErrorLine(runLcpr("no-such-command"),
                     {"unknown command 'no-such-command'", "the commands: version"}, "no-such-command");
  // A huge option value is not echoed whole.
  const CommandResult big = runLcpr("query --db /x --descriptors /y -k " + std::string(100000, '7'));
  expectOneErrorLine(big, {"-k"}, "-k 777...");
  EXPECT_LT(big.output.size(), 1000u);
  // --help still prints the usage and succeeds.
  const CommandResult help = runLcpr("eval --help");
  EXPECT_EQ(help.exit_code, 0) << help.output;
  EXPECT_NE(help.output.find("--checkpoint"), std::string::npos) << help.output;
}

}  // namespace
}  // namespace lcpr::test
