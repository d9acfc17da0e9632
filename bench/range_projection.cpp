// Range projection of the real nuScenes keyframe sweep (34,688 points) at the paper's 32 x 1056.
// Reference (LCPR tools/gen_range.py, numpy): 17 ms on this machine. Run:
//   build/bench/bench_range_projection [--benchmark_repetitions=10]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "GoogleBenchmarkMain.hpp"
#include "core/AllocatorTuning.hpp"
#include "core/RangeProjection.hpp"
#include "core/RotateYaw.hpp"

namespace {

/// The fastest repetition: on a shared machine the least disturbed one.
double minOf(const std::vector<double>& v) {
  return *std::min_element(v.begin(), v.end());
}

lcpr::PointCloud loadSweep() {
  const std::string path = std::string(LCPR_SHARED_DIR) +
                           "/data/mmdetection3d/demo/data/nuscenes/"
                           "n015-2018-07-24-11-22-45+0800__LIDAR_TOP__1532402927647951.pcd.bin";
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  lcpr::PointCloud cloud;
  cloud.data.resize(bytes.size() / sizeof(float));
  std::memcpy(cloud.data.data(), bytes.data(), cloud.data.size() * sizeof(float));
  return cloud;
}

void BM_RangeProjection(benchmark::State& state) {
  const auto cloud = loadSweep();
  const lcpr::RangeProjection projection;
  for (auto _ : state) {
    auto result = projection.project(cloud);
    benchmark::DoNotOptimize(result.image.data.data());
  }
  state.counters["points"] = static_cast<double>(cloud.size());
}
BENCHMARK(BM_RangeProjection)->ComputeStatistics("min", minOf)->Unit(benchmark::kMicrosecond);

void BM_RotateYaw(benchmark::State& state) {
  const auto cloud = loadSweep();
  for (auto _ : state) {
    auto rotated = lcpr::rotateYaw(cloud, 55.0);
    benchmark::DoNotOptimize(rotated.data.data());
  }
}
BENCHMARK(BM_RotateYaw)->ComputeStatistics("min", minOf)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  // As the lcpr binary does (docs/PLATFORM.md "Allocator"): no mmap/munmap churn for large buffers.
  lcpr::tuneAllocatorForTensors();
  return lcpr::bench::googleBenchmarkMain("bench_range_projection", argc, argv);
}
