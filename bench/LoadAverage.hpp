#pragma once
// Shared by the benchmark programs: the machine's load when a measurement was taken (other jobs
// share the development machine; BENCHMARKS.md records the load beside each result).
#include <cstdio>
#include <cstdlib>
#include <string>

namespace lcpr::bench {

/// The 1-, 5- and 15-minute load averages, as `uptime` prints them ("unknown" if unavailable).
inline std::string loadText() {
  double l[3] = {0, 0, 0};
  if (getloadavg(l, 3) != 3) return "unknown";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f, %.2f, %.2f", l[0], l[1], l[2]);
  return buf;
}

}  // namespace lcpr::bench
