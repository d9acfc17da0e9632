#include "cli/ModelLoading.hpp"

#include <filesystem>
#include <thread>

#include "cli/ImageSizeOption.hpp"
#include "core/Error.hpp"
#include "core/MachineLimits.hpp"
#include "model/MemoryEstimate.hpp"
#include "model/Precision.hpp"

namespace lcpr::cli {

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
  }
  return out;
}

DescriptorPipelineSettings pipelineSettings(const ModelOptions& o) {
  DescriptorPipelineSettings s;
  std::tie(s.frames.loader.cameras.height, s.frames.loader.cameras.width) =
      parseImageSize(o.image_size, "--image-size");
  std::tie(s.frames.range.height, s.frames.range.width) = parseImageSize(o.range_size, "--range-size");
  s.batch_size = o.batch_size;
  s.loader_threads = o.loader_threads;
  InputResolution r;
  r.image_height = s.frames.loader.cameras.height;
  r.image_width = s.frames.loader.cameras.width;
  r.range_height = s.frames.range.height;
  r.range_width = s.frames.range.width;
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
