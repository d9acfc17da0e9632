// main() of every test executable: the allocator settings every binary that runs the network
// needs (docs/PLATFORM.md "Allocator"), then GoogleTest.
#include <gtest/gtest.h>
#include <malloc.h>

int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
