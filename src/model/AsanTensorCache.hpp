#pragma once
// Torch-free header: the CLI's main and the test executables call it before any work.

namespace lcpr {

/// In a build with AddressSanitizer, makes LibTorch's CPU allocator keep freed tensor storages of
/// 128 KiB or more (up to 1 GiB in all) for reuse by the next allocation of the same size, poisoned
/// while they wait, so that a use after free still reports. ASan's own allocator serves blocks up
/// to 128 KiB from size-class regions it keeps mapped; every larger block it maps afresh and
/// unmaps after its quarantine, so that without the cache a network forward at the tests' sizes
/// spends most of its time in page faults (BENCHMARKS.md "CI time": 3.3 million faults against
/// 0.14 million in the Release build for one test). In any other build it does nothing.
/// Idempotent and thread-safe.
void useAsanTensorCache();

}  // namespace lcpr
