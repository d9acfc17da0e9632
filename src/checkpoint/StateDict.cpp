#include "checkpoint/StateDict.hpp"

#include <torch/torch.h>

#include <unordered_map>

#include "checkpoint/CheckpointReader.hpp"
#include "checkpoint/StorageTypes.hpp"
#include "core/Error.hpp"

namespace lcpr {
namespace {

constexpr const char* kModulePrefix = "module.";

std::string shapeText(at::IntArrayRef s) {
  std::string out = "[";
  for (std::size_t i = 0; i < s.size(); ++i) out += (i ? ", " : "") + std::to_string(s[i]);
  return out + "]";
}

bool startsWith(const std::string& s, const char* p) {
  return s.rfind(p, 0) == 0;
}

// (key, tensor) of a module's parameters and buffers in state_dict order.
std::vector<std::pair<std::string, at::Tensor>> moduleTensors(const torch::nn::Module& module) {
  std::vector<std::pair<std::string, at::Tensor>> out;
  auto own = [&](const std::string& prefix, const torch::nn::Module& m) {
    // Undefined tensors (LibTorch registers an absent bias as one) are not in a state dict.
    for (const auto& p : m.named_parameters(false))
      if (p.value().defined()) out.emplace_back(prefix + p.key(), p.value());
    for (const auto& b : m.named_buffers(false))
      if (b.value().defined()) out.emplace_back(prefix + b.key(), b.value());
  };
  own("", module);
  for (const auto& sub : module.named_modules("", false)) own(sub.key() + ".", *sub.value());
  return out;
}

// The state dict's _metadata (OrderedDict prefix -> {'version': n}) as prefix -> version.
std::unordered_map<std::string, std::int64_t> metadataVersions(const PyValue& sd, bool strip) {
  std::unordered_map<std::string, std::int64_t> out;
  const PyValue* meta = sd.asDict().attribute("_metadata");
  if (!meta || !meta->isDict()) return out;
  for (const auto& [k, v] : meta->asDict().items) {
    if (!k.isString() || !v.isDict()) continue;
    const PyValue* version = v.find("version");
    if (!version || version->type() != PyValue::Type::Int) continue;
    std::string prefix = k.asString();
    if (strip) {
      if (prefix == "module")
        prefix.clear();
      else if (startsWith(prefix, kModulePrefix))
        prefix.erase(0, 7);
    }
    out[prefix] = version->asInt();
  }
  return out;
}

struct Problems {
  std::vector<std::string> missing, unexpected, mismatched, not_tensor, not_finite;

