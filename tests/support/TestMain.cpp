// main() of every test executable: the allocator settings every binary that runs the network
// needs (docs/PLATFORM.md "Allocator"), the CPU features the tests run with (a run capped by
// ONEDNN_MAX_CPU_ISA says so), then GoogleTest.
#include <gtest/gtest.h>

#include <cstring>
#include <iostream>

#include "core/AllocatorTuning.hpp"
#include "core/CpuFeatures.hpp"

int main(int argc, char** argv) {
  lcpr::tuneAllocatorForTensors();
  ::testing::InitGoogleTest(&argc, argv);
  // Not into a test listing, which CTest parses.
  if (!::testing::GTEST_FLAG(list_tests))
    std::cout << "lcpr tests on " << lcpr::CpuFeatures::current().describe() << "\n";
  return RUN_ALL_TESTS();
}
