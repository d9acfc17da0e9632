// glibc's malloc settings for tensor workloads (core/AllocatorTuning): blocks below 1 GiB come
// from the heap, and the heap keeps its free top instead of returning it to the system. Not run
// under AddressSanitizer (Makefile SANITIZE_SKIP), whose allocator replaces glibc's.
#include <gtest/gtest.h>
#include <malloc.h>

#include <cstdlib>

#include "core/AllocatorTuning.hpp"

namespace {

TEST(AllocatorTuning, LargeBlocksComeFromTheHeapWhichKeepsItsFreeTop) {
  lcpr::tuneAllocatorForTensors();
  // Two blocks of 700 MB: each below the mmap threshold, together above the 1 GiB a finite trim
  // threshold would have let go of. Never touched, so they cost address space, not memory.
  const std::size_t block = std::size_t{700} << 20;
  const struct mallinfo2 before = mallinfo2();
  void* a = std::malloc(block);
  void* b = std::malloc(block);
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  const struct mallinfo2 held = mallinfo2();
  EXPECT_EQ(held.hblkhd, before.hblkhd)
      << "a 700 MB block was mapped on its own instead of taken from the heap";
  EXPECT_GE(held.uordblks, before.uordblks + 2 * block) << "the heap holds both blocks";
  std::free(b);
  std::free(a);
  const struct mallinfo2 after = mallinfo2();
  EXPECT_GE(after.arena, held.arena) << "the heap shrank: its 1.4 GB free top went back to the system";
  EXPECT_GE(after.fordblks, 2 * block) << "the freed blocks stay free for the next step's tensors";
}

}  // namespace
