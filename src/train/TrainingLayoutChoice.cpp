#include "train/TrainingLayoutChoice.hpp"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <limits>

#include "core/CpuFeatures.hpp"
#include "core/StopRequest.hpp"
#include "model/InputBatch.hpp"
#include "model/LcprNet.hpp"
#include "train/Bf16Autocast.hpp"
#include "train/TrainingNetwork.hpp"
#include "train/TripletLoss.hpp"

namespace lcpr {
namespace {

/// Restores LibTorch's default generator when the scope ends: the measurement's network and input
/// draw from it, and a trainer that measures must draw what one that does not would.
class DefaultGeneratorKept {
 public:
  DefaultGeneratorKept() : generator_(at::detail::getDefaultCPUGenerator()), state_(generator_.get_state()) {}
  ~DefaultGeneratorKept() { generator_.set_state(state_); }
  DefaultGeneratorKept(const DefaultGeneratorKept&) = delete;
  DefaultGeneratorKept& operator=(const DefaultGeneratorKept&) = delete;

 private:
  at::Generator generator_;  // a handle: the default generator itself
  at::Tensor state_;
};

/// Milliseconds of the fastest of `steps` steps of `net` (already prepared for `s`) after `warmup`
/// untimed ones.
double timeSteps(LcprNet& net, const TrainingSpeedups& s, const InputResolution& r, int64_t frames,
                 int warmup, int steps) {
  InputBatch input(frames, r, s.channels_last);  // as the trainer's prefetcher lays it out
  input.images.normal_();
  input.lidar.uniform_(0.0, 50.0);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < warmup + steps; ++i) {
    // A signal stops the measurement (minutes at paper size) between steps; nothing is written yet.
    throwIfStopRequested(
        "training stopped while timing the layouts, before its first step: nothing was "
        "trained or written");
    const auto start = std::chrono::steady_clock::now();
    net->zero_grad(/*set_to_none=*/true);
    torch::Tensor d;
    {
      const Bf16Autocast autocast(s.bf16_autocast);
      d = net->forward(input.images, input.lidar).to(torch::kFloat32);
    }
    tripletLoss(d, 0.5).backward();
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (i >= warmup) best = std::min(best, ms);
  }
  net->zero_grad(/*set_to_none=*/true);
  return best;
}

/// Whether the candidates include the attention's convolutions: asked for, and the network has
/// attention (the fusion blocks of the full LCPR; LCPR-I and LCPR-L have none, so the two would
/// time the same step).
bool withAttention(const ModelConfig& config, bool conv_attention) {
  return conv_attention && config.variant == Variant::Lcpr;
}

}  // namespace

std::vector<TrainingSpeedups> TrainingLayoutChoice::candidates(const TrainingSpeedups& base,
                                                               bool conv_attention) {
  std::vector<TrainingSpeedups> out;
  for (const bool attention : {false, true})
    for (const bool channels_last : {false, true}) {
      TrainingSpeedups s = base;
      s.channels_last = channels_last;
      s.conv_attention = attention;
      // Under autocast the attention runs LibTorch's bfloat16 products whatever conv_attention says.
      if (attention && (!conv_attention || !s.convAttentionRuns())) continue;
      out.push_back(s);
    }
  return out;
}

std::string TrainingLayoutChoice::layoutName(const TrainingSpeedups& s) {
  return std::string(s.channels_last ? "channels-last" : "nchw") +
         (s.convAttentionRuns() ? " + oneDNN attention" : "");
}

const LayoutCacheKind& TrainingLayoutChoice::cacheKind() {
  static const LayoutCacheKind kind{"training-layouts.json", "training layout", [](const std::string& name) {
                                      return name == "nchw" || name == "channels-last" ||
                                             name == "nchw + oneDNN attention" ||
                                             name == "channels-last + oneDNN attention";
                                    }};
  return kind;
}

std::string TrainingLayoutChoice::keyOf(const ModelConfig& c, const InputResolution& r, int64_t frames,
                                        const TrainingSpeedups& base, bool conv_attention) {
  return CpuFeatures::current().identity() + " | " + variantName(c.variant) +
         (c.circular_padding ? " circular" : "") + (base.bf16_autocast ? " bf16" : " fp32") +
         (c.variant == Variant::Lcpr && !conv_attention ? " torch-attention" : "") + " | image " +
         sizeText(r.image_height, r.image_width) + " range " + sizeText(r.range_height, r.range_width) +
         " | frames " + std::to_string(frames) + " | threads " + std::to_string(at::get_num_threads());
}

TrainingLayoutChoice TrainingLayoutChoice::choose(const ModelConfig& config,
                                                  const InputResolution& resolution, int64_t frames,
                                                  const TrainingSpeedups& base, bool conv_attention,
                                                  const std::filesystem::path& cache_file, int warmup,
                                                  int steps) {
  TrainingLayoutChoice choice;
  choice.key = keyOf(config, resolution, frames, base, conv_attention);
  const std::vector<TrainingSpeedups> all = candidates(base, withAttention(config, conv_attention));
  LayoutCache cache;
  if (!cache_file.empty()) cache = LayoutCache::read(cache_file, cacheKind());  // fails before any timing
  if (const auto it = cache.entries.find(choice.key); it != cache.entries.end()) {
    for (const TrainingSpeedups& s : all)
      if (layoutName(s) == it->second.layout) {
        choice.speedups = s;
        choice.ms = it->second.ms;
        choice.from_cache = true;
      }
  }
  if (!choice.from_cache) {  // no entry, or one naming a layout this key cannot choose
    const DefaultGeneratorKept generator;
    torch::manual_seed(0);
    LcprNet net(config);
    net->train();
    double best = std::numeric_limits<double>::infinity();
    for (const TrainingSpeedups& s : all) {
      prepareForTraining(*net, s);
      const double ms = timeSteps(net, s, resolution, frames, warmup, std::max(1, steps));
      choice.ms[layoutName(s)] = ms;
      if (ms < best) {
        best = ms;
        choice.speedups = s;
      }
    }
    if (!cache_file.empty()) {
      cache.add(choice.key, {layoutName(choice.speedups), choice.ms});
      cache.write(cache_file);
    }
  }
  return choice;
}

}  // namespace lcpr
