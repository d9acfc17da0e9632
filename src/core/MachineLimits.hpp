#pragma once
// Torch-free. The bounds every count and size option is checked against before any work starts,
// so that a typo (--threads 100000, --nproc 100000, --image-size 65536x65536) is one error line
// instead of a hang, a fork bomb or the kernel's OOM killer. docs/LIMITS.md lists them.
#include <cstdint>
#include <string>

namespace lcpr {

/// What this process may use.
struct MachineLimits {
  /// Logical CPUs in this process's affinity mask (at least 1).
  int cores = 1;
  /// Bytes of memory: the smallest of the physical memory, the cgroup's limit (v2 memory.max or
  /// v1 memory.limit_in_bytes), the address-space / data rlimits (ulimit -v / -d) and the
  /// environment variable LCPR_MAX_MEMORY (e.g. 8G; a budget on a shared machine).
  std::uint64_t memory_bytes = 0;

  /// Read once per process (the values do not change while it runs). Throws lcpr::Error for a
  /// malformed LCPR_MAX_MEMORY.
  static const MachineLimits& current();

  /// Upper bound of intra-op and worker thread counts: 4 x cores, at least 8. More threads than
  /// that only contend for the same cores (and thousands exhaust the kernel's thread limits).
  int maxThreads() const;
  /// Upper bound of frame-loading threads: 4 x cores, at least 4, at most 64.
  int maxLoaderThreads() const;
  /// Why the limits are what they are, for error messages: "4 x the 2 cores this process may
  /// use, at least 8" and "4 x the 2 cores this process may use, between 4 and 64".
  std::string maxThreadsReason() const;
  std::string maxLoaderThreadsReason() const;
  /// Upper bound of processes started on this machine (train --nproc): the cores, and no more
  /// than fit in memory at `bytes_per_process` each.
  int maxProcesses(std::uint64_t bytes_per_process) const;
};

/// Throws lcpr::Error "<option> <value>: above the limit of <limit> (<why>)" when value > limit.
void checkCountLimit(const std::string& option, long long value, long long limit, const std::string& why);

/// Throws lcpr::Error "<option>: <what> would need about <bytes>, more than the <limit> this
/// process may use" when `bytes` (the estimate for `what`) exceeds the memory
/// this process may use (MachineLimits::memory_bytes).
void checkMemoryFits(const std::string& option, std::uint64_t bytes, const std::string& what);

/// "1.5 GiB", "300 MiB": a byte count as the messages write it.
std::string bytesText(std::uint64_t bytes);

}  // namespace lcpr
