// bench_forward: the LCPR forward pass at paper size, batch 1 (or --batch), on --threads threads,
// with the allocator settings every network binary uses (TOOLCHAIN.md). Reports the time per
// forward and the achieved GFLOP/s (117 GFLOP a frame at paper size) beside a large 3x3
// convolution's GFLOP/s measured in the same run, so the figure carries across machines.
// --compare runs the plain network and the chosen inference options alternately, so a shared,
// busy machine slows both alike.
#include <ATen/Parallel.h>
#include <malloc.h>
#include <time.h>
#include <torch/torch.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <vector>

#include "model/LcprNet.hpp"

namespace {

using Clock = std::chrono::steady_clock;

/// Milliseconds of repeated runs of one configuration: wall clock, and the CPU time of the
/// process (all threads; robust to other load on the machine when single-threaded).
struct Samples {
  std::vector<double> ms, cpu_ms;
  double minCpu() const { return *std::min_element(cpu_ms.begin(), cpu_ms.end()); }
  double min() const { return *std::min_element(ms.begin(), ms.end()); }
  double median() const {
    std::vector<double> s = ms;
    std::sort(s.begin(), s.end());
    return s[s.size() / 2];
  }
};

double cpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

void timeOnce(const std::function<void()>& f, Samples& s) {
  const double c0 = cpuMs();
  const auto t0 = Clock::now();
  f();
  s.ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  s.cpu_ms.push_back(cpuMs() - c0);
}

/// Runs every function `warmup` times, then `iterations` rounds of each in turn.
std::vector<Samples> timeAlternately(const std::vector<std::function<void()>>& fs, int warmup,
                                     int iterations) {
  for (int i = 0; i < warmup; ++i)
    for (const auto& f : fs) f();
  std::vector<Samples> out(fs.size());
  for (int i = 0; i < iterations; ++i)
    for (std::size_t k = 0; k < fs.size(); ++k) timeOnce(fs[k], out[k]);
  return out;
}

/// A 3x3 convolution 128 -> 128 on 6 x 128 x 64 x 176 (image-branch-sized maps, 19.9 GFLOP).
double largeConvGflops(int iterations) {
  auto conv = torch::nn::Conv2d(torch::nn::Conv2dOptions(128, 128, 3).padding(1).bias(false));
  const torch::Tensor x = torch::randn({6, 128, 64, 176});
  const double flop = 2.0 * 128 * 128 * 9 * 6 * 64 * 176;
  const auto t = timeAlternately({[&] { conv->forward(x); }}, 1, iterations);
  return flop / (t[0].min() * 1e-3) / 1e9;
}

struct Options {
  int threads = 2, iterations = 10, warmup = 3, batch = 1;
  std::string variant = "lcpr";
  bool circular = false, fold = false, channels_last = false, fast_attention = false, compare = false;
};

lcpr::LcprNet makeNet(const Options& o, bool optimised) {
  lcpr::ModelConfig config;
  config.variant = lcpr::parseVariant(o.variant);
  config.circular_padding = o.circular;
  torch::manual_seed(0);
  lcpr::LcprNet net(config);
  net->eval();
  if (optimised && o.fold) net->foldBatchNorm();
  if (optimised && o.channels_last) net->setChannelsLast(true);
  if (optimised && o.fast_attention) net->setFastAttention(true);
  return net;
}

void report(const char* label, const Samples& s, const Options& o) {
  const double frame_gflop = 117.0;  // issue 7: 58.6 GMAC a frame at paper size (full model)
  std::printf("  %-44s min %7.1f ms  median %7.1f ms  (CPU min %7.1f ms)", label, s.min(), s.median(),
              s.minCpu());
  if (o.variant == "lcpr")
    std::printf("  -> %4.0f GFLOP/s (at the min)", frame_gflop * o.batch / (s.min() * 1e-3));
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);

  CLI::App app{"bench_forward: LCPR forward time at paper size"};
  Options o;
  app.add_option("--threads", o.threads, "intra-op threads")->check(CLI::PositiveNumber);
  app.add_option("--iterations", o.iterations, "timed forwards per configuration")
      ->check(CLI::PositiveNumber);
  app.add_option("--warmup", o.warmup, "untimed forwards first")->check(CLI::NonNegativeNumber);
  app.add_option("--batch", o.batch, "frames per forward")->check(CLI::PositiveNumber);
  app.add_option("--variant", o.variant, "lcpr | lcpr-i | lcpr-l");
  app.add_flag("--circular", o.circular, "circular width padding");
  app.add_flag("--fold-bn", o.fold, "fold BatchNorm into the convolutions (inference)");
  app.add_flag("--channels-last", o.channels_last, "channels-last feature maps");
  app.add_flag("--fast-attention", o.fast_attention, "attention through oneDNN 1x1 convolutions");
  bool all = false;
  app.add_flag("--optimised", all, "all three: --fold-bn --channels-last --fast-attention");
  app.add_flag("--compare", o.compare, "also time the plain network, alternating with the chosen options");
  CLI11_PARSE(app, argc, argv);
  if (all) o.fold = o.channels_last = o.fast_attention = true;

  at::set_num_threads(o.threads);
  const lcpr::InputResolution res;  // paper size
  torch::manual_seed(1);
  const torch::Tensor images = torch::randn({o.batch, 6, 3, res.image_height, res.image_width});
  const torch::Tensor lidar = torch::randn({o.batch, 1, res.range_height, res.range_width});

  torch::InferenceMode guard;
  lcpr::LcprNet net = makeNet(o, true);
  std::vector<std::function<void()>> runs = {[&] { net->forward(images, lidar); }};
  lcpr::LcprNet plain{nullptr};
  if (o.compare) {
    plain = makeNet(o, false);
    runs.push_back([&] { plain->forward(images, lidar); });
  }
  const auto samples = timeAlternately(runs, o.warmup, o.iterations);
  const double conv_gflops = largeConvGflops(5);

  std::printf("LCPR forward, variant %s%s, batch %d, %d threads, %d iterations after %d warm-up\n",
              o.variant.c_str(), o.circular ? " (circular padding)" : "", o.batch, o.threads, o.iterations,
              o.warmup);
  std::string label;
  for (const auto& [on, name] : {std::pair{o.fold, "BN folded"}, std::pair{o.channels_last, "channels-last"},
                                 std::pair{o.fast_attention, "fast attention"}})
    if (on) label += (label.empty() ? "" : " + ") + std::string(name);
  report(label.empty() ? "plain" : label.c_str(), samples[0], o);
  if (o.compare) report("plain (alternating)", samples[1], o);
  std::printf("  large 3x3 convolution (128->128 on 6x128x64x176), same run: %.0f GFLOP/s\n", conv_gflops);
  return 0;
}
