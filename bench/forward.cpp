// bench_forward: the LCPR forward pass at paper size, batch 1 (or --batch), on --threads threads,
// with the allocator settings every network binary uses (docs/PLATFORM.md "Allocator"). Reports the time per
// forward and the achieved GFLOP/s (117 GFLOP a frame at paper size) beside a large 3x3
// convolution's GFLOP/s measured in the same run, so the figure carries across machines.
// --compare runs the plain network and the chosen inference options alternately, so a shared,
// busy machine slows both alike. --profile N breaks N forwards of the chosen network down by
// operator (LibTorch's profiler): where the time goes besides the convolutions.
#include <ATen/Parallel.h>
#include <time.h>
#include <torch/torch.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "GuardedMain.hpp"
#include "LoadAverage.hpp"
#include "OpProfile.hpp"
#include "core/AllocatorTuning.hpp"
#include "core/CpuFeatures.hpp"
#include "model/LcprNet.hpp"

namespace {

using lcpr::bench::loadText;
using lcpr::bench::profileOps;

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

/// A 3x3 convolution 128 -> 128 on 6 x 128 x 64 x 176 (image-branch-sized maps, 19.9 GFLOP), in
/// float32 (NCHW, as nn::Conv2d) and in bfloat16 (channels-last, as the bf16 network runs it),
/// timed alternately. Returns {fp32, bf16} GFLOP/s at the min (bf16 0 where it cannot run).
std::pair<double, double> largeConvGflops(int iterations) {
  auto conv = torch::nn::Conv2d(torch::nn::Conv2dOptions(128, 128, 3).padding(1).bias(false));
  const torch::Tensor x = torch::randn({6, 128, 64, 176});
  const double flop = 2.0 * 128 * 128 * 9 * 6 * 64 * 176;
  std::vector<std::function<void()>> fs = {[&] { conv->forward(x); }};
  torch::Tensor x16, w16;
  if (lcpr::cpuRunsBf16()) {
    x16 = x.to(torch::kBFloat16).contiguous(at::MemoryFormat::ChannelsLast);
    w16 = conv->weight.detach().to(torch::kBFloat16);
    fs.push_back([&] { torch::conv2d(x16, w16, {}, 1, 1); });
  }
  const auto t = timeAlternately(fs, 1, iterations);
  // The larger of the wall-clock and the per-CPU-second rate over the threads: under load the
  // wall clock loses time to other jobs; on one thread the CPU time does not.
  const auto rate = [&](const Samples& s) {
    return flop / (std::min(s.min(), s.minCpu() / at::get_num_threads()) * 1e-3) / 1e9;
  };
  return {rate(t[0]), t.size() > 1 ? rate(t[1]) : 0.0};
}

/// Smallest row-wise cosine of two B x D descriptor matrices.
double minCosine(const torch::Tensor& a, const torch::Tensor& b) {
  const torch::Tensor a64 = a.to(torch::kFloat64), b64 = b.to(torch::kFloat64);
  return ((a64 * b64).sum(1) / (a64.norm(2, 1) * b64.norm(2, 1))).min().item<double>();
}

struct Options {
  int threads = 2, iterations = 10, warmup = 3, batch = 1, profile = 0;
  std::string variant = "lcpr";
  std::string precision = "fp32";  ///< of the optimised network: fp32 | bf16 | int8 | auto
  bool circular = false, fold = false, channels_last = false, fast_attention = false, compare = false;
};

/// `calibration`: the frames an int8 network's activation ranges are recorded on.
lcpr::LcprNet makeNet(const Options& o, bool optimised, lcpr::Precision precision = lcpr::Precision::Fp32,
                      const std::pair<torch::Tensor, torch::Tensor>& calibration = {}) {
  lcpr::ModelConfig config;
  config.variant = lcpr::parseVariant(o.variant);
  config.circular_padding = o.circular;
  torch::manual_seed(0);
  lcpr::LcprNet net(config);
  net->eval();
  if (optimised && o.fold) net->foldBatchNorm();
  if (optimised && o.channels_last) net->setChannelsLast(true);
  if (optimised && o.fast_attention) net->setFastAttention(true);
  if (optimised && precision == lcpr::Precision::Int8 && o.fold) {
    net->setCalibrating(true);
    net->forward(calibration.first, calibration.second);
    net->setCalibrating(false);
  }
  if (optimised) net->setPrecision(precision);
  return net;
}

void report(const char* label, const Samples& s, const Options& o) {
  const double frame_gflop = 117.0;  // 58.6 GMAC a frame at paper size (full model)
  std::printf("  %-44s min %7.1f ms  median %7.1f ms  (CPU min %7.1f ms)", label, s.min(), s.median(),
              s.minCpu());
  if (o.variant == "lcpr")
    std::printf("  -> %4.0f GFLOP/s (at the min; %4.0f per CPU second)",
                frame_gflop * o.batch / (s.min() * 1e-3), frame_gflop * o.batch / (s.minCpu() * 1e-3));
  std::printf("\n");
}

int run(int argc, char** argv) {
  lcpr::tuneAllocatorForTensors();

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
  bool cpu_layout = false;
  app.add_flag("--cpu-layout", cpu_layout,
               "the speed-ups lcpr chooses for this CPU (model/InferenceLayout: all three with AVX-512, "
               "BN folding alone without)");
  app.add_flag("--compare", o.compare, "also time the plain network, alternating with the chosen options");
  app.add_option(
      "--precision", o.precision,
      "precision of the optimised network: fp32 | bf16 | int8 (calibrated on random frames) | auto");
  app.add_option("--profile", o.profile,
                 "then profile this many forwards of the chosen network (and of fp32 with --compare-fp32)")
      ->check(CLI::NonNegativeNumber);
  bool compare_fp32 = false;
  app.add_flag("--compare-fp32", compare_fp32,
               "also time the same options in fp32, alternating (with --precision bf16 or int8)");
  CLI11_PARSE(app, argc, argv);
  std::printf("CPU: %s\n", lcpr::CpuFeatures::current().describe().c_str());
  if (all) o.fold = o.channels_last = o.fast_attention = true;
  if (cpu_layout) {
    const lcpr::InferenceLayout layout = lcpr::InferenceLayout::forThisCpu();
    o.fold = layout.fold_batchnorm;
    o.channels_last = layout.channels_last;
    o.fast_attention = layout.fast_attention;
    std::printf("this CPU's inference layout: %s (%s)\n", layout.name().c_str(), layout.reason.c_str());
  }

  at::set_num_threads(o.threads);
  const lcpr::InputResolution res;  // paper size
  torch::manual_seed(1);
  const torch::Tensor images = torch::randn({o.batch, 6, 3, res.image_height, res.image_width});
  const torch::Tensor lidar = torch::randn({o.batch, 1, res.range_height, res.range_width});

  const std::string load_before = loadText();
  torch::InferenceMode guard;
  const lcpr::Precision precision = lcpr::parsePrecision(o.precision);
  // int8's calibration frames: other random frames than the timed ones.
  const std::pair calibration{torch::randn_like(images), torch::randn_like(lidar)};
  lcpr::LcprNet net = makeNet(o, true, precision, calibration);
  std::vector<std::function<void()>> runs = {[&] { net->forward(images, lidar); }};
  lcpr::LcprNet plain{nullptr}, fp32{nullptr};
  if (o.compare) {
    plain = makeNet(o, false);
    runs.push_back([&] { plain->forward(images, lidar); });
  }
  const bool with_fp32 = compare_fp32 && net->precision() != lcpr::Precision::Fp32;
  if (with_fp32) {
    fp32 = makeNet(o, true, lcpr::Precision::Fp32);
    runs.push_back([&] { fp32->forward(images, lidar); });
  }
  const auto samples = timeAlternately(runs, o.warmup, o.iterations);
  const auto [conv_gflops, conv_bf16_gflops] = largeConvGflops(5);

  std::printf("LCPR forward, variant %s%s, batch %d, %d threads, %d iterations after %d warm-up\n",
              o.variant.c_str(), o.circular ? " (circular padding)" : "", o.batch, o.threads, o.iterations,
              o.warmup);
  std::string label;
  for (const auto& [on, name] : {std::pair{o.fold, "BN folded"}, std::pair{o.channels_last, "channels-last"},
                                 std::pair{o.fast_attention, "fast attention"}})
    if (on) label += (label.empty() ? "" : " + ") + std::string(name);
  label += " [" + lcpr::precisionName(net->precision()) + "]";
  report(label.c_str(), samples[0], o);
  std::size_t next = 1;
  if (o.compare) report("plain (alternating)", samples[next++], o);
  if (with_fp32) {
    report("the same options [fp32] (alternating)", samples[next], o);
    std::printf(
        "  time ratio %s / fp32: wall at the min %.3f, at the median %.3f, process CPU at the min %.3f; "
        "descriptor 1 - cosine to fp32 %.3g\n",
        lcpr::precisionName(net->precision()).c_str(), samples[0].min() / samples[next].min(),
        samples[0].median() / samples[next].median(), samples[0].minCpu() / samples[next].minCpu(),
        1 - minCosine(net->forward(images, lidar), fp32->forward(images, lidar)));
  }
  std::printf("  large 3x3 convolution (128->128 on 6x128x64x176), same run: %.0f GFLOP/s fp32 NCHW",
              conv_gflops);
  if (conv_bf16_gflops > 0) std::printf(", %.0f GFLOP/s bf16 channels-last", conv_bf16_gflops);
  std::printf("\n  load average before: %s, after: %s\n", load_before.c_str(), loadText().c_str());
  if (o.profile > 0) {
    std::printf("%s: ", label.c_str());
    profileOps(runs[0], o.profile, 25);
    if (with_fp32) {
      std::printf("the same options [fp32]: ");
      profileOps(runs.back(), o.profile, 25);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return lcpr::bench::guardedMain("bench_forward", argc, argv, run);
}
