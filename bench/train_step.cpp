// bench_train_step: lcpr's training step (one triplet: 6 negatives, 1 positive, 1 query, one batch
// of 8 frames in train mode; triplet margin loss; backward; Adam step) at a given input size, on
// --threads threads, with the allocator settings every network binary uses. Each configuration
// of --configs gets its own network (same initial weights) and optimiser; their steps alternate,
// so a shared, busy machine slows them alike. bench/reference_train_step.py times the reference's
// step; bench/reference_vs_lcpr_training.sh runs both in one run (BENCHMARKS.md "Training step").
//
// A configuration is a '+'-joined set of: fp32 (the reference's step: NCHW maps, LibTorch's Adam),
// channels-last (TrainingSpeedups::channels_last), conv-attention (TrainingSpeedups::conv_attention;
// torch-attention: without it), bf16 (bfloat16 autocast), fused-adam, default (what lcpr train
// takes on this CPU by default, float32), auto (with --train-precision auto) or measured (what
// lcpr train --layout measured takes: the layouts timed here, train/TrainingLayoutChoice, not
// cached; its timings are printed). Parts apply in order: "default+torch-attention" is the default
// without the attention's convolutions.
#include <ATen/Parallel.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "GuardedMain.hpp"
#include "LoadAverage.hpp"
#include "OpProfile.hpp"
#include "cli/ImageSizeOption.hpp"
#include "core/AllocatorTuning.hpp"
#include "core/CpuFeatures.hpp"
#include "core/Error.hpp"
#include "model/InputResolution.hpp"
#include "model/LcprNet.hpp"
#include "model/Precision.hpp"
#include "train/Bf16Autocast.hpp"
#include "train/TrainingLayoutChoice.hpp"
#include "train/TrainingNetwork.hpp"
#include "train/TrainingSpeedups.hpp"
#include "train/TripletLoss.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct Config {
  std::string name;
  lcpr::TrainingSpeedups speedups;
  lcpr::LcprNet net{nullptr};
  std::unique_ptr<torch::optim::Adam> optimizer;
  std::vector<double> seconds;
};

/// The measured layout at `res` (float32, 8 frames, the current thread count), its timings printed.
lcpr::TrainingSpeedups measuredLayout(const lcpr::InputResolution& res) {
  const auto t0 = Clock::now();
  const lcpr::TrainingLayoutChoice c = lcpr::TrainingLayoutChoice::choose(
      lcpr::ModelConfig{}, res, 8, lcpr::TrainingSpeedups::forThisCpu(lcpr::TrainPrecision::Fp32), true, "");
  std::string timings;
  for (const auto& [name, ms] : c.ms) {
    char text[32];
    std::snprintf(text, sizeof text, " %.1f ms", ms);
    timings += (timings.empty() ? "" : ", ") + name + text;
  }
  std::printf("measured layout: %s (the measurement took %.1f s; a step: %s)\n",
              lcpr::TrainingLayoutChoice::layoutName(c.speedups).c_str(),
              std::chrono::duration<double>(Clock::now() - t0).count(), timings.c_str());
  return c.speedups;
}

