// The six-camera pipeline on the real nuScenes keyframe (six 1600 x 900 JPEGs -> 6 x 3 x 256 x
// 704 float32) and its stages. Reference (PIL open + torchvision Resize/ToTensor/Normalize for six
// cameras): 60 ms on this machine. Run:
//   build/bench/bench_camera_pipeline [--benchmark_repetitions=10]
#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <string>
#include <vector>

#include "GoogleBenchmarkMain.hpp"
#include "core/AllocatorTuning.hpp"
#include "core/ImageNormalization.hpp"
#include "core/PilResize.hpp"
#include "data/CameraPipeline.hpp"
#include "data/FileBytes.hpp"
#include "data/JpegCodec.hpp"

namespace {

double processCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// The fastest repetition: on a shared machine the least disturbed one.
double minOf(const std::vector<double>& v) {
  return *std::min_element(v.begin(), v.end());
}

using Files = std::array<std::filesystem::path, lcpr::kNumCameras>;

Files cameraFiles() {
  const std::string dir = std::string(LCPR_SHARED_DIR) + "/data/mmdetection3d/demo/data/nuscenes/";
  const char* names[] = {"CAM_FRONT__1532402927612460",      "CAM_FRONT_RIGHT__1532402927620339",
                         "CAM_BACK_RIGHT__1532402927627893", "CAM_BACK__1532402927637525",
                         "CAM_BACK_LEFT__1532402927647423",  "CAM_FRONT_LEFT__1532402927604844"};
  Files f;
  for (std::size_t i = 0; i < f.size(); ++i)
    f[i] = dir + "n015-2018-07-24-11-22-45+0800__" + names[i] + ".jpg";
  return f;
}

std::vector<std::vector<std::uint8_t>> jpegBytes() {
  std::vector<std::vector<std::uint8_t>> b;
  for (const auto& f : cameraFiles()) b.push_back(lcpr::readFileBytes(f));
  return b;
}

/// Pure decode of the six JPEGs, one thread; range(0) is the DCT scale denominator.
void BM_JpegDecodeSix(benchmark::State& state) {
  const auto jpegs = jpegBytes();
  const int denom = static_cast<int>(state.range(0));
  for (auto _ : state)
    for (const auto& j : jpegs) {
      auto img = lcpr::JpegCodec::decode(j.data(), j.size(), "bench", denom);
      benchmark::DoNotOptimize(img.data.data());
    }
}
BENCHMARK(BM_JpegDecodeSix)->Arg(1)->Arg(2)->ComputeStatistics("min", minOf)->Unit(benchmark::kMillisecond);

/// Six resizes 1600 x 900 (range(0) = 1) or 800 x 450 (2) -> 704 x 256, one thread.
void BM_PilResizeSix(benchmark::State& state, lcpr::PilResizeKernel kernel) {
  const auto jpegs = jpegBytes();
  std::vector<lcpr::ImageU8> decoded;
  for (const auto& j : jpegs)
    decoded.push_back(lcpr::JpegCodec::decode(j.data(), j.size(), "bench", static_cast<int>(state.range(0))));
  for (auto _ : state)
    for (const auto& d : decoded) {
      auto img = lcpr::pilResizeBilinear(d, 256, 704, kernel);
      benchmark::DoNotOptimize(img.data.data());
    }
}
BENCHMARK_CAPTURE(BM_PilResizeSix, avx2, lcpr::PilResizeKernel::kAuto)
    ->Arg(1)
    ->Arg(2)
    ->ComputeStatistics("min", minOf)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PilResizeSix, scalar, lcpr::PilResizeKernel::kScalar)
    ->Arg(1)
    ->ComputeStatistics("min", minOf)
    ->Unit(benchmark::kMillisecond);

/// Six 256 x 704 RGB images -> 6 x 3 x 256 x 704 float32, one thread.
void BM_NormalizeSix(benchmark::State& state) {
  const lcpr::CameraImages images = lcpr::CameraPipeline().load(cameraFiles());
  std::vector<float> out(6 * 3 * 256 * 704);
  for (auto _ : state) {
    for (std::size_t i = 0; i < 6; ++i)
      lcpr::normalizeImage(images.images[i], out.data() + i * 3 * 256 * 704);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_NormalizeSix)->ComputeStatistics("min", minOf)->Unit(benchmark::kMillisecond);

/// The whole pipeline: read six files, decode, resize, normalise. range(0) = threads,
/// range(1) = DCT scale denominator (1 exact, 2 fast).
void BM_CameraPipeline(benchmark::State& state) {
  lcpr::CameraPipelineSettings s;
  s.threads = static_cast<int>(state.range(0));
  s.jpeg_scale_denom = static_cast<int>(state.range(1));
  const lcpr::CameraPipeline pipe(s);
  const Files files = cameraFiles();
  std::vector<float> out(6 * pipe.floatsPerCamera());
  const double cpu0 = processCpuSeconds();
  for (auto _ : state) {
    auto images = pipe.load(files, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  // CPU time of all threads together per frame: on a machine shared with other jobs the wall
  // time is not the pipeline's, but its work is.
  state.counters["cpu_all_threads_ms"] =
      benchmark::Counter((processCpuSeconds() - cpu0) * 1e3 / static_cast<double>(state.iterations()));
}
BENCHMARK(BM_CameraPipeline)
    ->ArgNames({"threads", "scale"})
    ->Args({2, 1})
    ->Args({1, 1})
    ->Args({2, 2})
    ->Args({1, 2})
    ->UseRealTime()
    ->ComputeStatistics("min", minOf)
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  // As the lcpr binary does (docs/PLATFORM.md "Allocator"): no mmap/munmap churn for large buffers.
  lcpr::tuneAllocatorForTensors();
  return lcpr::bench::googleBenchmarkMain("bench_camera_pipeline", argc, argv);
}
