#include "runtime/ModelLoader.hpp"

#include <filesystem>

#include "checkpoint/CheckpointReader.hpp"
#include "checkpoint/StateDict.hpp"
#include "core/Error.hpp"
#include "model/Precision.hpp"

namespace lcpr {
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

}  // namespace lcpr