lcpr::TrainingSpeedups parseConfig(const std::string& text, const lcpr::InputResolution& res) {
  lcpr::TrainingSpeedups s = lcpr::TrainingSpeedups::none();
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, '+')) {
    if (part == "fp32") continue;
    if (part == "channels-last")
      s.channels_last = true;
    else if (part == "bf16")  // refused in one line where oneDNN cannot run it
      s.bf16_autocast = lcpr::TrainingSpeedups::forThisCpu(lcpr::TrainPrecision::Bf16).bf16_autocast;
    else if (part == "fused-adam")
      s.fused_adam = true;
    else if (part == "conv-attention")
      s.conv_attention = true;
    else if (part == "torch-attention")
      s.conv_attention = false;
    else if (part == "default")
      s = lcpr::TrainingSpeedups::forThisCpu(lcpr::TrainPrecision::Fp32);
    else if (part == "auto")
      s = lcpr::TrainingSpeedups::forThisCpu(lcpr::TrainPrecision::Auto);
    else if (part == "measured")
      s = measuredLayout(res);
    else
      throw lcpr::Error::at("--configs", "unknown part '" + part +
                                             "' (fp32, channels-last, conv-attention, torch-attention, bf16, "
                                             "fused-adam, default, auto, measured)");
  }
  return s;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int run(int argc, char** argv) {
  lcpr::tuneAllocatorForTensors();
  CLI::App app{"bench_train_step: lcpr's training step, configurations alternated"};
  int threads = 2, iterations = 6, warmup = 2;
  std::string image_size = "64x192", range_size = "8x288", configs = "fp32,auto";
  app.add_option("--threads", threads, "intra-op threads")->check(CLI::PositiveNumber);
  app.add_option("--iterations", iterations, "timed steps per configuration")->check(CLI::PositiveNumber);
  app.add_option("--warmup", warmup, "untimed steps first")->check(CLI::NonNegativeNumber);
  app.add_option("--image-size", image_size, "camera image HxW");
  app.add_option("--range-size", range_size, "range image HxW");
  app.add_option("--configs", configs, "comma-separated configurations (see the program's header)");
  int profile = 0;
  app.add_option("--profile", profile, "then profile this many steps of each configuration by operator")
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);
  std::printf("CPU: %s\n", lcpr::CpuFeatures::current().describe().c_str());
  at::set_num_threads(threads);
  lcpr::InputResolution res;
  const auto [ih, iw] = lcpr::cli::parseImageSize(image_size, "--image-size");
  const auto [rh, rw] = lcpr::cli::parseImageSize(range_size, "--range-size");
  res.image_height = ih;
  res.image_width = iw;
  res.range_height = rh;
  res.range_width = rw;
  res.validate(lcpr::Variant::Lcpr);

  std::vector<Config> runs;
  std::stringstream list(configs);
  std::string item;
  while (std::getline(list, item, ',')) {
    Config c;
    c.name = item;
    c.speedups = parseConfig(item, res);
    torch::manual_seed(0);
    c.net = lcpr::LcprNet(lcpr::ModelConfig{});
    c.net->train();
    lcpr::prepareForTraining(*c.net, c.speedups);
    c.optimizer = lcpr::makeAdam(c.speedups, c.net->parameters(), torch::optim::AdamOptions(1e-5));
    runs.push_back(std::move(c));
  }
  torch::manual_seed(1);
  const torch::Tensor images = torch::randn({8, 6, 3, res.image_height, res.image_width});
  const torch::Tensor lidar = torch::randn({8, 1, res.range_height, res.range_width});
  const std::string load_before = lcpr::bench::loadText();
  // As lcpr::Trainer's step: the descriptors in float32 for the loss.
  const auto step = [&](Config& c) {
    c.optimizer->zero_grad();
    torch::Tensor d;
    {
      const lcpr::Bf16Autocast autocast(c.speedups.bf16_autocast);
      d = c.net->forward(images, lidar).to(torch::kFloat32);
    }
    lcpr::tripletLoss(d, 1.0).backward();
    c.optimizer->step();
  };
  for (int i = 0; i < warmup + iterations; ++i)
    for (Config& c : runs) {
      const auto t0 = Clock::now();
      step(c);
      if (i >= warmup) c.seconds.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    }
  std::printf(
      "CPU: %s; training step %lldx%lld / %lldx%lld, batch 8, %d threads, %d steps after %d warm-up\n",
      lcpr::cpuModelName().c_str(), static_cast<long long>(res.image_height),
      static_cast<long long>(res.image_width), static_cast<long long>(res.range_height),
      static_cast<long long>(res.range_width), threads, iterations, warmup);
  for (const Config& c : runs)
    std::printf("  lcpr %-36s min %.3f s  median %.3f s  [%s]\n", c.name.c_str(),
                *std::min_element(c.seconds.begin(), c.seconds.end()), median(c.seconds),
                c.speedups.name().c_str());
  std::printf("  load average before: %s, after: %s\n", load_before.c_str(), lcpr::bench::loadText().c_str());
  for (Config& c : runs)
    if (profile > 0) {
      std::printf("lcpr %s [%s]: ", c.name.c_str(), c.speedups.name().c_str());
      lcpr::bench::profileOps([&] { step(c); }, profile, 25, "training steps");
    }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return lcpr::bench::guardedMain("bench_train_step", argc, argv, run);
}
