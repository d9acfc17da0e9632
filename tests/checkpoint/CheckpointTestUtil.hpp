#pragma once
// Shared helpers of the checkpoint tests: the files PyTorch writes (generated once per build
// folder by checkpoint_tool.py), a description of a value tree in the tool's format, and a
// module with the parameters and buffers of given keys.
#include <torch/torch.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "checkpoint/PyValue.hpp"
#include "support/TestEnv.hpp"

namespace lcpr::test {

/// A folder of checkpoints written by Python's torch.save (see checkpoint_tool.py generate) with
/// manifest.json; generated on first use, then reused by every test process of this build.
const std::filesystem::path& pytorchFiles();
/// manifest.json of pytorchFiles(): {"files": {name: description}}.
const nlohmann::json& pytorchManifest();
/// Runs checkpoint_tool.py with these arguments under /usr/bin/python3.
CommandResult runCheckpointTool(const std::vector<std::string>& args);

/// The tool's description of a value: one record per node, in order (see checkpoint_tool.py).
nlohmann::json describe(const PyValue& v);
/// Compares two descriptions record by record; returns "" if equal, else the first difference.
std::string diffDescriptions(const nlohmann::json& expected, const nlohmann::json& actual);
/// CRC-32 of a tensor's elements in row-major order.
std::uint32_t tensorCrc(const at::Tensor& t);

/// key, shape, dtype rows, as in ../shared/parity/state_dict_keys.tsv.
struct KeyRow {
  std::string key;
  std::vector<std::int64_t> shape;
  c10::ScalarType dtype;
};
std::vector<KeyRow> lcprKeys();
/// A module with parameters (and buffers: running_*, int64 counters) of exactly these keys and
/// shapes, nested by the dots of the keys; values random from `seed`.
std::shared_ptr<torch::nn::Module> keyedModule(const std::vector<KeyRow>& rows, std::uint64_t seed = 0);

}  // namespace lcpr::test
