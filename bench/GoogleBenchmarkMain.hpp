#pragma once
// The main of the Google Benchmark programs: the library's own main (Initialize, unknown
// arguments, run, Shutdown) under the benchmarks' error policy (GuardedMain.hpp).
#include <benchmark/benchmark.h>

#include "GuardedMain.hpp"

namespace lcpr::bench {

/// Runs the registered benchmarks; returns the exit code (1 with one line on an exception).
inline int googleBenchmarkMain(const char* program, int argc, char** argv) {
  return guardedMain(program, argc, argv, [](int n, char** args) {
    benchmark::Initialize(&n, args);
    if (benchmark::ReportUnrecognizedArguments(n, args)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
  });
}

}  // namespace lcpr::bench
