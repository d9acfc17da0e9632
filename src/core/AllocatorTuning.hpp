#pragma once
// Torch-free. glibc's malloc settings for a process that allocates and frees large tensors over
// and over (docs/PLATFORM.md "Allocator").
namespace lcpr {

/// Keeps every allocation below 1 GiB in the heap (M_MMAP_THRESHOLD) and never returns the
/// heap's free top to the system (M_TRIM_THRESHOLD off). Without the first, glibc maps and unmaps
/// each large tensor and the kernel zeroes its pages again on every frame (inference 3.5x slower);
/// with a finite trim threshold, a training step that frees more than that threshold at once
/// hands the memory back and faults it in again on the next step (docs/PLATFORM.md "Allocator"
/// has the measurements). The price: the process keeps its peak heap until it exits.
/// Process-wide; call it first thing in main.
void tuneAllocatorForTensors();

}  // namespace lcpr
