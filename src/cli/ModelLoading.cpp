#include "cli/ModelLoading.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include "cli/ImageSizeOption.hpp"
#include "core/Error.hpp"
#include "core/MachineLimits.hpp"
#include "data/LayoutCache.hpp"
#include "model/MemoryEstimate.hpp"
#include "model/Precision.hpp"
#include "runtime/InferenceLayoutChoice.hpp"

namespace lcpr::cli {
namespace {

std::string formatMs(double ms) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f ms", ms);
  return text;
}

}  // namespace

std::vector<LoadedModel> loadModels(const ModelOptions& o) {
  if (o.checkpoints.empty()) throw Error("--checkpoint: give a checkpoint");
  if (o.variants.size() > 1 && o.variants.size() != o.checkpoints.size()) {
    throw Error("--variant: give it once for every checkpoint or once for all (" +
                std::to_string(o.checkpoints.size()) + " checkpoints, " + std::to_string(o.variants.size()) +
                " variants)");
  }
  std::vector<LoadedModel> out;
  for (std::size_t i = 0; i < o.checkpoints.size(); ++i) {
    const std::string variant = o.variants.empty()       ? ""
                                : o.variants.size() == 1 ? o.variants[0]
                                                         : o.variants[i];
    out.push_back(loadModel(o.checkpoints[i], variant, o.circular_padding, o.precision, o.calibration));
    applyLayout(out.back(), o);
  }
  return out;
}

LoadedModel loadModelOf(const ModelOptions& o, int forward_batch) {
  if (o.checkpoints.size() != 1) throw Error("--checkpoint: give exactly one");
  LoadedModel m = loadModel(o.checkpoints[0], o.variants.empty() ? "" : o.variants[0], o.circular_padding,
                            o.precision, o.calibration);
  applyLayout(m, o, forward_batch);
  return m;
}

void applyLayout(LoadedModel& m, const ModelOptions& o, int forward_batch) {
  if (o.layout != "measured") {
    m.info["inference_layout"] = m.net->inferenceLayout().name();
    return;
  }
  const std::filesystem::path cache = LayoutCache::defaultPath(InferenceLayoutChoice::cacheKind());
  const InferenceLayoutChoice c =
      InferenceLayoutChoice::choose(m.net, pipelineSettings(o).frames.resolution(),
                                    forward_batch > 0 ? forward_batch : o.batch_size, cache);
  m.info["inference_layout"] = c.layout.name();
  m.info["inference_layout_ms"] = c.ms;
  if (c.from_cache) return;
  std::string timings;
  for (const auto& [name, ms] : c.ms) timings += (timings.empty() ? "" : ", ") + name + " " + formatMs(ms);
  std::cerr << "lcpr: inference layout measured on this CPU: " << c.layout.name() << " (" << timings << ")"
            << (cache.empty() ? std::string(", not cached: no LCPR_CACHE_DIR, XDG_CACHE_HOME or HOME")
                              : "; cached in " + cache.string())
            << "\n";
}

DescriptorPipelineSettings pipelineSettings(const ModelOptions& o) {
  DescriptorPipelineSettings s;
  std::tie(s.frames.loader.cameras.height, s.frames.loader.cameras.width) =
      parseImageSize(o.image_size, "--image-size");
  std::tie(s.frames.range.height, s.frames.range.width) = parseImageSize(o.range_size, "--range-size");
  s.batch_size = o.batch_size;
  s.loader_threads = o.loader_threads;
  const InputResolution r = s.frames.resolution();
  checkMemoryFits("--image-size " + o.image_size + " --range-size " + o.range_size + " --batch-size " +
                      std::to_string(o.batch_size),
                  inferenceMemoryBytes(r, o.batch_size), "the network's forward pass");
  s.prefetch = std::max(4, 2 * o.batch_size);
  s.strict = o.strict;
  return s;
}

int applyThreads(int threads, int loader_threads) {
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  const int n = threads > 0 ? threads : std::max(1, cores - std::max(0, loader_threads));
  at::set_num_threads(n);
  return n;
}

int applyModelOptions(const ModelOptions& o) {
  pipelineSettings(o);
  return applyThreads(o.threads, o.loader_threads);
}

nlohmann::json modelSettingsJson(const LoadedModel& m, const ModelOptions& o) {
  nlohmann::json settings = {
      {"checkpoint", m.checkpoint.empty() ? nlohmann::json(nullptr)
                                          : nlohmann::json(std::filesystem::absolute(m.checkpoint).string())},
      {"variant", variantName(m.net->config().variant)},
      {"circular_padding", m.net->config().circular_padding},
      {"precision", precisionName(m.net->precision())},
      {"image_size", o.image_size},
      {"range_size", o.range_size},
      {"descriptor", "LCPR, 256-D, L2-normalised"}};
  // int8's descriptors depend on the calibration too; auto says why it chose its precision.
  if (m.info.contains("calibration"))
    settings["calibration"] = std::filesystem::absolute(m.info["calibration"].get<std::string>()).string();
  if (m.info.contains("precision_choice")) settings["precision_choice"] = m.info["precision_choice"];
  return settings;
}

}  // namespace lcpr::cli
