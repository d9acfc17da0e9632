#include "checkpoint/ResNetInit.hpp"

#include <torch/torch.h>

#include "checkpoint/CheckpointReader.hpp"
#include "checkpoint/StateDict.hpp"
#include "core/Error.hpp"

namespace lcpr {
namespace {

struct Branches {
  bool image = false;
  bool lidar = false;
};

// The LCPR module names a torchvision ResNet-18 module name goes to ("fc" and unknown: none).
std::vector<std::string> targetsOf(const std::string& head, const Branches& b) {
  std::vector<std::string> out;
  if (head == "conv1" || head == "bn1") {
    if (b.image) out.push_back(head + "_i");
  } else if (head == "layer1" || head == "layer2" || head == "layer3" || head == "layer4") {
    if (b.image) out.push_back(head + "_i");
    if (b.lidar && head != "layer1") out.push_back(head + "_l");
  }
  return out;
}

bool known(const std::string& head) {
  return head == "conv1" || head == "bn1" || head == "fc" || head == "layer1" || head == "layer2" ||
         head == "layer3" || head == "layer4";
}

// "layer2.0.conv1.weight" -> ("layer2", ".0.conv1.weight").
std::pair<std::string, std::string> splitHead(const std::string& key) {
  const auto dot = key.find('.');
  return dot == std::string::npos ? std::make_pair(key, std::string())
                                  : std::make_pair(key.substr(0, dot), key.substr(dot));
}

}  // namespace

ResNetInit::Report ResNetInit::apply(torch::nn::Module& net, const PyValue& resnet,
                                     const std::string& source) {
  const PyValue& sd = StateDict::locate(resnet, source);
  Branches b;
  const PyValue own = StateDict::of(net);
  for (const auto& kv : own.asDict().items) {
    b.image = b.image || kv.first.asString().rfind("conv1_i.", 0) == 0;
    b.lidar = b.lidar || kv.first.asString().rfind("layer2_l.", 0) == 0;
  }
  if (!b.image && !b.lidar)
    throw Error::at(source,
                    "the network has neither an image branch (conv1_i) nor a LiDAR branch (layer2_l) to "
                    "initialise from ResNet-18");
  bool strip = sd.asDict().size() > 0;
  for (const auto& kv : sd.asDict().items)
    strip = strip && kv.first.isString() && kv.first.asString().rfind("module.", 0) == 0;

  Report report;
  PyValue::Dict mapped;
  mapped.ordered = true;
  std::vector<std::string> foreign;  // keys that are not ResNet-18's, or that have no place in the network
  for (const auto& [k, v] : sd.asDict().items) {
    if (!k.isString()) {
      foreign.push_back(k.repr());
      continue;
    }
    const std::string key = strip ? k.asString().substr(7) : k.asString();
    const auto [head, rest] = splitHead(key);
    if (head == "fc")
      report.ignored.push_back(key);
    else if (!known(head))
      foreign.push_back(key);
    for (const std::string& t : targetsOf(head, b)) {
      if (!own.find(t + rest)) foreign.push_back(key + " (no " + t + rest + " in the network)");
      mapped.items.emplace_back(PyValue::string(t + rest), v);
    }
  }
  if (!foreign.empty()) {
    std::string list;
    for (std::size_t i = 0; i < foreign.size(); ++i) list += (i ? ", " : "") + foreign[i];
    throw Error::at(source,
                    "not a torchvision ResNet-18 state dict for this network: unexpected keys " + list);
  }
  // The BatchNorm versions in _metadata follow their modules.
  if (const PyValue* meta = sd.asDict().attribute("_metadata"); meta && meta->isDict()) {
    PyValue::Dict m;
    m.ordered = true;
    for (const auto& [k, v] : meta->asDict().items) {
      if (!k.isString()) continue;
      const std::string key = strip ? (k.asString() == "module" ? "" : k.asString().substr(7)) : k.asString();
      const auto [head, rest] = splitHead(key);
      for (const std::string& t : targetsOf(head, b)) m.items.emplace_back(PyValue::string(t + rest), v);
    }
    mapped.attributes.emplace_back("_metadata", PyValue::dict(std::move(m)));
  }

  StateDict::LoadOptions options;
  if (b.image)
    options.only_prefixes = {"conv1_i.", "bn1_i.", "layer1_i.", "layer2_i.", "layer3_i.", "layer4_i."};
  if (b.lidar)
    options.only_prefixes.insert(options.only_prefixes.end(), {"layer2_l.", "layer3_l.", "layer4_l."});
  const StateDict::LoadReport loaded = StateDict::load(net, PyValue::dict(std::move(mapped)),
                                                       source + " (as ResNet-18 initialisation)", options);
  report.initialised = loaded.loaded;
  report.defaulted = loaded.defaulted;
  for (const std::string& k : report.initialised)
    (k.find("_l.") != std::string::npos ? report.lidar_keys : report.image_keys)++;
  report.untouched_keys = own.asDict().size() - report.initialised.size();
  return report;
}

ResNetInit::Report ResNetInit::applyFile(torch::nn::Module& net, const std::filesystem::path& path) {
  return apply(net, CheckpointReader::read(path).root, path.string());
}

}  // namespace lcpr
