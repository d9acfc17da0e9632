// bench_forward: the LCPR forward pass at paper size (or --image-size / --range-size), batch 1,
// on --threads threads, with the allocator settings every network binary uses (TOOLCHAIN.md).
// Reports the time per frame and the achieved GFLOP/s (117 GFLOP a frame at paper size) beside a
// large 3x3 convolution's GFLOP/s measured in the same run, so the figure carries across machines.
#include <ATen/Parallel.h>
#include <malloc.h>
#include <torch/torch.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "model/LcprNet.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct Timing {
  double min_ms = 0, median_ms = 0, mean_ms = 0;
};

template <class F>
Timing timeIt(int warmup, int iterations, F&& f) {
  for (int i = 0; i < warmup; ++i) f();
  std::vector<double> ms;
  for (int i = 0; i < iterations; ++i) {
    const auto t0 = Clock::now();
    f();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  Timing t;
  t.min_ms = ms.front();
  t.median_ms = ms[ms.size() / 2];
  for (double v : ms) t.mean_ms += v / ms.size();
  return t;
}

/// A 3x3 convolution 128 -> 128 on 6 x 128 x 64 x 176 (layer1-sized maps, 19.9 GFLOP).
double largeConvGflops(int warmup, int iterations) {
  auto conv = torch::nn::Conv2d(torch::nn::Conv2dOptions(128, 128, 3).padding(1).bias(false));
  const torch::Tensor x = torch::randn({6, 128, 64, 176});
  const double flop = 2.0 * 128 * 128 * 9 * 6 * 64 * 176;
  const Timing t = timeIt(warmup, iterations, [&] { conv->forward(x); });
  return flop / (t.median_ms * 1e-3) / 1e9;
}

}  // namespace

int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);

  CLI::App app{"bench_forward: LCPR forward time"};
  int threads = 2, iterations = 10, warmup = 3, batch = 1;
  std::string variant = "lcpr";
  bool circular = false, fold = false;
  app.add_option("--threads", threads, "intra-op threads")->check(CLI::PositiveNumber);
  app.add_option("--iterations", iterations, "timed forwards")->check(CLI::PositiveNumber);
  app.add_option("--warmup", warmup, "untimed forwards first")->check(CLI::NonNegativeNumber);
  app.add_option("--batch", batch, "frames per forward")->check(CLI::PositiveNumber);
  app.add_option("--variant", variant, "lcpr | lcpr-i | lcpr-l");
  app.add_flag("--circular", circular, "circular width padding");
  app.add_flag("--fold-bn", fold, "fold BatchNorm into the convolutions (inference)");
  CLI11_PARSE(app, argc, argv);

  at::set_num_threads(threads);
  lcpr::ModelConfig config;
  config.variant = lcpr::parseVariant(variant);
  config.circular_padding = circular;
  torch::manual_seed(0);
  lcpr::LcprNet net(config);
  net->eval();
  if (fold) net->foldBatchNorm();
  const lcpr::InputResolution res;  // paper size
  const torch::Tensor images = torch::randn({batch, 6, 3, res.image_height, res.image_width});
  const torch::Tensor lidar = torch::randn({batch, 1, res.range_height, res.range_width});

  torch::InferenceMode guard;
  const Timing t = timeIt(warmup, iterations, [&] { net->forward(images, lidar); });
  const double conv_gflops = largeConvGflops(2, 5);
  const double frame_gflop = 117.0;  // issue 7: 58.6 GMAC a frame at paper size (full model)
  const double gflops = frame_gflop * batch / (t.median_ms * 1e-3);
  std::printf("LCPR forward (%s%s%s), batch %d, %d threads, %d iterations after %d warm-up\n", variant.c_str(),
              circular ? ", circular padding" : "", fold ? ", BatchNorm folded" : "", batch, threads, iterations, warmup);
  std::printf("  per forward: median %.1f ms, min %.1f ms, mean %.1f ms\n", t.median_ms, t.min_ms, t.mean_ms);
  if (config.variant == lcpr::Variant::Lcpr)
    std::printf("  achieved: %.0f GFLOP/s (117 GFLOP a frame)\n", gflops);
  std::printf("  large 3x3 convolution (128->128 on 6x128x64x176) in the same run: %.0f GFLOP/s\n", conv_gflops);
  return 0;
}
