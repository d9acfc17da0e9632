#pragma once
// A measured choice of the training step's layout: the feature maps NCHW or channels-last, and the
// attention's products as LibTorch matrix products or as oneDNN convolutions, timed on this CPU
// at the run's input size, batch and thread count; the fastest is taken and the timings are kept
// in the layout cache (data/LayoutCache.hpp, training-layouts.json) so that the next run on this
// machine reads them instead of measuring.
//
// The default choice (TrainingSpeedups::forCpu) follows the CPU's vector extensions, from the CPU
// kinds measured in BENCHMARKS.md "Training step"; on another kind of CPU (the inference layouts
// showed that the same instruction set can favour different layouts on different
// microarchitectures) this measurement is what finds the faster step. Every candidate computes the
// same step within float rounding.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "data/LayoutCache.hpp"
#include "model/InputResolution.hpp"
#include "model/ModelConfig.hpp"
#include "train/TrainingSpeedups.hpp"

namespace lcpr {

struct TrainingLayoutChoice {
  TrainingSpeedups speedups;  ///< the base with the fastest candidate's layout and attention
  std::map<std::string, double>
      ms;                   ///< milliseconds a step by candidate (layoutName), min over the timed ones
  bool from_cache = false;  ///< read from the cache file rather than measured now
  std::string key;          ///< the cache key: CPU, network, precision, input, frames, threads

  /// The candidates for `base` (its bf16_autocast and fused_adam kept): NCHW and channels-last,
  /// each with LibTorch's attention products and, where they run (a float32 step) and
  /// `conv_attention` allows them, with the oneDNN convolutions.
  static std::vector<TrainingSpeedups> candidates(const TrainingSpeedups& base, bool conv_attention);
  /// "nchw", "channels-last", "nchw + oneDNN attention", "channels-last + oneDNN attention".
  static std::string layoutName(const TrainingSpeedups& s);
  /// The cache file's kind: training-layouts.json, the names layoutName gives.
  static const LayoutCacheKind& cacheKind();

  /// Times every candidate's step (candidates(base, conv_attention), without the attention's
  /// convolutions for LCPR-I and LCPR-L, which have no attention) on a network of `config` built for the
  /// purpose (random weights, train mode) and a batch of `frames` random frames of `resolution`, the
  /// trainer's step without Adam's update (the same for every candidate): forward (under bfloat16 autocast
  /// where the base has it), triplet loss, backward. Per candidate `warmup` untimed and `steps` timed steps,
  /// the fastest counted, at LibTorch's current thread count. With a non-empty `cache_file`, an entry of the
  /// same key there is used without measuring, and a new measurement is added to the file. LibTorch's default
  /// generator is left as it was. Throws lcpr::Error naming the cache file if it is corrupt or cannot be
  /// written.
  static TrainingLayoutChoice choose(const ModelConfig& config, const InputResolution& resolution,
                                     int64_t frames, const TrainingSpeedups& base, bool conv_attention,
                                     const std::filesystem::path& cache_file, int warmup = 1, int steps = 2);

  /// The cache key of a step of `config` at this input on this CPU and thread count.
  static std::string keyOf(const ModelConfig& config, const InputResolution& resolution, int64_t frames,
                           const TrainingSpeedups& base, bool conv_attention);
};

}  // namespace lcpr
