// Loads a nuScenes dataroot with NuScenesDataset::load and reports the wall time, the peak
// resident memory and what was kept. For BENCHMARKS.md "nuScenes tables".
//
//   bench_nuscenes_load --dataroot DIR [--version V ...] [--location L]
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "GuardedMain.hpp"
#include "core/Error.hpp"
#include "data/NuScenesDataset.hpp"

namespace {

int run(int argc, char** argv) {
  lcpr::NuScenesOptions options;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--dataroot")
      options.dataroot = argv[i + 1];
    else if (a == "--version")
      options.versions.push_back(argv[i + 1]);
    else if (a == "--location")
      options.locations.push_back(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: bench_nuscenes_load --dataroot DIR [--version V ...] [--location L]\n");
      return 2;
    }
  }
  try {
    const auto t0 = std::chrono::steady_clock::now();
    const lcpr::NuScenesDataset d = lcpr::NuScenesDataset::load(options);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    std::uintmax_t bytes = 0;
    for (const auto& v : d.versions)
      for (const char* t : {"sample_data.json", "ego_pose.json"})
        bytes += std::filesystem::file_size(options.dataroot / v / t);
    std::printf(
        "loaded %zu scenes, %zu samples in %.2f s; sample_data.json + ego_pose.json = %.0f MB (%.0f MB/s); "
        "peak RSS %.0f MB\n",
        d.scenes.size(), d.samples.size(), s, bytes / 1e6, bytes / 1e6 / s, ru.ru_maxrss / 1024.0);
  } catch (const lcpr::Error& e) {
    std::fprintf(stderr, "bench_nuscenes_load: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return lcpr::bench::guardedMain("bench_nuscenes_load", argc, argv, run);
}
