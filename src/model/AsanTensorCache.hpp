#pragma once
// Torch-free header: the CLI's main and the test executables call it before any work.

namespace lcpr {

/// In a build with AddressSanitizer, makes LibTorch's CPU allocator keep freed tensor storages of
/// 256 KiB or more (up to 1 GiB in all) for reuse by the next allocation of the same size, poisoned
/// while they wait, so that a use after free still reports. Without it, ASan maps every large
/// allocation afresh and unmaps it after its quarantine, and a network forward at the tests' sizes
/// spends most of its time in page faults (BENCHMARKS.md "CI time": 3.3 million faults against
/// 0.14 million in the Release build for one test). In any other build it does nothing.
/// Idempotent and thread-safe.
void useAsanTensorCache();

}  // namespace lcpr
