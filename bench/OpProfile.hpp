#pragma once
// Shared by the benchmark programs: where the time of a repeated piece of work goes, operator by
// operator (LibTorch's legacy CPU profiler).
#include <torch/csrc/autograd/profiler_legacy.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace lcpr::bench {

/// Runs `f` `n` times under LibTorch's CPU profiler and prints, per run, the operators by the time
/// spent in them and not in the operators they call (self time; on the calling thread, which waits
/// for the OpenMP workers inside each operator), largest first, down to `rows` rows.
inline void profileOps(const std::function<void()>& f, int n, std::size_t rows,
                       const char* what = "forwards") {
  namespace prof = torch::autograd::profiler;
  using torch::profiler::impl::ProfilerConfig;
  using torch::profiler::impl::ProfilerState;
  f();  // not the first run after a configuration change
  prof::enableProfilerLegacy(ProfilerConfig(ProfilerState::CPU));
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) f();
  const double wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / n;
  const prof::thread_event_lists lists = prof::disableProfilerLegacy();
  struct Stat {
    double self_us = 0.0, total_us = 0.0;
    long calls = 0;
  };
  std::map<std::string, Stat> stats;
  double top_level_us = 0.0;
  for (const auto& list : lists) {
    struct Open {
      const prof::LegacyEvent* push;
      double child_us;
    };
    std::vector<Open> open;
    for (const prof::LegacyEvent& e : list) {
      if (e.kind() == prof::EventKind::PushRange) {
        open.push_back({&e, 0.0});
      } else if (e.kind() == prof::EventKind::PopRange && !open.empty()) {
        const Open o = open.back();
        open.pop_back();
        const double us = o.push->cpuElapsedUs(e);
        Stat& s = stats[o.push->name()];
        s.self_us += us - o.child_us;
        s.total_us += us;
        ++s.calls;
        if (open.empty())
          top_level_us += us;
        else
          open.back().child_us += us;
      }
    }
  }
  std::vector<std::pair<std::string, Stat>> sorted(stats.begin(), stats.end());
  std::sort(sorted.begin(), sorted.end(),
            [](const auto& a, const auto& b) { return a.second.self_us > b.second.self_us; });
  std::printf("profile of %d %s: %.1f ms each (profiled), %.1f ms in operators\n", n, what, wall_ms,
              top_level_us / 1e3 / n);
  std::printf("  %-40s %10s %7s %10s %8s\n", "operator", "self ms", "share", "total ms", "calls");
  for (std::size_t i = 0; i < std::min(rows, sorted.size()); ++i) {
    const auto& [name, s] = sorted[i];
    std::printf("  %-40s %10.2f %6.1f%% %10.2f %8.1f\n", name.c_str(), s.self_us / 1e3 / n,
                100.0 * s.self_us / top_level_us, s.total_us / 1e3 / n, static_cast<double>(s.calls) / n);
  }
}

}  // namespace lcpr::bench
