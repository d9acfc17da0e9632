#include "runtime/InferenceLayoutChoice.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <vector>

#include "core/CpuFeatures.hpp"
#include "data/LayoutCache.hpp"
#include "model/InputBatch.hpp"
#include "model/ModelConfig.hpp"
#include "model/Precision.hpp"

namespace lcpr {
namespace {

/// The candidates that run at `precision`: bf16 and int8 take effect on the folded path only, so
/// an unfolded candidate would time float32 instead.
std::vector<InferenceLayout> candidatesAt(Precision precision) {
  std::vector<InferenceLayout> out;
  for (const InferenceLayout& l : InferenceLayout::candidates())
    if (l.fold_batchnorm || precision == Precision::Fp32) out.push_back(l);
  return out;
}

/// Milliseconds of the fastest of `forwards` forwards of `net` after `warmup` untimed ones, in
/// the input layout the network takes (InputBatch, channels-last for a channels-last network).
double timeForwards(LcprNet& net, const InputResolution& r, int64_t batch, int warmup, int forwards) {
  InputBatch input(batch, r, net->channelsLast());
  torch::manual_seed(1);
  input.images.normal_();
  input.lidar.uniform_(0.0, 50.0);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < warmup + forwards; ++i) {
    const auto start = std::chrono::steady_clock::now();
    net->forward(input.images, input.lidar);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (i >= warmup) best = std::min(best, ms);
  }
  return best;
}

}  // namespace

const LayoutCacheKind& InferenceLayoutChoice::cacheKind() {
  static const LayoutCacheKind kind{
      "inference-layouts.json", "inference layout",
      [](const std::string& name) { return InferenceLayout::candidateNamed(name) != nullptr; }};
  return kind;
}

std::string InferenceLayoutChoice::keyOf(const LcprNet& net, const InputResolution& r, int64_t batch) {
  const ModelConfig& c = net->config();
  return CpuFeatures::current().identity() + " | " + variantName(c.variant) +
         (c.circular_padding ? " circular" : "") + " " + precisionName(net->precision()) + " | image " +
         sizeText(r.image_height, r.image_width) + " range " + sizeText(r.range_height, r.range_width) +
         " | batch " + std::to_string(batch) + " | threads " + std::to_string(at::get_num_threads());
}

InferenceLayoutChoice InferenceLayoutChoice::choose(LcprNet& net, const InputResolution& resolution,
                                                    int64_t batch, const std::filesystem::path& cache_file,
                                                    int warmup, int forwards) {
  InferenceLayoutChoice choice;
  choice.key = keyOf(net, resolution, batch);
  LayoutCache cache;
  if (!cache_file.empty())
    cache = LayoutCache::read(cache_file, cacheKind());  // a corrupt file fails before any timing
  if (const auto it = cache.entries.find(choice.key); it != cache.entries.end()) {
    choice.layout = *InferenceLayout::candidateNamed(it->second.layout);  // the reader checked the name
    choice.ms = it->second.ms;
    choice.from_cache = true;
  } else {
    torch::NoGradGuard no_grad;  // as the descriptor pipeline runs it
    net->eval();
    double best = std::numeric_limits<double>::infinity();
    for (const InferenceLayout& l : candidatesAt(net->precision())) {
      net->optimiseForInference(l);
      const double ms = timeForwards(net, resolution, batch, warmup, std::max(1, forwards));
      choice.ms[l.name()] = ms;
      if (ms < best) {
        best = ms;
        choice.layout = l;
      }
    }
    if (!cache_file.empty()) {
      cache.add(choice.key, {choice.layout.name(), choice.ms});
      cache.write(cache_file);
    }
  }
  net->setInferenceLayout(choice.layout);
  torch::NoGradGuard no_grad;
  net->optimiseForInference();
  return choice;
}

}  // namespace lcpr
