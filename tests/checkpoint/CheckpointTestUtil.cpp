#include "CheckpointTestUtil.hpp"

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "checkpoint/StorageTypes.hpp"
#include "support/TestEnv.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace lcpr::test {
namespace {

std::string hex(const std::string& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (char c : bytes) {
    out += digits[(static_cast<std::uint8_t>(c) >> 4) & 0xf];
    out += digits[static_cast<std::uint8_t>(c) & 0xf];
  }
  return out;
}

std::string keyToken(const PyValue& k) {
  if (k.type() == PyValue::Type::Int || k.type() == PyValue::Type::Bool)
    return "i:" + std::to_string(k.asInt());
  if (k.isString()) return "s:" + k.asString();
  return "r:" + k.repr();
}

fs::path toolPath() {
  return sourceDir() / "tests/checkpoint/checkpoint_tool.py";
}

}  // namespace

CommandResult runCheckpointTool(const std::vector<std::string>& args) {
  return runPython(readText(toolPath()), args);
}

const fs::path& pytorchFiles() {
  static const fs::path dir = [] {
    // Keyed by the tool's text and the keys, so an edit regenerates; made in a temporary folder and
    // renamed into place, so parallel test processes never see a half-written one.
    const fs::path keys = sharedDir() / "parity/state_dict_keys.tsv";
    const std::string inputs = readText(toolPath()) + readText(keys);
    const fs::path final_dir = binaryDir() / "test-data" /
                               ("pytorch-checkpoints-" + std::to_string(std::hash<std::string>{}(inputs)));
    if (fs::exists(final_dir / "manifest.json")) return final_dir;
    fs::create_directories(final_dir.parent_path());
    const fs::path tmp = final_dir.string() + ".tmp" + std::to_string(::getpid());
    fs::create_directories(tmp);
    const CommandResult r = runCheckpointTool({"generate", tmp.string(), keys.string()});
    if (r.exit_code != 0) throw std::runtime_error("checkpoint_tool.py generate failed:\n" + r.output);
    std::error_code ec;
    fs::rename(tmp, final_dir, ec);
    if (ec) fs::remove_all(tmp);  // another process was first
    return final_dir;
  }();
  return dir;
}

const json& pytorchManifest() {
  static const json manifest = json::parse(readText(pytorchFiles() / "manifest.json"));
  return manifest;
}

std::uint32_t tensorCrc(const at::Tensor& t) {
  const at::Tensor c = t.detach().contiguous();
  uLong crc = crc32(0L, Z_NULL, 0);
  if (c.numel() > 0) crc = crc32(crc, static_cast<const Bytef*>(c.data_ptr()), static_cast<uInt>(c.nbytes()));
  return static_cast<std::uint32_t>(crc);
}

