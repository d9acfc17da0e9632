// The benchmark programs' error policy: a bad option, or a precision that oneDNN cannot run on
// this CPU, ends in one line "<program>: error: ..." and exit code 1. ONEDNN_MAX_CPU_ISA=AVX2 makes
// this CPU an AVX2-only one for oneDNN and lcpr, so that the refusal of bfloat16 is tested on every
// machine.
#include <gtest/gtest.h>

#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "core/CpuFeatures.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

test::CommandResult runBench(const std::string& environment, const std::string& program,
                             const std::string& args) {
  const auto path = test::binaryDir() / "bench" / program;
  return test::run(environment + " " + test::shellQuote(path.string()) + " " + args);
}

/// The lines of `output` that start with "<program>: error: ".
std::vector<std::string> benchErrorLines(const std::string& output, const std::string& program) {
  std::vector<std::string> lines;
  std::istringstream in(output);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(program + ": error: ", 0) == 0) lines.push_back(line);
  return lines;
}

/// Exit code 1 and one error line, containing `what`.
void expectOneErrorLine(const test::CommandResult& r, const std::string& program, const std::string& what) {
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const auto errors = benchErrorLines(r.output, program);
  ASSERT_EQ(errors.size(), 1u) << r.output;
  EXPECT_NE(errors[0].find(what), std::string::npos) << errors[0];
  // Neither std::terminate's abort nor a LibTorch backtrace.
  for (const char* crash : {"terminate called", "Exception raised from", "frame #"})
    EXPECT_EQ(r.output.find(crash), std::string::npos) << r.output;
}

TEST(BenchPrograms, ABadOptionIsOneErrorLine) {
  expectOneErrorLine(runBench("", "bench_forward", "--precision fp16 --iterations 1"), "bench_forward",
                     "unknown inference precision");
  expectOneErrorLine(runBench("", "bench_train_step", "--configs fp32,turbo --iterations 1"),
                     "bench_train_step", "unknown part 'turbo'");
}

TEST(BenchPrograms, Bf16OnAnAvx2OnlyCpuIsRefusedInOneLine) {
  const bool hardware_avx512 = CpuFeatures::detect().avx512;
  std::cout << "hardware: " << CpuFeatures::detect().describe() << "; ONEDNN_MAX_CPU_ISA=AVX2 "
            << (hardware_avx512 ? "caps its AVX-512" : "changes nothing here") << "\n";
  const std::string note = hardware_avx512 ? "ONEDNN_MAX_CPU_ISA=AVX2 caps" : "lacks AVX-512";
  const auto forward =
      runBench("ONEDNN_MAX_CPU_ISA=AVX2", "bench_forward", "--cpu-layout --precision bf16 --iterations 1");
  expectOneErrorLine(forward, "bench_forward", "lacks AVX-512");
  EXPECT_NE(forward.output.find(note), std::string::npos) << forward.output;
  EXPECT_NE(forward.output.find("this CPU's inference layout: BN folded (no AVX-512"), std::string::npos)
      << forward.output;
  EXPECT_NE(
      forward.output.find("CPU: " + CpuFeatures::detect().cappedAt("AVX2", "ONEDNN_MAX_CPU_ISA").describe()),
      std::string::npos)
      << forward.output;
  const auto train =
      runBench("ONEDNN_MAX_CPU_ISA=AVX2", "bench_train_step", "--configs fp32,bf16 --iterations 1");
  expectOneErrorLine(train, "bench_train_step", "lacks AVX-512");
  EXPECT_NE(train.output.find(note), std::string::npos) << train.output;
}

}  // namespace
}  // namespace lcpr
