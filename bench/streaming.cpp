// bench_streaming: raw files -> descriptors through DescriptorPipeline (loader threads reading,
// decoding, resizing and projecting ahead of the network) against the network alone on the same
// frames, prepared beforehand (the goal: streamed end to end <= 1.05x the forward). Runs the two
// alternately for --rounds rounds, so other load on the machine slows both alike, and prints the
// ratio of each round and of the medians, with the load average.
//
//   bench_streaming --dataroot /tmp/synth --frames 12 --rounds 3 [--precision bf16] [--fast-images]
#include <ATen/Parallel.h>
#include <torch/torch.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "GuardedMain.hpp"
#include "LoadAverage.hpp"
#include "core/AllocatorTuning.hpp"
#include "data/NuScenesDataset.hpp"
#include "model/InputBatch.hpp"
#include "model/LcprNet.hpp"
#include "pipeline/DescriptorPipeline.hpp"

namespace {

using lcpr::bench::loadText;

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Options {
  std::string dataroot;
  int frames = 12, rounds = 3, threads = 2, loader_threads = 1, camera_threads = 1, prefetch = 4;
  std::string precision = "fp32";
  bool fast_images = false;
};

int run(int argc, char** argv) {
  lcpr::tuneAllocatorForTensors();

  CLI::App app{"bench_streaming: raw files -> descriptors, streamed, against the network alone"};
  Options o;
  app.add_option("--dataroot", o.dataroot, "a nuScenes-format dataroot (e.g. written by lcpr synth)")
      ->required();
  app.add_option("--frames", o.frames, "keyframes per pass (the first N)")->check(CLI::PositiveNumber);
  app.add_option("--rounds", o.rounds, "alternating rounds of (network alone, streamed)")
      ->check(CLI::PositiveNumber);
  app.add_option("--threads", o.threads, "intra-op threads of the network")->check(CLI::PositiveNumber);
  app.add_option("--loader-threads", o.loader_threads, "pipeline loader threads")->check(CLI::PositiveNumber);
  app.add_option("--camera-threads", o.camera_threads, "threads per frame over the six cameras")
      ->check(CLI::PositiveNumber);
  app.add_option("--prefetch", o.prefetch, "frames buffered ahead of the network")
      ->check(CLI::PositiveNumber);
  app.add_option("--precision", o.precision, "fp32 | bf16 | auto");
  app.add_flag("--fast-images", o.fast_images, "1/2 DCT-scaled JPEG decode (the fast image path)");
  CLI11_PARSE(app, argc, argv);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress lines as they come, also into a file

  at::set_num_threads(o.threads);
  lcpr::NuScenesOptions nopt;
  nopt.dataroot = o.dataroot;
  const lcpr::NuScenesDataset ds = lcpr::NuScenesDataset::load(nopt);
  std::vector<const lcpr::SampleRecord*> samples;
  for (std::size_t i = 0; i < ds.samples.size() && samples.size() < static_cast<std::size_t>(o.frames); ++i)
    samples.push_back(&ds.samples[i]);
  if (samples.empty()) {
    std::fprintf(stderr, "bench_streaming: no samples in %s\n", o.dataroot.c_str());
    return 1;
  }

  lcpr::DescriptorPipelineSettings ps;  // paper size
  ps.frames.loader.cameras.threads = o.camera_threads;
  if (o.fast_images) ps.frames.loader.cameras.jpeg_scale_denom = 2;
  ps.loader_threads = o.loader_threads;
  ps.prefetch = o.prefetch;
  torch::manual_seed(0);
  lcpr::LcprNet net;
  net->eval();
  net->setPrecision(lcpr::parsePrecision(o.precision));
  lcpr::DescriptorPipeline pipeline(net, ps);
  pipeline.prepareNetwork();

  // The network alone: the frames prepared (and turned into input tensors) beforehand.
  std::vector<lcpr::InputBatch> inputs;
  const auto tp = Clock::now();
  for (const auto* s : samples) {
    const lcpr::PreparedFrame f = pipeline.preparer().prepare(*s);
    inputs.push_back(lcpr::InputBatch::fromFrame(f.cameras, f.range, net->channelsLast()));
  }
  const double prepare_s = secondsSince(tp);
  torch::Tensor alone;
  const auto networkAlone = [&] {
    torch::NoGradGuard no_grad;
    std::vector<torch::Tensor> rows;
    for (const auto& in : inputs) rows.push_back(net->forward(in.images, in.lidar));
    alone = torch::cat(rows, 0);
  };
  lcpr::DescriptorSet streamed;
  const auto streaming = [&] { streamed = pipeline.describe(samples); };

  networkAlone();  // warm-up (oneDNN primitive creation, allocator)
  std::printf(
      "bench_streaming: %zu frames of %s, precision %s, %s images, %d network threads, %d loader "
      "thread(s) x %d camera thread(s), prefetch %d; load average %s\n",
      samples.size(), o.dataroot.c_str(), lcpr::precisionName(net->precision()).c_str(),
      o.fast_images ? "fast (1/2 DCT)" : "exact", o.threads, o.loader_threads, o.camera_threads, o.prefetch,
      loadText().c_str());
  std::printf("  preparing the frames alone, one thread after another (untimed part): %.1f ms a frame\n",
              1e3 * prepare_s / samples.size());
  std::vector<double> t_alone, t_stream;
  for (int r = 0; r < o.rounds; ++r) {
    auto t0 = Clock::now();
    networkAlone();
    t_alone.push_back(secondsSince(t0));
    t0 = Clock::now();
    streaming();
    t_stream.push_back(secondsSince(t0));
    std::printf("  round %d: network alone %.1f ms a frame, streamed %.1f ms a frame, ratio %.3f (load %s)\n",
                r, 1e3 * t_alone.back() / samples.size(), 1e3 * t_stream.back() / samples.size(),
                t_stream.back() / t_alone.back(), loadText().c_str());
  }
  const float diff = (streamed.descriptors - alone).abs().max().item<float>();
  std::printf(
      "  median: network alone %.1f ms a frame, streamed %.1f ms a frame, ratio %.3f; best rounds %.3f\n",
      1e3 * median(t_alone) / samples.size(), 1e3 * median(t_stream) / samples.size(),
      median(t_stream) / median(t_alone),
      *std::min_element(t_stream.begin(), t_stream.end()) /
          *std::min_element(t_alone.begin(), t_alone.end()));
  std::printf("  streamed descriptors vs the network alone: max abs difference %.3g, %zu failures\n", diff,
              streamed.failures.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return lcpr::bench::guardedMain("bench_streaming", argc, argv, run);
}