json describe(const PyValue& root) {
  json out = json::array();
  std::map<const void*, int> storages;
  std::function<void(const json&, const PyValue&)> walk = [&](const json& path, const PyValue& v) {
    json rec = {{"path", path}};
    auto sub = [&](const std::string& token) {
      json p = path;
      p.push_back(token);
      return p;
    };
    switch (v.type()) {
      case PyValue::Type::Tensor: {
        const at::Tensor& t = v.asTensor();
        const void* impl = t.storage().unsafeGetStorageImpl();
        const int group = storages.emplace(impl, static_cast<int>(storages.size())).first->second;
        rec.update({{"type", "Tensor"},
                    {"dtype", StorageTypes::dtypeName(t.scalar_type())},
                    {"shape", t.sizes().vec()},
                    {"stride", t.strides().vec()},
                    {"offset", t.storage_offset()},
                    {"storage_numel", static_cast<std::int64_t>(t.storage().nbytes() / t.element_size())},
                    {"storage", group},
                    {"requires_grad", t.requires_grad()},
                    {"crc", tensorCrc(t)}});
        out.push_back(rec);
        return;
      }
      case PyValue::Type::Dict: {
        rec.update({{"type", v.typeName()}, {"len", v.asDict().size()}});
        out.push_back(rec);
        for (const auto& [k, x] : v.asDict().items) walk(sub(keyToken(k)), x);
        for (const auto& [name, x] : v.asDict().attributes) walk(sub("@" + name), x);
        return;
      }
      case PyValue::Type::List:
      case PyValue::Type::Tuple: {
        rec.update({{"type", v.typeName()}, {"len", v.items().size()}});
        out.push_back(rec);
        for (std::size_t i = 0; i < v.items().size(); ++i) walk(sub("#" + std::to_string(i)), v.items()[i]);
        return;
      }
      case PyValue::Type::None:
        rec["type"] = "None";
        break;
      case PyValue::Type::Bool:
        rec.update({{"type", "bool"}, {"value", v.asBool()}});
        break;
      case PyValue::Type::Int:
        rec.update({{"type", "int"}, {"value", std::to_string(v.asInt())}});
        break;
      case PyValue::Type::BigInt:
        rec.update({{"type", "int"}, {"value", "big:" + hex(v.bigIntBytes())}});
        break;
      case PyValue::Type::Float: {
        const double d = v.asFloat();
        std::string b(reinterpret_cast<const char*>(&d), 8);
        rec.update({{"type", "float"}, {"value", hex(b)}});
        break;
      }
      case PyValue::Type::String:
        rec.update({{"type", "str"}, {"value", v.asString()}});
        break;
      case PyValue::Type::Bytes:
        rec.update({{"type", "bytes"}, {"value", hex(v.asBytes())}});
        break;
    }
    out.push_back(rec);
  };
  walk(json::array(), root);
  return out;
}

std::string diffDescriptions(const json& expected, const json& actual) {
  const std::size_t n = std::min(expected.size(), actual.size());
  for (std::size_t i = 0; i < n; ++i)
    if (expected[i] != actual[i])
      return "record " + std::to_string(i) + ": expected " + expected[i].dump() + "\n  got " +
             actual[i].dump();
  if (expected.size() != actual.size())
    return "expected " + std::to_string(expected.size()) + " records, got " + std::to_string(actual.size());
  return "";
}

std::vector<KeyRow> lcprKeys() {
  std::ifstream in(sharedDir() / "parity/state_dict_keys.tsv");
  std::vector<KeyRow> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream f(line);
    std::string key, shape, dtype;
    std::getline(f, key, '\t');
    std::getline(f, shape, '\t');
    std::getline(f, dtype, '\t');
    KeyRow r{key, json::parse(shape).get<std::vector<std::int64_t>>(),
             dtype == "torch.int64" ? c10::ScalarType::Long : c10::ScalarType::Float};
    rows.push_back(std::move(r));
  }
  return rows;
}

std::shared_ptr<torch::nn::Module> keyedModule(const std::vector<KeyRow>& rows, std::uint64_t seed) {
  auto root = std::make_shared<torch::nn::Module>();
  auto gen = at::make_generator<at::CPUGeneratorImpl>(seed);
  for (const KeyRow& r : rows) {
    std::shared_ptr<torch::nn::Module> m = root;
    std::string rest = r.key;
    for (auto dot = rest.find('.'); dot != std::string::npos; dot = rest.find('.')) {
      const std::string name = rest.substr(0, dot);
      rest = rest.substr(dot + 1);
      std::shared_ptr<torch::nn::Module> child;
      for (const auto& c : m->named_children())
        if (c.key() == name) child = c.value();
      if (!child) child = m->register_module(name, std::make_shared<torch::nn::Module>());
      m = child;
    }
    if (r.dtype == c10::ScalarType::Long)
      m->register_buffer(rest, torch::randint(0, 1000, r.shape, gen, torch::kLong));
    else if (rest.rfind("running_", 0) == 0)
      m->register_buffer(rest, torch::rand(r.shape, gen) + 0.5);
    else
      m->register_parameter(rest, torch::randn(r.shape, gen));
  }
  return root;
}

}  // namespace lcpr::test
