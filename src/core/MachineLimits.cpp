#include "core/MachineLimits.hpp"

#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>

#include "core/Error.hpp"

namespace lcpr {
namespace {

int affinityCores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  const long n = ::sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? static_cast<int>(n) : 1;
}

/// A byte count in a cgroup file ("max" or a number), or UINT64_MAX if absent or unlimited.
std::uint64_t cgroupBytes(const char* file) {
  std::ifstream in(file);
  std::string text;
  if (!(in >> text) || text == "max") return std::numeric_limits<std::uint64_t>::max();
  try {
    return std::stoull(text);
  } catch (const std::exception&) {
    return std::numeric_limits<std::uint64_t>::max();
  }
}

std::uint64_t rlimitBytes(int resource) {
  rlimit r{};
  if (::getrlimit(resource, &r) != 0 || r.rlim_cur == RLIM_INFINITY)
    return std::numeric_limits<std::uint64_t>::max();
  return r.rlim_cur;
}

std::string coresText(int cores) {
  return std::to_string(cores) + (cores == 1 ? " core" : " cores") + " this process may use";
}

std::uint64_t memoryLimit() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  std::uint64_t m = pages > 0 && page > 0
                        ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page)
                        : std::numeric_limits<std::uint64_t>::max();
  m = std::min({m, cgroupBytes("/sys/fs/cgroup/memory.max"),
                cgroupBytes("/sys/fs/cgroup/memory/memory.limit_in_bytes"), rlimitBytes(RLIMIT_AS),
                rlimitBytes(RLIMIT_DATA)});
  // LCPR_MAX_MEMORY (bytes, or with a K, M, G or T suffix): a budget of the user's own, for a
  // machine shared with other jobs. It can only lower the limit.
  if (const char* env = std::getenv("LCPR_MAX_MEMORY"); env != nullptr && *env != '\0') {
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(env, &end);
    double scale = 1.0;
    if (end != nullptr && *end != '\0') {
      const char unit = static_cast<char>(std::toupper(static_cast<unsigned char>(*end)));
      scale = unit == 'K'   ? 1024.0
              : unit == 'M' ? 1024.0 * 1024
              : unit == 'G' ? 1024.0 * 1024 * 1024
              : unit == 'T' ? 1024.0 * 1024 * 1024 * 1024
                            : 0.0;
      if (end[1] != '\0' && !(std::toupper(static_cast<unsigned char>(end[1])) == 'B' && end[2] == '\0'))
        scale = 0.0;
    }
    if (errno != 0 || end == env || scale == 0.0 || !(v > 0.0))
      throw Error("LCPR_MAX_MEMORY '" + std::string(env).substr(0, 40) +
                  "': expected bytes such as 8G or 512M");
    m = std::min(m, static_cast<std::uint64_t>(std::min(v * scale, 1.8e19)));
  }
  return m;
}

}  // namespace

const MachineLimits& MachineLimits::current() {
  static const MachineLimits limits = [] {
    MachineLimits l;
    l.cores = affinityCores();
    l.memory_bytes = memoryLimit();
    return l;
  }();
  return limits;
}

int MachineLimits::maxThreads() const {
  return std::max(8, 4 * cores);
}

int MachineLimits::maxLoaderThreads() const {
  return std::clamp(4 * cores, 4, 64);
}

std::string MachineLimits::maxThreadsReason() const {
  return "4 x the " + coresText(cores) + ", at least 8";
}

std::string MachineLimits::maxLoaderThreadsReason() const {
  return "4 x the " + coresText(cores) + ", between 4 and 64";
}

int MachineLimits::maxProcesses(std::uint64_t bytes_per_process) const {
  const std::uint64_t fit = bytes_per_process > 0 ? memory_bytes / bytes_per_process : memory_bytes;
  return static_cast<int>(
      std::max<std::uint64_t>(1, std::min<std::uint64_t>(static_cast<std::uint64_t>(cores), fit)));
}

void checkCountLimit(const std::string& option, long long value, long long limit, const std::string& why) {
  if (value > limit)
    throw Error(option + " " + std::to_string(value) + ": above the limit of " + std::to_string(limit) +
                " (" + why + ")");
}

void checkMemoryFits(const std::string& option, std::uint64_t bytes, const std::string& what) {
  const std::uint64_t have = MachineLimits::current().memory_bytes;
  if (bytes > have)
    throw Error(option + ": " + what + " would need about " + bytesText(bytes) + ", more than the " +
                bytesText(have) + " this process may use");
}

std::string bytesText(std::uint64_t bytes) {
  char buf[64];
  const double b = static_cast<double>(bytes);
  if (b >= 1024.0 * 1024 * 1024 * 1024)
    std::snprintf(buf, sizeof buf, "%.1f TiB", b / (1024.0 * 1024 * 1024 * 1024));
  else if (b >= 1024.0 * 1024 * 1024)
    std::snprintf(buf, sizeof buf, "%.1f GiB", b / (1024.0 * 1024 * 1024));
  else
    std::snprintf(buf, sizeof buf, "%.0f MiB", b / (1024.0 * 1024));
  return buf;
}

}  // namespace lcpr
