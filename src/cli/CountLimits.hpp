#pragma once
// CLI11 checks of count options against what this machine allows (core/MachineLimits.hpp), so
// that --threads 100000 is one error line before any work starts. docs/LIMITS.md lists them.
#include <CLI/CLI.hpp>
#include <string>

namespace lcpr::cli {

/// Threads (LibTorch intra-op, renderers, workers): `min` .. MachineLimits::maxThreads().
CLI::Validator threadCount(int min);
/// Frame-loading threads: 1 .. MachineLimits::maxLoaderThreads().
CLI::Validator loaderThreadCount();
/// An integer in min .. max, with `why` in the message for values above max.
CLI::Validator countRange(long long min, long long max, const std::string& why);

}  // namespace lcpr::cli