  static void list(std::string& out, const char* what, const std::vector<std::string>& items) {
    if (items.empty()) return;
    out += out.empty() ? "" : "; ";
    out += std::to_string(items.size()) + " " + what + ": ";
    for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + items[i];
  }
  std::string text() const {
    std::string out;
    list(out, "missing", missing);
    list(out, "unexpected", unexpected);
    list(out, "mis-shaped (checkpoint vs model)", mismatched);
    list(out, "not a tensor", not_tensor);
    list(out, "not finite (NaN or inf)", not_finite);
    return out;
  }
};

}  // namespace

PyValue StateDict::of(const torch::nn::Module& module, bool ordered) {
  PyValue::Dict d;
  d.ordered = ordered;
  for (auto& [key, t] : moduleTensors(module))
    d.items.emplace_back(PyValue::string(key), PyValue::tensor(t.detach()));
  return PyValue::dict(std::move(d));
}

const PyValue& StateDict::locate(const PyValue& root, const std::string& source, std::string* layout) {
  if (!root.isDict()) throw Error::at(source, "the checkpoint holds a " + root.typeName() + ", not a dict");
  for (const char* key : {"net", "state_dict", "model"}) {
    const PyValue* v = root.find(key);
    if (v && v->isDict()) {
      if (layout) *layout = key;
      return *v;
    }
  }
  // A bare state dict: str keys and tensors (a non-tensor among them is reported by load).
  bool bare = false;
  for (const auto& kv : root.asDict().items) bare = bare || (kv.first.isString() && kv.second.isTensor());
  if (bare) {
    if (layout) *layout = "bare";
    return root;
  }
  std::string keys;
  for (std::size_t i = 0; i < root.asDict().size() && i < 20; ++i)
    keys += (i ? ", " : "") + root.asDict().items[i].first.repr();
  throw Error::at(source,
                  "no state dict found: expected {'epoch', 'net', 'scheduler'} (the reference layout), "
                  "a 'state_dict' or 'model' entry, or a dict of tensors; the top-level keys are: " +
                      keys);
}

StateDict::LoadReport StateDict::load(torch::nn::Module& module, const PyValue& checkpoint,
                                      const std::string& source, const LoadOptions& options) {
  LoadReport report;
  const PyValue& sd = locate(checkpoint, source, &report.layout);
  auto targets = moduleTensors(module);
  if (!options.only_prefixes.empty()) {
    std::vector<std::pair<std::string, at::Tensor>> kept;
    for (auto& t : targets)
      for (const std::string& p : options.only_prefixes)
        if (startsWith(t.first, p.c_str())) {
          kept.push_back(std::move(t));
          break;
        }
    targets = std::move(kept);
  }
  // 'module.' (DataParallel) is stripped when every key has it and the model has no such key.
  bool strip = sd.asDict().size() > 0;
  for (const auto& kv : sd.asDict().items)
    strip = strip && kv.first.isString() && startsWith(kv.first.asString(), kModulePrefix);
  for (const auto& t : targets) strip = strip && !startsWith(t.first, kModulePrefix);
  report.stripped_module_prefix = strip;

  std::unordered_map<std::string, const PyValue*> entries;
  Problems problems;
  for (const auto& [k, v] : sd.asDict().items) {
    if (!k.isString()) {
      problems.unexpected.push_back(k.repr());
      continue;
    }
    entries.emplace(strip ? k.asString().substr(7) : k.asString(), &v);
  }
  const auto versions = metadataVersions(sd, strip);
  std::unordered_map<std::string, bool> is_target;
  for (const auto& t : targets) is_target[t.first] = true;

  const at::Tensor zero = torch::zeros({}, torch::kLong);
  std::vector<std::pair<at::Tensor, at::Tensor>> copies;  // (destination, source)
  for (const auto& [key, dst] : targets) {
    auto it = entries.find(key);
    at::Tensor src;
    if (it == entries.end()) {
      // BatchNorm before version 2 had no counter: PyTorch fills in 0 (batchnorm.py).
      const std::string suffix = ".num_batches_tracked";
      const bool counter =
          key.size() > suffix.size() && key.compare(key.size() - suffix.size(), suffix.size(), suffix) == 0;
      const std::string prefix = counter ? key.substr(0, key.size() - suffix.size()) : "";
      const auto v = versions.find(prefix);
      if (counter && is_target.count(prefix + ".running_mean") && (v == versions.end() || v->second < 2)) {
        report.defaulted.push_back(key);
        src = zero;
      } else {
        problems.missing.push_back(key + " " + shapeText(dst.sizes()));
        continue;
      }
    } else if (!it->second->isTensor()) {
      problems.not_tensor.push_back(key + " (" + it->second->typeName() + ")");
      continue;
    } else {
      src = it->second->asTensor();
    }
    if (dst.dim() == 0 && src.dim() == 1 && src.numel() >= 1) src = src[0];  // PyTorch 0.3 files
    if (src.sizes() != dst.sizes()) {
      problems.mismatched.push_back(key + " " + shapeText(src.sizes()) + " vs " + shapeText(dst.sizes()));
      continue;
    }
    if (src.is_floating_point() && !torch::isfinite(src).all().item<bool>()) {
      problems.not_finite.push_back(key);
      continue;
    }
    if (src.scalar_type() != dst.scalar_type())
      report.converted.push_back(key + " (" + StorageTypes::dtypeName(src.scalar_type()) + " -> " +
                                 StorageTypes::dtypeName(dst.scalar_type()) + ")");
    copies.emplace_back(dst, src);
    report.loaded.push_back(key);
  }
  for (const auto& [key, v] : entries)
    if (!is_target.count(key))
      problems.unexpected.push_back(key + (v->isTensor() ? " " + shapeText(v->asTensor().sizes()) : ""));
  std::sort(problems.unexpected.begin(), problems.unexpected.end());

  if (!options.strict) {
    report.missing = problems.missing;
    report.unexpected = problems.unexpected;
    problems.missing.clear();
    problems.unexpected.clear();
  }
  const std::string text = problems.text();
  if (!text.empty()) throw Error::at(source, "the state dict does not fit the model: " + text);

  torch::NoGradGuard no_grad;
  for (auto& [dst, src] : copies) dst.copy_(src);
  return report;
}

StateDict::LoadReport StateDict::loadFile(torch::nn::Module& module, const std::filesystem::path& path,
                                          const LoadOptions& options) {
  const CheckpointReader::Result ck = CheckpointReader::read(path);
  return load(module, ck.root, path.string(), options);
}

}  // namespace lcpr
