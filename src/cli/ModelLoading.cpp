#include "cli/ModelLoading.hpp"

#include <filesystem>
#include <thread>

#include "checkpoint/CheckpointReader.hpp"
#include "checkpoint/StateDict.hpp"
#include "cli/ImageSizeOption.hpp"
#include "core/Error.hpp"
#include "core/MachineLimits.hpp"
#include "model/MemoryEstimate.hpp"
#include "model/Precision.hpp"

namespace lcpr::cli {
namespace {

bool hasKeyPrefix(const PyValue& state, const std::string& prefix) {
  for (const auto& [key, value] : state.asDict().items) {
    if (!key.isString()) continue;
    std::string k = key.asString();
    if (k.rfind("module.", 0) == 0) k = k.substr(7);
    if (k.rfind(prefix, 0) == 0) return true;
  }
  return false;
}

Variant variantOf(const PyValue& root, const std::string& source) {
  const PyValue& state = StateDict::locate(root, source);
  const bool fusion = hasKeyPrefix(state, "fusion1."), image = hasKeyPrefix(state, "conv1_i."),
             lidar = hasKeyPrefix(state, "conv_l.");
  if (fusion && image && lidar) return Variant::Lcpr;
  if (image && !lidar && !fusion) return Variant::LcprI;
  if (lidar && !image && !fusion) return Variant::LcprL;
  throw Error::at(source,
                  "cannot tell the network variant from its keys (no conv1_i / conv_l / fusion1 entries as "
                  "LCPR, LCPR-I or LCPR-L have); give --variant");
}

}  // namespace

Variant detectVariant(const std::string& checkpoint) {
  return variantOf(CheckpointReader::read(checkpoint).root, checkpoint);
}

LoadedModel loadModel(const std::string& checkpoint, const std::string& variant, bool circular_padding,
                      const std::string& precision) {
  const Precision arithmetic = parsePrecision(precision);  // a bad name before reading the file
  const CheckpointReader::Result ck = CheckpointReader::read(checkpoint);
  ModelConfig config;
  config.variant = variant.empty() ? variantOf(ck.root, checkpoint) : parseVariant(variant);
  config.circular_padding = circular_padding;
  LoadedModel m;
  m.net = LcprNet(config);
  m.checkpoint = checkpoint;
  const StateDict::LoadReport report = StateDict::load(*m.net, ck.root, checkpoint);
  m.info = {{"layout", report.layout},
            {"stripped_module_prefix", report.stripped_module_prefix},
            {"tensors", report.loaded.size()},
            {"converted", report.converted.size()},
            {"format", CheckpointReader::formatName(ck.format)},
            {"file_bytes", std::filesystem::file_size(checkpoint)},
            {"variant_from", variant.empty() ? "checkpoint keys" : "--variant"}};
  if (const PyValue* epoch = ck.root.find("epoch"); epoch && epoch->type() == PyValue::Type::Int) {
    m.info["epoch"] = epoch->asInt();
  }
  m.net->eval();
  m.net->setPrecision(arithmetic);
  m.info["precision"] = precisionName(m.net->precision());
  return m;
}

LoadedModel randomModel(const std::string& variant, bool circular_padding, const std::string& precision) {
  const Precision arithmetic = parsePrecision(precision);
  ModelConfig config;
  config.variant = variant.empty() ? Variant::Lcpr : parseVariant(variant);
  config.circular_padding = circular_padding;
  LoadedModel m;
  m.net = LcprNet(config);
  m.info = {{"weights", "random initialisation (the reference's init), for timing"}};
  m.net->eval();
  m.net->setPrecision(arithmetic);
  m.info["precision"] = precisionName(m.net->precision());
  return m;
}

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
    out.push_back(loadModel(o.checkpoints[i], variant, o.circular_padding, o.precision));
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
  return {
      {"checkpoint", m.checkpoint.empty() ? nlohmann::json(nullptr)
                                          : nlohmann::json(std::filesystem::absolute(m.checkpoint).string())},
      {"variant", variantName(m.net->config().variant)},
      {"circular_padding", m.net->config().circular_padding},
      {"precision", precisionName(m.net->precision())},
      {"image_size", o.image_size},
      {"range_size", o.range_size},
      {"descriptor", "LCPR, 256-D, L2-normalised"}};
}

}  // namespace lcpr::cli
