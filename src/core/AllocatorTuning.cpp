#include "core/AllocatorTuning.hpp"

#include <malloc.h>

namespace lcpr {

void tuneAllocatorForTensors() {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, -1);  // glibc: -1 turns trimming off
}

}  // namespace lcpr
