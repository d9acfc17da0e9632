// The split protocol on a boston-seaport-sized location (22,103 keyframes, as in the published
// table), against the O(n^2) nearest-neighbour walk the reference performs (one NearestNeighbors
// fit per sample). For BENCHMARKS.md "Split protocol".
//
//   bench_split_protocol [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <cmath>
#include <limits>
#include <random>

#include "GoogleBenchmarkMain.hpp"
#include "core/SplitProtocol.hpp"

namespace {

constexpr std::int64_t kT0 = 1526915243000000;

// Drives on a 2.5 x 1.6 km grid of roads (100 m blocks) at 8 m/s, a keyframe every 0.5 s, 40
// keyframes a scene, scenes spread over 200 days: the revisit structure of a city map.
std::vector<lcpr::SplitSample> city(std::size_t n) {
  std::mt19937_64 rng(1);
  std::vector<lcpr::SplitSample> s;
  std::normal_distribution<double> noise(0.0, 0.3);
  double x = 0, y = 0;
  int dir = 0;
  const int dx[4] = {1, 0, -1, 0}, dy[4] = {0, 1, 0, -1};
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 40 == 0) {
      x = 100.0 * static_cast<double>(rng() % 25);
      y = 100.0 * static_cast<double>(rng() % 16);
    }
    if (std::fmod(x, 100.0) < 1e-9 && std::fmod(y, 100.0) < 1e-9 && rng() % 3 == 0)
      dir = static_cast<int>(rng() % 4);
    x = std::fmin(2400.0, std::fmax(0.0, x + 4.0 * dx[dir]));
    y = std::fmin(1500.0, std::fmax(0.0, y + 4.0 * dy[dir]));
    char tok[33];
    std::snprintf(tok, sizeof tok, "%032zx", i * 2654435761u);
    s.push_back({tok, x + noise(rng), y + noise(rng),
                 kT0 + static_cast<std::int64_t>(i / 40) * 40000000000LL +
                     static_cast<std::int64_t>(i % 40) * 500000});
  }
  return s;
}

void BM_SplitProtocol(benchmark::State& state) {
  const auto samples = city(static_cast<std::size_t>(state.range(0)));
  lcpr::SplitResult r;
  for (auto _ : state) {
    r = lcpr::SplitProtocol::run(samples, lcpr::SplitSettings{});
    benchmark::DoNotOptimize(r.counts);
  }
  state.counters["database"] = static_cast<double>(r.counts.database);
  state.counters["train"] = static_cast<double>(r.counts.train);
  state.counters["val"] = static_cast<double>(r.counts.validation);
  state.counters["test"] = static_cast<double>(r.counts.test);
}
BENCHMARK(BM_SplitProtocol)->Arg(22103)->Unit(benchmark::kMillisecond);

// The reference's database walk without a spatial index: every sample against every kept one.
void BM_DatabaseBruteForce(benchmark::State& state) {
  const auto samples = city(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    std::vector<std::size_t> kept;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t k : kept) {
        const double ddx = samples[k].x - samples[i].x, ddy = samples[k].y - samples[i].y;
        best = std::fmin(best, std::sqrt(ddx * ddx + ddy * ddy));
      }
      if (best > 1.0) kept.push_back(i);
    }
    benchmark::DoNotOptimize(kept.data());
    state.counters["database"] = static_cast<double>(kept.size());
  }
}
BENCHMARK(BM_DatabaseBruteForce)->Arg(22103)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
  return lcpr::bench::googleBenchmarkMain("bench_split_protocol", argc, argv);
}
